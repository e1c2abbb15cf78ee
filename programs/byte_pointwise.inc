; byte_pointwise.inc: the loop over slices and rows of the byte-mode pointwise programs
; (model v2).  The including file declares ROWS, SLICES and its planes and calls
; POINTWISE with the name of a macro BODY that handles the row at offset r3 (row y of
; slice s is at plane + r3).  Per row and slice: the body + 2 cycles of loop.
.macro POINTWISE BODY
        li   r2, 0                          ; address offset of the slice
        li   r4, SLICES
slice:  mov  r3, r2
        li   r1, ROWS
row:    BODY
        addi r3, r3, 1
        loop r1, row
        addi r2, r2, ROWS + 2
        loop r4, slice
        halt
.endm
