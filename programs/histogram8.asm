; histogram8: the grey-level histogram of an 8-bit image, in byte mode (model v2).
; Every group counts its own pixels in 256 16-bit counters in its own memory, with indirect
; loads and stores: the low bytes at HIST + v, the high bytes at HIST + 256 + v.  The host
; reads HIST and adds the groups' counts (host.grey.histogram).  Slice layout
; (docs/machine.md); a group may count at most 65535 pixels (ROWS * SLICES).
; Per pixel row and slice: 8 + 2 cycles.  Cycles: 2 + SLICES * (4 + 10 * ROWS) + 1.
.param ROWS
.param SLICES, 1
.plane SRC, ROWS, SLICES
.plane HIST, 512
.input SRC
.output HIST
.include "byte_pointwise.inc"
.macro COUNT
        ld   a, [SRC + r3]
        ldx  b, [HIST + a]                  ; low byte of this group's counter of its value
        bsub b, b, 1                        ; + 1 (the constant 1 is 255 = -1 in a byte)
        stx  [HIST + a], b
        bceq c, b, 0                        ; 255 where the low byte wrapped round to 0
        ldx  d, [HIST + 256 + a]
        bsub d, d, c                        ; + 1 where it wrapped
        stx  [HIST + 256 + a], d
.endm
        POINTWISE COUNT
