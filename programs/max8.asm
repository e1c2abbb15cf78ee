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
.include "bitserial.inc"
        li   r1, ROWS
row:    ld   c, 1
        GE_BIT 0
        GE_BIT 1
        GE_BIT 2
        GE_BIT 3
        GE_BIT 4
        GE_BIT 5
        GE_BIT 6
        GE_BIT 7
        ld   d, c
        SELECT_BIT 0xe4, 0
        SELECT_BIT 0xe4, 1
        SELECT_BIT 0xe4, 2
        SELECT_BIT 0xe4, 3
        SELECT_BIT 0xe4, 4
        SELECT_BIT 0xe4, 5
        SELECT_BIT 0xe4, 6
        SELECT_BIT 0xe4, 7
        loop r1, row
        halt
