; lut8: DST = TABLE[SRC] for an 8-bit image and a 256-entry table, in byte mode (model v2).
; Every group looks its pixel up in its own copy of the table with an indirect load.
; Slice layout (docs/machine.md); TABLE is 256 rows, row v holding table[v] in every group.
; Cycles: 2 + SLICES * (4 + 5 * ROWS) + 1, i.e. 5 per row and slice.
.param ROWS
.param SLICES, 1
.plane SRC, ROWS, SLICES
.plane TABLE, 256
.plane DST, ROWS, SLICES
.input SRC
.input TABLE
.output DST
.include "byte_pointwise.inc"
.macro LOOKUP
        ld   a, [SRC + r3]
        ldx  b, [TABLE + a]                 ; each group: the table row its own pixel names
        st   [DST + r3], b
.endm
        POINTWISE LOOKUP
