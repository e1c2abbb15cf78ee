; shift_right: DST[y, x] = SRC[y, x - 1]; column 0 reads the edge value 0.
; Cycles: 3 per row + 2.
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, ROWS
row:    ld   a, [SRC - 1 + r1]
        st   [DST - 1 + r1], left
        loop r1, row
        halt
