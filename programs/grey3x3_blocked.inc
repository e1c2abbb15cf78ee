; grey3x3_blocked.inc: the 3x3 grey erosion / dilation of grey_erode3_blocked.asm and
; grey_dilate3_blocked.asm in byte mode (model v2), in the blocked layout.  The including
; file declares ROWS (image rows), SLICES, UNROLL, the planes SRC and DST (ROWS rows, SLICES
; bit planes each) and calls GREY3X3_BLOCKED with OP3 (bmin3 for erosion, bmax3 for dilation),
; after `edge v` with v the neutral bit (1 for erosion, 0 for dilation).
;
; Layout (blocked, no halo): column x of the image is in group x / SLICES, slice
; x % SLICES; slice s is bit plane s of SRC (address SRC + s*(ROWS+2)).  The left
; neighbour of slice s is slice s-1 of the same group, except that slice 0's is slice
; SLICES-1 of group g-1 (`bleft`, after loading that slice into A); the right neighbour of
; slice SLICES-1 is slice 0 of group g+1 (`bright`).  Outside the image the host writes the
; neutral byte (the columns past the image in the last groups) and the end groups read it
; through the edge value; rows outside the image are never read: the first and last output
; rows take the OP of two rows.  With scipy.ndimage's mode "reflect" and a 3x3 window a
; pixel outside the image repeats one the window already holds, so this is the same result.
;
; Per output row y of a slice: H(y+1) = OP3 of the three horizontal neighbours (ld, OP3,
; OP3: 3 cycles; 2 with a single slice, where both neighbours come through the group links),
; OP3 of H(y-1), H(y), H(y+1) (B, C, D rotate roles, nothing is copied) and st: 5 cycles.
; A byte minimum of two is OP3 with an operand repeated.  The rows go 3 * UNROLL a pass of
; the block loop (2 cycles a pass); its first pass enters part way (a `b`, 1 cycle), so the
; program holds one block and at most two rows after it whatever ROWS is.
; Cycles, with R = ROWS, S = SLICES, Q = (R - 2) / 3 (0 if R = 1), NP = ceil(Q / UNROLL)
; passes and a slice's body(h) = (h + 2) * R - [R = 1] + [NP >= 1] * (1 + 2 * NP +
; [Q % UNROLL != 0]):  S = 1: 3 + body(2);  S >= 2: 4 + S * body(3) + [S >= 3] * 2 * (S - 1).

.equ P, ROWS + 2                        ; address stride of the slices
.equ MANY, 1 - 1 / ROWS                 ; 1 if ROWS >= 2
.equ ONE, 1 / ROWS                      ; 1 if ROWS = 1
.equ U, 3 * UNROLL                      ; rows a pass of the block loop
.equ INNER, (ROWS - 2) * MANY           ; the rows 1 .. ROWS-2 that take three rows
.equ Q3, INNER / 3                      ; ... three at a time
.equ REST, INNER % 3                    ; ... and the 0 to 2 after them
.equ NP, (Q3 + UNROLL - 1) / UNROLL     ; passes of the block loop
.equ FIRST, Q3 - (NP - 1) * UNROLL      ; triples of the first pass (it enters part way)
.equ OFF, 3 * (UNROLL * NP - Q3)        ; rows the first pass skips
.equ LOOPS, 1 - 1 / (NP + 1)            ; 1 if there is a block loop
.equ ENTER, LOOPS * (1 - 1 / (UNROLL - FIRST + 1))   ; 1 if the first pass is partial
.equ MIDDLE, 1 - 1 / ((SLICES + 1) / 2) ; 1 if SLICES >= 3

; X <- H(row k) of a middle slice: OP3 of slices s-1, s, s+1 (r3: the slice's offset + rows)
.macro HMID OP3, X, k
        ld   a, [SRC - P + k + r3]
        OP3  a, a, a, [SRC + k + r3]
        OP3  X, a, a, [SRC + P + k + r3]
.endm
; slice 0: the left neighbour is slice SLICES-1 of group g-1, through bleft
.macro HFIRST OP3, X, k
        ld   a, [SRC + (SLICES - 1) * P + k + r3]
        OP3  a, bleft, bleft, [SRC + k + r3]
        OP3  X, a, a, [SRC + P + k + r3]
.endm
; slice SLICES-1: the right neighbour is slice 0 of group g+1, through bright
.macro HLAST OP3, X, k
        ld   a, [SRC - (SLICES - 1) * P + k + r3]
        OP3  a, bright, bright, [SRC + k + r3]
        OP3  X, a, a, [SRC - P + k + r3]
.endm
; a single slice: both neighbours through the group links
.macro HONE OP3, X, k
        ld   a, [SRC + k + r3]
        OP3  X, a, bleft, bright
.endm
; output row k: H(k+1) into Z, with H(k-1) in X and H(k) in Y
.macro ROW HM, OP3, X, Y, Z, k
        HM   OP3, Z, k + 1
        OP3  a, X, Y, Z
        st   [DST + k + r3], a
.endm
; output rows k, k+1, k+2 (k = 1 mod 3: H(y) is in B, C, D for y = 0, 1, 2 mod 3)
.macro TRIPLE HM, OP3, k
        ROW  HM, OP3, b, c, d, k
        ROW  HM, OP3, c, d, b, k + 1
        ROW  HM, OP3, d, b, c, k + 2
.endm
; one slice, r3 = its address offset - OFF; leaves r3 = offset + 3 * Q3.  The block loop
; does UNROLL triples a pass; its first pass enters part way (FIRST triples), so no rows
; but the last 0 to 2 are written out after it.
.macro SLICE HM, OP3
.rept MANY
        HM   OP3, b, OFF
        HM   OP3, c, OFF + 1
        OP3  a, b, b, c                 ; row 0: rows 0 and 1
        st   [DST + OFF + r3], a
.endr
.rept ONE
        HM   OP3, b, 0                  ; a single row: its horizontal three
        st   [DST + r3], b
.endr
.rept LOOPS
        li   r1, NP
.rept ENTER
        b    block + (UNROLL - FIRST) * ((bend - block) / UNROLL)
.endr
block:
.rept UNROLL, J
        TRIPLE HM, OP3, 3 * J + 1
.endr
bend:   addi r3, r3, U
        loop r1, block
.endr
.rept (REST + 2) / 3
        ROW  HM, OP3, b, c, d, 1
.endr
.rept REST / 2
        ROW  HM, OP3, c, d, b, 2
.endr
; the last row ROWS-1 (REST + 1 past r3): H(ROWS-2) and H(ROWS-1)
.rept MANY * ((3 - ROWS % 3) / 3)
        OP3  a, c, c, d
        st   [DST + REST + 1 + r3], a
.endr
.rept MANY * (ROWS % 3 % 2)
        OP3  a, b, b, d
        st   [DST + REST + 1 + r3], a
.endr
.rept MANY * (ROWS % 3 / 2)
        OP3  a, b, b, c
        st   [DST + REST + 1 + r3], a
.endr
.endm

.macro GREY3X3_BLOCKED OP3
        li   r3, -OFF
.rept 1 / SLICES
        SLICE HONE, OP3
.endr
.rept 1 - 1 / SLICES
        SLICE HFIRST, OP3
.rept MIDDLE
        li   r3, P - OFF
        li   r4, SLICES - 2
middle: SLICE HMID, OP3
        addi r3, r3, P - OFF - 3 * Q3
        loop r4, middle
.endr
        li   r3, (SLICES - 1) * P - OFF
        SLICE HLAST, OP3
.endr
        halt
.endm
