; add8_wrap: DST = (X + Y) mod 256, bit-serial, least significant bit first.
; Per row: clear the carry, 8 full-adder steps of 3 cycles (read, read+add, store), loop:
; 26 cycles.  Cycles: 26 per row + 2.
.param ROWS
.plane X, ROWS, 8
.plane Y, ROWS, 8
.plane DST, ROWS, 8
.input X
.input Y
.output DST
.include "bitserial.inc"
        li   r1, ROWS
row:    ld   c, 0
        ADD_BIT 0
        ADD_BIT 1
        ADD_BIT 2
        ADD_BIT 3
        ADD_BIT 4
        ADD_BIT 5
        ADD_BIT 6
        ADD_BIT 7
        loop r1, row
        halt
