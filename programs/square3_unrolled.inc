; square3_unrolled.inc: the unrolled 3x3 square erosion / dilation body shared by
; erode3_square_unrolled.asm and dilate3_square_unrolled.asm. The including file declares
; ROWS and the planes SRC and DST and sets TT (0x80, AND, for erosion; 0xfe, OR, for
; dilation).

.macro ROW y, hp, hc, hn
        ld   a, [SRC + y + 1]              ; row y + 1
        lut  hn, TT, left, a, right         ; H(y+1)
        lut  a, TT, hp, hc, hn              ; H(y-1), H(y), H(y+1)
        st   [DST + y], a
.endm

        ld   b, 0                          ; H(-1): the zero guard row
        ld   a, [SRC]
        lut  c, TT, left, a, right          ; H(0)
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
