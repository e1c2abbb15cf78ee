; erode3_square_unrolled: the 3x3 square erosion of erode3_square.asm with the row
; loop unrolled by .rept, at the machine's minimum of 4 cycles a row (docs/programs.md):
; one read, one lut for H(y+1) on the neighbour links, one lut for the output, one store.
; Equals scipy.ndimage.binary_erosion(SRC, structure=np.ones((3, 3))) with border_value 0.
; Rows run top-down with constant addresses; B, C, D rotate through H(y-1), H(y), H(y+1).
; Cycles: 4 per row + 4.  Program size: 4 words per row + 4.
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST

.macro ROW y, hp, hc, hn
        ld   a, [SRC + y + 1]              ; row y + 1
        lut  hn, 0x80, left, a, right         ; H(y+1)
        lut  a, 0x80, hp, hc, hn              ; H(y-1) AND H(y) AND H(y+1)
        st   [DST + y], a
.endm

        ld   b, 0                          ; H(-1): the zero guard row
        ld   a, [SRC]
        lut  c, 0x80, left, a, right          ; H(0)
.rept ROWS / 3, I
        ROW  3*I, b, c, d
        ROW  3*I+1, c, d, b
        ROW  3*I+2, d, b, c
.endr
.rept (ROWS % 3 + 1) / 2
        ROW  ROWS/3*3, b, c, d
.endr
.rept (ROWS % 3) / 2
        ROW  ROWS/3*3+1, c, d, b
.endr
        halt
