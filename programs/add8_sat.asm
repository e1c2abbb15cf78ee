; add8_sat: DST = min(X + Y, 255), bit-serial, least significant bit first.
; The wrapping sum is stored first; the carry out of bit 7 then becomes the write enable E
; and 1 is stored into all 8 bit planes where the sum overflowed.
; Per row: 1 + 24 + 1 + 8 + 1 + loop = 36 cycles.  Cycles: 36 per row + 2.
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
        ld   e, c                  ; write only where the sum overflowed
        SET_BIT 0
        SET_BIT 1
        SET_BIT 2
        SET_BIT 3
        SET_BIT 4
        SET_BIT 5
        SET_BIT 6
        SET_BIT 7
        ld   e, 1
        loop r1, row
        halt
