; byte_min: DST = bmin(X, Y) per pixel for 8-bit images, in byte mode (model v2)
; (the byte-mode counterpart of min8.asm). Slice layout (docs/machine.md).
; Cycles: 2 + SLICES * (4 + 5 * ROWS) + 1.
.param ROWS
.param SLICES, 1
.plane X, ROWS, SLICES
.plane Y, ROWS, SLICES
.plane DST, ROWS, SLICES
.input X
.input Y
.output DST
.include "byte_pointwise.inc"
.macro BINARY
        ld   a, [X + r3]
        bmin a, a, [Y + r3]
        st   [DST + r3], a
.endm
        POINTWISE BINARY
