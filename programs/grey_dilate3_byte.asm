; grey_dilate3_byte: 8-bit grey dilation by the 3x3 square in byte mode (model v2); see
; grey_erode3_byte.asm (the same program with max for min).
.param ROWS
.param SLICES, 1
.plane SRC, ROWS, SLICES
.plane DST, ROWS, SLICES
.input SRC
.output DST
.include "byte3x3.inc"
        edge 0                              ; end groups read 0: neutral for the maximum
        GREY3X3 bmax, bmax3
