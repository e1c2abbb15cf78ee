; invert: DST = not SRC (columns beyond the image width come out 1; the host crops them).
; Cycles: 3 per row + 2.
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, ROWS
row:    not  a, [SRC - 1 + r1]
        st   [DST - 1 + r1], a
        loop r1, row
        halt
