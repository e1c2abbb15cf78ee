; dilate3_square_unrolled: the 3x3 square dilate of dilate3_square.asm with the row
; loop unrolled by .rept, at the machine's minimum of 4 cycles a row (docs/programs.md):
; one read, one lut for H(y+1) on the neighbour links, one lut for the output, one store.
; Equals scipy.ndimage.binary_dilation(SRC, structure=np.ones((3, 3))) with border_value 0.
; Rows run top-down with constant addresses; B, C, D rotate through H(y-1), H(y), H(y+1).
; Cycles: 4 per row + 4.  Program size: 4 words per row + 4.
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
.equ TT, 0xfe                       ; OR of three
.include "square3_unrolled.inc"
