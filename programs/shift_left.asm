; shift_left: DST[y, x] = SRC[y, x + 1]; the last column reads the edge value 0.
; `st ..., right` stores the right neighbour's A.  Cycles: 3 per row + 2.
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, ROWS
row:    ld   a, [SRC - 1 + r1]
        st   [DST - 1 + r1], right
        loop r1, row
        halt
