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
        SELECT_BIT 0xd8, 0
        SELECT_BIT 0xd8, 1
        SELECT_BIT 0xd8, 2
        SELECT_BIT 0xd8, 3
        SELECT_BIT 0xd8, 4
        SELECT_BIT 0xd8, 5
        SELECT_BIT 0xd8, 6
        SELECT_BIT 0xd8, 7
        loop r1, row
        halt
