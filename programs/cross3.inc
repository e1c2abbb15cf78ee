; cross3.inc: the 3x3 cross erosion / dilation body shared by erode3_cross.asm and
; dilate3_cross.asm. The including file declares ROWS and the planes SRC and DST and sets
; TT (0x80, AND, for erosion; 0xfe, OR, for dilation). The algorithm and its cycle count
; are described in erode3_cross.asm.
        ld   a, [SRC + ROWS - 1]
        li   r1, ROWS
row:    lut  b, TT, left, a, right          ; H(y)
        ld   a, [SRC - 2 + r1]             ; S(y-1)
        lut  b, TT, b, a, [SRC + r1]        ; H(y), S(y-1), S(y+1)
        st   [DST - 1 + r1], b
        loop r1, row
        halt
