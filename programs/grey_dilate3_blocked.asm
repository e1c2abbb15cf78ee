; grey_dilate3_blocked: 8-bit grey dilation by the 3x3 square in byte mode (model v2),
; blocked layout; see grey_erode3_blocked.asm (the same program with max for min; the same
; cycles).
.param ROWS
.param SLICES, 1
.param UNROLL, 16
.plane SRC, ROWS, SLICES
.plane DST, ROWS, SLICES
.input SRC
.output DST
.include "grey3x3_blocked.inc"
        edge 0                          ; end groups read 0: neutral for the maximum
        GREY3X3_BLOCKED bmax3
