; threshold8: DST = 255 where SRC >= T, else 0, for an 8-bit image, in byte mode (model v2).
; Slice layout (docs/machine.md). Cycles: 1 + 2 + SLICES * (4 + 5 * ROWS) + 1.
.param ROWS
.param SLICES, 1
.param T, 128
.plane SRC, ROWS, SLICES
.plane DST, ROWS, SLICES
.input SRC
.output DST
.include "byte_pointwise.inc"
.macro COMPARE
        ld   a, [SRC + r3]
        bcge b, a, c
        st   [DST + r3], b
.endm
        bli  c, T                           ; the threshold in every group
        POINTWISE COMPARE
