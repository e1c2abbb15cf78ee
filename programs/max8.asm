; max8: DST = maximum(X, Y) per pixel, bit-serial.
; D = (X >= Y) is the carry out of X + not Y + 1 (8 steps of 2 cycles, least significant
; first); then DST = D ? X : Y bit by bit with one lut (truth table 0xe4).
; Per row: 1 + 16 + 1 + 24 + loop = 43 cycles.  Cycles: 43 per row + 2.
.param ROWS
.plane X, ROWS, 8
.plane Y, ROWS, 8
.plane DST, ROWS, 8
.input X
.input Y
.output DST
.equ TT, 0xe4                       ; D ? X : Y
.include "select8.inc"
