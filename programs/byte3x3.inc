; byte3x3.inc: the 3x3 grey erosion / dilation body of grey_erode3_byte.asm and
; grey_dilate3_byte.asm, in byte mode (model v2).  The including file declares ROWS (rows of
; the padded image), SLICES, the planes SRC and DST, and names OP and OP3 (bmin, bmin3 for
; erosion; bmax, bmax3 for dilation) through the macro below.
;
; Layout (slice layout, see docs/machine.md): every group of 8 PEs is one byte processor
; holding one image column; an image wider than the groups is cut by the host into SLICES
; slices of overlapping columns, slice s being bit plane s of SRC (address SRC + s*(ROWS+2)).
; The groups at both ends of a slice are halo columns, whose results the host drops.
;
; Per output row and slice: ld, OP, OP (the vertical three), OP3 with bleft and bright (the
; horizontal three), st: 5 cycles; rows go four at a time, + 2 cycles of loop per 4 rows.
.macro ROW3 OP, OP3, k
        ld   a, [SRC + k + r3]              ; row y - 1
        OP   a, a, [SRC + k + 1 + r3]       ; row y
        OP   a, a, [SRC + k + 2 + r3]       ; row y + 1: A = the vertical three
        OP3  b, a, bleft, bright            ; the horizontal three of every group
        st   [DST + k + 1 + r3], b
.endm
.macro GREY3X3 OP, OP3
        li   r2, 0                          ; address offset of the slice
        li   r4, SLICES
slice:  mov  r3, r2
        li   r1, (ROWS - 2) / 4
        beq  r1, 0, tail
four:   ROW3 OP, OP3, 0
        ROW3 OP, OP3, 1
        ROW3 OP, OP3, 2
        ROW3 OP, OP3, 3
        addi r3, r3, 4
        loop r1, four
tail:
.rept (ROWS - 2) % 4, K
        ROW3 OP, OP3, K
.endr
        addi r2, r2, ROWS + 2
        loop r4, slice
        halt
.endm
