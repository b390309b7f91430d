"""Array layouts of the compiled two-body kernel (:mod:`.kernel`) and its front door
(:mod:`.many`), without numba: per-case parameters, settings, outputs, status codes.

The first fields are the drag-area-growth kernel's (solve.trajectory.layout, M being
the whole system's mass there), so that its density and added-mass functions read the
same vector."""

from ..trajectory import layout as _tr

# per-case parameters: the trajectory kernel's first ones, then the two bodies'
M, D0, CDSF, J, CK, RELAX, VL, GAM0, RHOC, ALT, GROUND, NST, FORM, G = (
    _tr.M, _tr.D0, _tr.CDSF, _tr.J, _tr.CK, _tr.RELAX, _tr.VL, _tr.GAM0, _tr.RHOC, _tr.ALT,
    _tr.GROUND, _tr.NST, _tr.FORM, _tr.G)
(MC, MB, CDSB, KR, CR, LR, VS, TF, TK, T_END, HALF, FLOOR, CONSTANT) = range(14, 27)
NPARAM = 27
# settings
S_RTOL, S_ATOL, S_SUB, S_MAXEV, S_MAXPIECES = range(5)
# outputs
(O_SNATCH, O_TSNATCH, O_OPEN, O_TOPEN, O_PEAK, O_TPEAK, O_STRAIN, O_FILL, O_TEND, O_GROUND,
 O_STATUS, O_EVALS, O_STEPS) = range(13)
NOUT = 13
# status codes (many.STATUS_MESSAGES)
OK, BUDGET, PIECES, FAILED = 0, 1, 2, 3
