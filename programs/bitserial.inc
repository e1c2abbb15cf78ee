; Shared macros of the bit-serial 8-bit programs.  An 8-bit image is 8 bit planes, least
; significant first: bit j of plane NAME starts at NAME + j*(ROWS+2).  Rows run bottom-up
; with r1 = y + 1, so row y of bit j of NAME is [NAME + j*(ROWS+2) - 1 + r1].

; one full-adder step: DST_j = X_j + Y_j + C, carry to C (3 cycles)
.macro ADD_BIT j
        ld   b, [X + j*(ROWS+2) - 1 + r1]
        fadd b, [Y + j*(ROWS+2) - 1 + r1]
        st   [DST + j*(ROWS+2) - 1 + r1], a
.endm

; one step of X + not Y + C: after 8 steps from C = 1, C = (X >= Y) (2 cycles)
.macro GE_BIT j
        not  b, [Y + j*(ROWS+2) - 1 + r1]
        fadd b, [X + j*(ROWS+2) - 1 + r1]
.endm

; DST_j = lut(tt; X_j, Y_j, D): a per-PE select of X or Y by D (3 cycles)
.macro SELECT_BIT tt, j
        ld   b, [X + j*(ROWS+2) - 1 + r1]
        lut  a, tt, b, [Y + j*(ROWS+2) - 1 + r1], d
        st   [DST + j*(ROWS+2) - 1 + r1], a
.endm

; store 1 into bit j of DST where E = 1 (1 cycle)
.macro SET_BIT j
        st   [DST + j*(ROWS+2) - 1 + r1], 1
.endm
