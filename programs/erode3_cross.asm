; erode3_cross: 3x3 cross (plus) erosion; equals scipy.ndimage.binary_erosion(SRC,
; structure=generate_binary_structure(2, 1)) with border_value 0.
;
; out(y) = H(y) AND S(y-1) AND S(y+1), where H(y) is the AND of row y's left, centre and right.
; A holds S(y) when a row starts; the row computes H(y) from the neighbour links, then
; loads S(y-1) into A (it is both this row's lower term and the next row's centre) and
; takes S(y+1) as the lut's memory operand.  Rows run bottom-up (r1 = y + 1).
; Per row: lut, ld, lut, st, loop = 5 cycles.  Cycles: 5 per row + 3.
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
.equ TT, 0x80                       ; AND of three
.include "cross3.inc"
