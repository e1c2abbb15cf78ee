; pebble_pond: Pebble_Pond wavefront messages (docs/pebble_pond.md).
;
; One wave plane per source.  Step t (from 1): first the pair tests, on the waves of step
; t-1 looking one dilation ahead; then every wave is dilated by the t-th structuring
; element (3x3 square or 3x3 cross) in place.
;
; Pair test.  For sources i < j, let my = floor((y_i + y_j) / 2).  The first overlap of the
; two waves always contains a pixel of row my (proved in docs/pebble_pond.md, tested in
; tests/test_pebble_pond_array.py), and overlaps only grow, so "the waves of i and j have
; met by step t" is exactly "rows my of the two waves dilated once more share a pixel":
; two one-row lookahead dilations, an and, a gor.  Row my of a pair comes from the table
; PMY, bit-serially (bit b of pair p in PE p mod COLS of row PMY + b*PROWS + p / COLS),
; ACTIVE holds one bit per pair still to meet, laid out the same way.
;
; Waves count.  At a meeting, still on the waves of step t-1, the controller probes pixel
; (mx, my) of every other wave (and with the one-hot column row of mx, gor) and counts.
; Then it syncs: the host reads r5, r6 (plane bases of i and j), r12 (t) and r9 (waves).
;
; Dilation.  Only rows y_k - t .. y_k + t of source k's wave can change (clipped to the
; image); y_k comes from the table SRCY.  Square: 4 cycles a row plus 2 per 3 rows; cross:
; 5 cycles a row plus 2 per 3 rows (rows in groups of three rotate B, C, D).
;
; Registers: r12 t, r13 meetings (MODE 1: midpoints) still to come, set by the host before
; the run, r14 kind of step t (1 square, 0 cross), r7 the
; parity of t; r5/r6 plane bases of i/j; r10/r11 table row / one-hot row of the current
; pair or source; r8 my; r2/r3 row my of waves i/j; r9 the waves count.
.param ROWS
.param COLS
.param NSRC
.param NPAIRS
.param HORIZON
.param METRIC            ; 0 octagonal square first, 1 octagonal cross first, 2 chessboard, 3 city-block,
                         ; 4 the periodic pattern in PAT (entry (t-1) mod PLEN: the element code,
                         ; 0 cross, 1 square, 2 h, 3 v, 4 d, 5 a, 6 k1, 7 k2, 8 k3, 9 k4)
.param PLEN, 1           ; METRIC 4: the pattern's period
.param PATROWS, 1        ; METRIC 4: rows of the packed table PAT
.param PATBITS, 1        ; METRIC 4: bits of an entry of PAT (1: squares and crosses only)
.param SEG, 0            ; 1: the pattern has segment elements (codes 2-9): two zero guard rows
                         ; between planes (the knight moves k2, k4 read rows y +- 2) and the
                         ; band of rows y - 2t .. y + 2t (not PACKED)
.param MYBITS            ; bits of a row number (ROWS - 1)
.param MXBITS            ; bits of a column number (COLS - 1)
.param PROWS             ; rows of a packed pair table: ceil(NPAIRS / COLS), at least 1
.param SROWS             ; rows of a packed source table: ceil(NSRC / COLS), at least 1
.param STEPSYNC, 0       ; 1: sync after every step (the host may read the waves)
.param RUNOUT, 0         ; 1: run to HORIZON even after every pair has met (for pictures)
.param CROSS, 0          ; c > 0: test only the pairs (i < c <= j), in that order (tables too)
.param NOCOUNT, 0        ; 1: meetings report t only (the waves field comes from count passes)
.param MODE, 0           ; 0: meetings; 1: count only (a pass of the multi-pass run)
                         ; MODE 1 probes midpoints sorted by step (tables PT, PMY, PMX)
.param TBITS, 1          ; MODE 1: bits of a step number
.param PACKED, 0         ; 1: IMAGES images side by side (host.pebble_pond.packing): plane k
                         ; holds source k of every image, each image in its own columns with
                         ; a zero gap column between images; the pair table has one row per
                         ; plane pair and one column per image; SRCY holds each plane's lowest
                         ; source row, SRCY2 its highest
.param IMAGES, 1         ; PACKED: images in the run
.param SIMD, 0           ; PACKED: 1 = test a pair of planes in every image at once: images
                         ; start on 8-PE group boundaries, no two in a group; ACTIVE row p
                         ; holds 1 in the columns of the images whose pair p is left, PMYX
                         ; row p in each group the byte my of its image's pair p (ldx reads
                         ; each image's row my); ROWS <= 256

.equ STRIDE, ROWS + 1 + SEG ; planes share one zero guard row (two with SEG)
.rept SEG
.plane WPAD, 1           ; SEG: a second zero guard row above the first plane
.endr
.plane WAVES, NSRC * STRIDE - 1
.equ WAVES_END, WAVES + NSRC * STRIDE
.plane ONEHOT, COLS      ; row c: 1 in PE c only
.plane ACTIVE, PROWS
.plane PMY, PROWS * MYBITS
.plane PMX, PROWS * MXBITS
.plane SRCY, SROWS * MYBITS
.plane PT, PROWS * TBITS * MODE + 1 - MODE
.plane FROZEN, SROWS     ; 1 bit per source: its wave is no longer needed, skip its dilation
.plane PAT, PATROWS * PATBITS ; METRIC 4: the element of each step of the period
.rept PACKED             ; planes of a packed run only (none otherwise)
.plane SRCY2, SROWS * MYBITS ; each plane's highest source row
.plane MASKS, IMAGES     ; row j: 1 in the columns of image j
.plane MASKALL, 1        ; 1 in the columns of every image, 0 in the gaps (stores of dilations)
.endr
.rept SIMD
.plane PMYX, PROWS       ; SIMD: row p: in every group the row my of its image's pair p
.plane SCRATCH, 1        ; SIMD: the images whose pair met in this test
.endr
.equ PAIRCOLS, COLS + PACKED * (IMAGES - COLS) ; entries in a row of the pair tables

; DST <- the NB-bit number of table TABLE (row stride PR) at table row r10, in the column
; whose one-hot row D holds (ld d, [r11] first): and, gor, bnf (+ addi) = 3-4 cycles a bit
.macro READBITS DST, TABLE, NB, PR
        li   DST, 0
.rept NB, k
        and  a, d, [TABLE + k * PR + r10]
        gor
        bnf  skip
        addi DST, DST, 1 << k
skip:
.endr
.endm

; advance r10 / r11 to the next entry of a packed table
.macro NEXT_ENTRY
        addi r11, r11, 1
        blt  r11, ONEHOT + COLS, same_row
        li   r11, ONEHOT
        addi r10, r10, 1
same_row:
.endm

; advance r10 / r11 to the next entry of a pair table (PAIRCOLS entries a row)
.macro NEXT_PAIR
        addi r11, r11, 1
        blt  r11, ONEHOT + PAIRCOLS, same_row
        li   r11, ONEHOT
        addi r10, r10, 1
same_row:
.endm

; A <- A moved by NL columns towards higher x (NL left reads), NR towards lower x
.macro SHIFT NL, NR
.rept NL
        ld   a, left
.endr
.rept NR
        ld   a, right
.endr
.endm

; SEG lookahead of the segment +-(ex, ey), ey = EY > 0, ex = UL - UR: B <- row my of wave i
; (at r2) dilated, A <- that of wave j (at r3), then to look_test.  A row's pixel x takes
; rows my - ey at x - ex and my + ey at x + ex.  C changes; D (the one-hot row) does not.
.macro LOOKSEG EY, UL, UR
        ld   a, [r2 - EY]
        SHIFT UL, UR
        ld   c, a
        ld   a, [r2 + EY]
        SHIFT UR, UL
        or   c, a, c
        or   b, c, [r2]
        ld   a, [r3 - EY]
        SHIFT UL, UR
        ld   c, a
        ld   a, [r3 + EY]
        SHIFT UR, UL
        or   c, a, c
        or   a, c, [r3]
        b    look_test
.endm

; SEG dilation in place by +-(ex, 1), ex = UL - UR, of rows r1 .. r3 - 1 (B: old row y-1)
.macro DILSEG1 UL, UR
        ld   b, [r1 - 1]
row1:   ld   a, [r1 + 1]            ; old row y+1 at x + ex
        SHIFT UR, UL
        ld   c, a
        ld   a, b                   ; old row y-1 at x - ex
        SHIFT UL, UR
        ld   b, [r1]                ; old row y (row y-1 of the next row)
        lut  a, 0xfe, a, b, c
        st   [r1], a
        addi r1, r1, 1
        blt  r1, r3, row1
        ret
.endm

; SEG dilation in place by +-(ex, 2) (B, C: old rows y-2, y-1)
.macro DILSEG2 UL, UR
        ld   b, [r1 - 2]
        ld   c, [r1 - 1]
row2:   ld   a, [r1 + 2]            ; old row y+2 at x + ex
        SHIFT UR, UL
        ld   d, a
        ld   a, b                   ; old row y-2 at x - ex
        SHIFT UL, UR
        or   d, a, d
        ld   b, c
        ld   c, [r1]                ; old row y
        or   a, c, d
        st   [r1], a
        addi r1, r1, 1
        blt  r1, r3, row2
        ret
.endm

start:  edge 1                      ; the one-hot rows: a 1 enters at PE 0, moves right
        ld   a, 0
        ld   a, left
        edge 0
        li   r1, ONEHOT
        li   r15, COLS
onehot: st   [r1], a
        ld   a, left
        addi r1, r1, 1
        loop r15, onehot
        li   r12, 0
        li   r7, 0
        li   r0, MODE
        bne  r0, 0, count_mode
        li   r0, RUNOUT
        bne  r0, 0, step
        beq  r13, 0, done
step:   addi r12, r12, 1
        li   r0, 1
        sub  r7, r0, r7             ; r7 = t mod 2
        call kind
        call detect
        li   r0, RUNOUT
        bne  r0, 0, run_on
        beq  r13, 0, done
run_on: beq  r12, HORIZON, done
        call dilate_all
        li   r0, STEPSYNC
        beq  r0, 0, step
        sync                        ; waves of step t for the host
step_sync_done:
        b    step
done:   halt

; --- MODE 1: count only.  At the start of step t (waves of step t-1) probe the listed
; midpoints whose step is t, count the waves covering each, sync with the count in r9.
count_mode:
        li   r5, 0                  ; r5 / r6: table row / one-hot row of the next entry
        li   r6, ONEHOT
        beq  r13, 0, done
count_step:
        addi r12, r12, 1
        li   r0, 1
        sub  r7, r0, r7
        call kind
        call count_due
        beq  r13, 0, done
        call dilate_all
        b    count_step

count_due:
        mov  r10, r5
        mov  r11, r6
due_next:
        beq  r13, 0, due_done
        ld   d, [r11]
        READBITS r8, PT, TBITS, PROWS
        bne  r8, r12, due_done      ; the next entry is for a later step
        READBITS r8, PMY, MYBITS, PROWS
        READBITS r4, PMX, MXBITS, PROWS
        addi r4, r4, ONEHOT
        li   r9, 0
        li   r1, WAVES
        add  r1, r1, r8
        li   r15, NSRC
        ld   c, [r4]
due_count:
        and  a, c, [r1]
        gor
        bnf  due_count_next
        addi r9, r9, 1
due_count_next:
        addi r1, r1, STRIDE
        loop r15, due_count
        addi r13, r13, -1
        sync                        ; the host reads r9
        NEXT_ENTRY
        b    due_next
due_done:
        mov  r5, r10
        mov  r6, r11
        ret

; r14 <- 1 when step t dilates by the square, 0 by the cross (METRIC 4: the element code)
kind:   li   r0, METRIC
        li   r14, 1
        beq  r0, 2, kind_done
        li   r14, 0
        beq  r0, 3, kind_done
        mov  r14, r7                ; octagonal, square first: square on odd t
        beq  r0, 0, kind_done
        bne  r0, 1, kind_table
        li   r14, 1                 ; cross first: square on even t
        sub  r14, r14, r7
kind_done:
        ret
kind_table:                         ; r14 <- entry (t-1) mod PLEN of PAT (r1, r10, r11, D change)
        addi r1, r12, -1
kind_mod:
        blt  r1, PLEN, kind_row
        addi r1, r1, -PLEN
        b    kind_mod
kind_row:
        li   r10, 0
        addi r11, r1, ONEHOT
kind_col:
        blt  r11, ONEHOT + COLS, kind_read
        addi r11, r11, -COLS
        addi r10, r10, 1
        b    kind_col
kind_read:
        ld   d, [r11]
        READBITS r14, PAT, PATBITS, PATROWS
        ret

; --- the pair tests of step t ---------------------------------------------------------
detect:
.rept SIMD
        b    detect_simd
.endr
        li   r5, WAVES
        li   r6, WAVES + STRIDE
        li   r0, CROSS
        beq  r0, 0, detect_go
        li   r6, WAVES + CROSS * STRIDE ; only pairs of a plane below CROSS with one above
detect_go:
        li   r10, 0
        li   r11, ONEHOT
        bge  r6, WAVES_END, detect_done
pair:
.rept PACKED
        ld   a, [ACTIVE + r10]      ; a new pair of planes: has any image this pair left?
        gor
        bf   pair_entry
        addi r10, r10, 1            ; no: the next pair of planes
        b    pair_planes_next
.endr
pair_entry:
        ld   d, [r11]               ; D: the one-hot row of this pair's table column
        and  a, d, [ACTIVE + r10]
        gor
        bnf  pair_next              ; met already
        READBITS r8, PMY, MYBITS, PROWS
        add  r2, r5, r8
        add  r3, r6, r8
.rept SEG
        bge  r14, 2, look_seg
.endr
        beq  r14, 0, look_cross
        ld   a, [r2 - 1]            ; square: rows my-1, my, my+1, then left and right
        or   a, a, [r2]
        or   a, a, [r2 + 1]
        lut  b, 0xfe, left, a, right
        ld   a, [r3 - 1]
        or   a, a, [r3]
        or   a, a, [r3 + 1]
        lut  a, 0xfe, left, a, right
        b    look_test
look_cross:
        ld   a, [r2]                ; cross: row my with left and right, then rows my-1, my+1
        lut  a, 0xfe, left, a, right
        or   a, a, [r2 - 1]
        or   b, a, [r2 + 1]
        ld   a, [r3]
        lut  a, 0xfe, left, a, right
        or   a, a, [r3 - 1]
        or   a, a, [r3 + 1]
look_seg:                           ; SEG: a segment element: row my dilated, from rows my +- ey
.rept SEG                           ; (a label outside .rept: the label of its first word)
        beq  r14, 2, look_h
        beq  r14, 3, look_v
        beq  r14, 4, look_d
        beq  r14, 5, look_a
        beq  r14, 6, look_k1
        beq  r14, 7, look_k2
        beq  r14, 8, look_k3
look_k4:                ; +-(1, -2): as (-1, 2)
        LOOKSEG 2, 0, 1
look_h: ld   a, [r2]                ; +-(1, 0): row my with left and right
        lut  b, 0xfe, left, a, right
        ld   a, [r3]
        lut  a, 0xfe, left, a, right
        b    look_test
look_v:
        LOOKSEG 1, 0, 0
look_d:
        LOOKSEG 1, 1, 0
look_a:                ; +-(1, -1): as (-1, 1)
        LOOKSEG 1, 0, 1
look_k1:
        LOOKSEG 1, 2, 0
look_k2:
        LOOKSEG 2, 1, 0
look_k3:                ; +-(2, -1): as (-2, 1)
        LOOKSEG 1, 0, 2
.endr
look_test:
        and  a, a, b
.rept PACKED
        and  a, a, [MASKS - ONEHOT + r11] ; only the columns of this entry's image
.endr
        gor
        bnf  pair_next
        call meet
pair_next:
        NEXT_PAIR
.rept PACKED
        bne  r11, ONEHOT, pair_entry ; the same two planes in the next image
.endr
pair_planes_next:
        addi r6, r6, STRIDE
        blt  r6, WAVES_END, pair
        addi r5, r5, STRIDE
        li   r0, CROSS
        bne  r0, 0, cross_next
        addi r6, r5, STRIDE
        blt  r6, WAVES_END, pair
        ret
cross_next:
        li   r6, WAVES + CROSS * STRIDE
        blt  r5, WAVES + CROSS * STRIDE, pair
detect_done:
        ret

; --- a meeting: clear the pair's ACTIVE bit, count the waves at the midpoint, report -----
meet:
.rept 1 - SIMD
        ld   a, [ACTIVE + r10]
        andn a, a, [r11]
.endr
.rept SIMD
        ld   a, [ACTIVE + r10]      ; SIMD: the image's columns of the plane pair's row
        andn a, a, [MASKS - ONEHOT + r11]
.endr
        st   [ACTIVE + r10], a
        addi r13, r13, -1
        li   r0, NOCOUNT
        bne  r0, 0, not_j
        READBITS r4, PMX, MXBITS, PROWS
        addi r4, r4, ONEHOT         ; r4: the one-hot row of column mx
        li   r9, 0
        li   r1, WAVES
        add  r1, r1, r8             ; row my of wave 0
        li   r15, NSRC
        ld   c, [r4]                ; C: the one-hot row of column mx
count:  and  a, c, [r1]
        gor
        bnf  count_next
        addi r9, r9, 1
count_next:
        addi r1, r1, STRIDE
        loop r15, count
        and  a, c, [r2]             ; not i itself
        gor
        bnf  not_i
        addi r9, r9, -1
not_i:  and  a, c, [r3]             ; nor j
        gor
        bnf  not_j
        addi r9, r9, -1
not_j:  sync                        ; the host reads r5, r6, r12, r9
        ret

; --- SIMD (packed): the pair tests of a pair of planes in every image at once ----------
detect_simd:                        ; (a label outside .rept: the label of its first word)
.rept SIMD
        li   r5, WAVES
        li   r6, WAVES + STRIDE
        li   r10, 0                 ; r10: the pair of planes (a row of ACTIVE, PMYX, PMY, PMX)
        bge  r6, WAVES_END, simd_done
simd_pair:
        ld   a, [ACTIVE + r10]      ; any image with this pair still to meet?
        gor
        bnf  simd_next
        ld   c, [PMYX + r10]        ; C: in every group, its image's row my
        beq  r14, 0, simd_cross
        ldx  a, [-1 + r5 + c]       ; square: rows my-1, my, my+1, then left and right
        ldx  d, [0 + r5 + c]
        or   a, a, d
        ldx  d, [1 + r5 + c]
        or   a, a, d
        lut  b, 0xfe, left, a, right
        ldx  a, [-1 + r6 + c]
        ldx  d, [0 + r6 + c]
        or   a, a, d
        ldx  d, [1 + r6 + c]
        or   a, a, d
        lut  a, 0xfe, left, a, right
        b    simd_test
simd_cross:
        ldx  a, [0 + r5 + c]        ; cross: row my with left and right, then rows my-1, my+1
        lut  a, 0xfe, left, a, right
        ldx  d, [-1 + r5 + c]
        or   a, a, d
        ldx  d, [1 + r5 + c]
        or   b, a, d
        ldx  a, [0 + r6 + c]
        lut  a, 0xfe, left, a, right
        ldx  d, [-1 + r6 + c]
        or   a, a, d
        ldx  d, [1 + r6 + c]
        or   a, a, d
simd_test:
        and  a, a, b
        and  a, a, [ACTIVE + r10]   ; the images still to meet, not the gaps
        gor
        bnf  simd_next
        call simd_meets
simd_next:
        addi r10, r10, 1
        addi r6, r6, STRIDE
        blt  r6, WAVES_END, simd_pair
        addi r5, r5, STRIDE
        addi r6, r5, STRIDE
        blt  r6, WAVES_END, simd_pair
simd_done:
        ret

; A holds the columns where the pair met: a meeting for every image among them
simd_meets:
        st   [SCRATCH], a
        li   r11, ONEHOT            ; r11 - ONEHOT: the image
simd_image:
        ld   a, [SCRATCH]
        and  a, a, [MASKS - ONEHOT + r11]
        gor
        bnf  simd_image_next
        ld   d, [r11]               ; D: the one-hot row of the image's table column
        READBITS r8, PMY, MYBITS, PROWS
        add  r2, r5, r8
        add  r3, r6, r8
        call meet
simd_image_next:
        addi r11, r11, 1
        blt  r11, ONEHOT + IMAGES, simd_image
        ret
.endr

; --- dilate every wave by the element of step t ----------------------------------------
dilate_all:
        li   r2, WAVES              ; (dilate keeps r2; r5 and r6 are left alone)
        li   r10, 0
        li   r11, ONEHOT
.rept PACKED
        ld   e, [MASKALL]           ; no store reaches a gap column: waves stay in their image
.endr
dilate_next:
        ld   d, [r11]
        and  a, d, [FROZEN + r10]
        gor
        bf   dilate_skip            ; the host froze this wave
        READBITS r1, SRCY, MYBITS, SROWS
.rept PACKED
        READBITS r4, SRCY2, MYBITS, SROWS ; the plane's highest source row
.endr
        call dilate
dilate_skip:
        NEXT_ENTRY
        addi r2, r2, STRIDE
        blt  r2, WAVES_END, dilate_next
.rept PACKED
        ld   e, 1
.endr
        ret

; dilate the wave of a source at row r1 whose plane starts at r2, rows y-t .. y+t only
; (r1, r3, r4 change; r2 does not)
dilate: sub  r3, r1, r12            ; lo = y - t, at least 0
.rept SEG
        sub  r3, r3, r12            ; SEG: y - 2t (a knight move climbs 2 rows)
.endr
        bge  r3, 0, lo_ok
        li   r3, 0
lo_ok:
.rept 1 - PACKED
        add  r4, r1, r12            ; hi = y + t, at most ROWS - 1
.endr
.rept SEG
        add  r4, r4, r12            ; SEG: y + 2t
.endr
.rept PACKED
        add  r4, r4, r12            ; packed: hi = highest y + t
.endr
        blt  r4, ROWS, hi_ok
        li   r4, ROWS - 1
hi_ok:  add  r1, r2, r3             ; r1: address of row lo
        add  r3, r2, r4
        addi r3, r3, 1              ; r3: one past row hi
        addi r4, r3, -2             ; groups of three rows while r1 < r4
.rept SEG
        bge  r14, 2, segment
.endr
        beq  r14, 0, cross
        ld   b, [r1 - 1]            ; square: B = old row y-1, C = old row y
        ld   c, [r1]
        bge  r1, r4, square_tail
square3:
        ld   d, [r1 + 1]
        lut  a, 0xfe, b, c, d
        lut  a, 0xfe, left, a, right
        st   [r1], a
        ld   b, [r1 + 2]
        lut  a, 0xfe, c, d, b
        lut  a, 0xfe, left, a, right
        st   [r1 + 1], a
        ld   c, [r1 + 3]
        lut  a, 0xfe, d, b, c
        lut  a, 0xfe, left, a, right
        st   [r1 + 2], a
        addi r1, r1, 3
        blt  r1, r4, square3
square_tail:
        bge  r1, r3, square_done
square1:
        ld   d, [r1 + 1]
        lut  a, 0xfe, b, c, d
        lut  a, 0xfe, left, a, right
        st   [r1], a
        ld   b, c
        ld   c, d
        addi r1, r1, 1
        blt  r1, r3, square1
square_done:
        ret
cross:  ld   b, [r1 - 1]            ; cross: B = old row y-1
        bge  r1, r4, cross_tail
cross3: ld   a, [r1]
        ld   c, a
        lut  a, 0xfe, left, a, right
        lut  a, 0xfe, a, b, [r1 + 1]
        st   [r1], a
        ld   a, [r1 + 1]
        ld   d, a
        lut  a, 0xfe, left, a, right
        lut  a, 0xfe, a, c, [r1 + 2]
        st   [r1 + 1], a
        ld   a, [r1 + 2]
        ld   b, a
        lut  a, 0xfe, left, a, right
        lut  a, 0xfe, a, d, [r1 + 3]
        st   [r1 + 2], a
        addi r1, r1, 3
        blt  r1, r4, cross3
cross_tail:
        bge  r1, r3, cross_done
cross1: ld   a, [r1]
        ld   c, a
        lut  a, 0xfe, left, a, right
        lut  a, 0xfe, a, b, [r1 + 1]
        st   [r1], a
        ld   b, c
        addi r1, r1, 1
        blt  r1, r3, cross1
cross_done:
        ret

; --- SEG: dilation by a segment element (code r14 >= 2), rows r1 .. r3 - 1 -------------
segment:                            ; (a label outside .rept: the label of its first word)
.rept SEG
        beq  r14, 2, seg_h
        beq  r14, 3, seg_v
        beq  r14, 4, seg_d
        beq  r14, 5, seg_a
        beq  r14, 6, seg_k1
        beq  r14, 7, seg_k2
        beq  r14, 8, seg_k3
seg_k4:                ; +-(1, -2): as (-1, 2)
        DILSEG2 0, 1
seg_h:  ld   a, [r1]                ; +-(1, 0): each row with its left and right
        lut  a, 0xfe, left, a, right
        st   [r1], a
        addi r1, r1, 1
        blt  r1, r3, seg_h
        ret
seg_v:
        DILSEG1 0, 0
seg_d:
        DILSEG1 1, 0
seg_a:                ; +-(1, -1): as (-1, 1)
        DILSEG1 0, 1
seg_k1:
        DILSEG1 2, 0
seg_k2:
        DILSEG2 1, 0
seg_k3:                ; +-(2, -1): as (-2, 1)
        DILSEG1 0, 2
.endr
