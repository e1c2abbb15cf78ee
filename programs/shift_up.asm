; shift_up: DST[y] = SRC[y + 1]; the last row reads the zero guard row.
; Cycles: 3 per row + 2.
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, ROWS
row:    ld   a, [SRC + r1]
        st   [DST - 1 + r1], a
        loop r1, row
        halt
