; grey_erode3_byte: 8-bit grey erosion by the 3x3 square in byte mode (model v2).
; DST(y, x) = min of SRC over the 3x3 neighbourhood, for the inner rows 1..ROWS-2 of the
; padded image the host writes (host.grey.erode3 pads it and lays it out in slices).
; Cycles: 3 + SLICES * (5 + 22 * ((ROWS - 2) / 4) + 5 * ((ROWS - 2) % 4)) + 1.
.param ROWS
.param SLICES, 1
.plane SRC, ROWS, SLICES
.plane DST, ROWS, SLICES
.input SRC
.output DST
.include "byte3x3.inc"
        edge 1                              ; end groups read 255: neutral for the minimum
        GREY3X3 bmin, bmin3
