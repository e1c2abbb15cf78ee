; square3.inc: the 3x3 square erosion / dilation body shared by erode3_square.asm and
; dilate3_square.asm. The including file declares ROWS and the planes SRC and DST and sets
; TT, the lut's 3-input truth table (0x80, AND, for erosion; 0xfe, OR, for dilation).
; The algorithm and its cycle count are described in erode3_square.asm.
        ld   b, 0                          ; H(ROWS): the zero guard row
        ld   a, [SRC + ROWS - 1]
        lut  c, TT, left, a, right          ; H(ROWS - 1)
        li   r1, ROWS
rot0:   ld   a, [SRC - 2 + r1]             ; row y - 1
        lut  d, TT, left, a, right          ; D = H(y-1); B = H(y+1), C = H(y)
        lut  a, TT, b, c, d
        st   [DST - 1 + r1], a
        loop r1, rot1
        b    done
rot1:   ld   a, [SRC - 2 + r1]
        lut  b, TT, left, a, right          ; B = H(y-1); C = H(y+1), D = H(y)
        lut  a, TT, c, d, b
        st   [DST - 1 + r1], a
        loop r1, rot2
        b    done
rot2:   ld   a, [SRC - 2 + r1]
        lut  c, TT, left, a, right          ; C = H(y-1); D = H(y+1), B = H(y)
        lut  a, TT, d, b, c
        st   [DST - 1 + r1], a
        loop r1, rot0
        b    done
done:   halt
