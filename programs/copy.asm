; copy: DST = SRC, row by row.
; Rows run bottom-up: r1 = y + 1 counts ROWS down to 1, so `loop` is both the row
; counter and the address index.  Cycles: 3 per row + 2 (li, halt).
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, ROWS
row:    ld   a, [SRC - 1 + r1]
        st   [DST - 1 + r1], a
        loop r1, row
        halt
