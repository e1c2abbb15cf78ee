; select8.inc: the bit-serial minimum / maximum body shared by min8.asm and max8.asm; the
; including file sets TT, the select table (0xd8: D ? Y : X for the minimum, 0xe4:
; D ? X : Y for the maximum). The algorithm and its cycle count are in min8.asm.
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
        SELECT_BIT TT, 0
        SELECT_BIT TT, 1
        SELECT_BIT TT, 2
        SELECT_BIT TT, 3
        SELECT_BIT TT, 4
        SELECT_BIT TT, 5
        SELECT_BIT TT, 6
        SELECT_BIT TT, 7
        loop r1, row
        halt
