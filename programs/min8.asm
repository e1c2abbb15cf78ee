; min8: DST = minimum(X, Y) per pixel, bit-serial.
; D = (X >= Y) is the carry out of X + not Y + 1 (8 steps of 2 cycles, least significant
; first); then DST = D ? Y : X bit by bit with one lut (truth table 0xd8).
; Per row: 1 + 16 + 1 + 24 + loop = 43 cycles.  Cycles: 43 per row + 2.
.param ROWS
.plane X, ROWS, 8
.plane Y, ROWS, 8
.plane DST, ROWS, 8
.input X
.input Y
.output DST
.equ TT, 0xd8                       ; D ? Y : X
.include "select8.inc"
