; grey_erode3_blocked: 8-bit grey erosion by the 3x3 square in byte mode (model v2), blocked
; layout: DST(y, x) = min of SRC over the 3x3 neighbourhood, borders as scipy.ndimage's mode
; "reflect" (host.grey_blocked.erode3_blocked lays the image out; see grey3x3_blocked.inc).
; Cycles (R = ROWS, S = SLICES, Q = (R - 2) / 3, 0 if R = 1, NP = ceil(Q / UNROLL);
; body(h) = (h + 2) * R - [R = 1] + [NP >= 1] * (1 + 2 * NP + [Q % UNROLL != 0])):
; S = 1: 3 + body(2); S >= 2: 4 + S * body(3) + [S >= 3] * 2 * (S - 1).
.param ROWS
.param SLICES, 1
.param UNROLL, 16
.plane SRC, ROWS, SLICES
.plane DST, ROWS, SLICES
.input SRC
.output DST
.include "grey3x3_blocked.inc"
        edge 1                          ; end groups read 255: neutral for the minimum
        GREY3X3_BLOCKED bmin3
