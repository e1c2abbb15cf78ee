; erode3_square: 3x3 square erosion; equals scipy.ndimage.binary_erosion(SRC,
; structure=np.ones((3, 3))) with border_value 0 (guard rows and the edge value are 0).
;
; Horizontal first: H(y) = AND of row y's left, centre and right (one lut on the neighbour
; links), then out(y) = H(y-1) AND H(y) AND H(y+1).  Each row is read once: B, C and D
; hold H of three consecutive rows and rotate roles, so the loop body is written out three
; times instead of copying registers.  Rows run bottom-up (r1 = y + 1, ROWS down to 1).
; Per row: ld, lut, lut, st, loop = 5 cycles.  Cycles: 5 per row + 6.
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
.equ TT, 0x80                       ; AND of three
.include "square3.inc"
