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
        ld   b, 0                          ; H(ROWS): the zero guard row
        ld   a, [SRC + ROWS - 1]
        lut  c, 0x80, left, a, right          ; H(ROWS - 1)
        li   r1, ROWS
rot0:   ld   a, [SRC - 2 + r1]             ; row y - 1
        lut  d, 0x80, left, a, right          ; D = H(y-1); B = H(y+1), C = H(y)
        lut  a, 0x80, b, c, d
        st   [DST - 1 + r1], a
        loop r1, rot1
        b    done
rot1:   ld   a, [SRC - 2 + r1]
        lut  b, 0x80, left, a, right          ; B = H(y-1); C = H(y+1), D = H(y)
        lut  a, 0x80, c, d, b
        st   [DST - 1 + r1], a
        loop r1, rot2
        b    done
rot2:   ld   a, [SRC - 2 + r1]
        lut  c, 0x80, left, a, right          ; C = H(y-1); D = H(y+1), B = H(y)
        lut  a, 0x80, d, b, c
        st   [DST - 1 + r1], a
        loop r1, rot0
        b    done
done:   halt
