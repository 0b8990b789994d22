"""The closed loop of many robots with their plants in SIMD lanes (issue 8's batched path).

:func:`~._core.drive` runs one robot's samples: measure, control, log, then the plant's
substeps with the guard and the monitors after each. Here the robots of a group (up to
:data:`~bipedlab.dynamics.lanes.LANES`, one structure, one control period and substep) take
their samples side by side: each robot's sample begins as in ``drive``
(:func:`~._core._begin_sample`: the same measurement, law and log), then the plants of all
robots of the group are advanced together over the sample, one per SIMD lane
(:func:`bipedlab.dynamics.lanes.rk4_record`, which records every substep), and each robot's
substeps are replayed through the scalar loop's own monitors
(:func:`~._core._monitor_contact_on`, :func:`~._core._guard`, :func:`~._core._monitor_state`)
in the order :func:`~._core._advance` calls them. The hybrid logic thus still exists once.

A robot whose substep is anything but routine — the touchdown guard crossing zero, a mass
matrix that is not positive definite, a non-finite state — leaves the lanes at the start of
that substep: the scalar :func:`~._core.advance` takes it from there (locating the event on
its own trajectory, the impact, the relabelling) to the end of the sample, and a sample that
does not span whole substeps (the one after an impact, the run's last, a timed exchange) is
advanced by the scalar code altogether. The robot rejoins the lanes at its next full sample.

Most samples need no replay at all: :func:`_screen` runs the monitors' tests on the whole
record at once, lane-parallel, and a robot whose substeps all pass them by a margin (and
whose state needs no episode bookkeeping, :func:`_load_screen`) takes the record's last state
and its logged reaction from :func:`_quiet`, which is what the replay would give, bit for bit.

Each lane's arithmetic is elementwise: a robot's trajectory does not depend on the other
robots of its group nor on its lane, so a sweep gives the same rows however its runs are
grouped. It is not bitwise that of :func:`bipedlab.simulate`: the lane derivative pairs
operations differently (FMA contraction in vector code) and takes the accepted state's sine
and cosine from a polynomial instead of libm; the two agree to rounding per substep (tested).
"""

from __future__ import annotations

import numpy as np

from .._jit import njit, prange
from ..dynamics import kernels as K
from ..dynamics import lanes as LN
from ..dynamics import lanes_codegen as LC
from ..terrain import FLAT
from . import _core as C

_LEAF = C._LEAF
_INLINE = C._INLINE
if LN.LANES != 8:  # _screen_lanes's stack array has the literal width 8
    raise ImportError(f"_lanes_loop assumes LANES == 8, got {LN.LANES}")


@njit(**_INLINE)
def _robot(i, r, T, t_off, Lg, lg_off, Ev, ev_off, Im, im_off, cp, cp_off, cs, cs_off, rp, rp_off, nm, nm_off,
           nt, nt_off, scratch, D, Da, Xw, W, n, n_in):  # fmt: skip
    """Robot i's (member r's) slices of the batch's arrays and its loop workspaces.

    The 2-D arrays (log, events, impacts, noise) are stacked row-wise (``Lg[lg_off[i] :
    lg_off[i + 1]]`` its log rows) and the 2-D workspaces are rows of ``D, Da, Xw, W``, so that
    a robot's views cost no reshape at each sample.
    """
    ws, wk, tau, qd, dqd, e = C._workspaces(scratch[i], n, n_in, D[r], Da[r], Xw[r], W[r])
    return (
        T[t_off[i] : t_off[i + 1]],
        Lg[lg_off[i] : lg_off[i + 1]],
        Ev[ev_off[i] : ev_off[i + 1]],
        Im[im_off[i] : im_off[i + 1]],
        cp[cp_off[i] : cp_off[i + 1]],
        cs[cs_off[i] : cs_off[i + 1]],
        rp[rp_off[i] : rp_off[i + 1]],
        nm[nm_off[i] : nm_off[i + 1]],
        nt[nt_off[i] : nt_off[i + 1]],
        ws, wk, tau, qd, dqd, e,
    )  # fmt: skip


@njit(**_INLINE)
def _gather(R, st, width, q, out, count):
    """out[:count] = lane q of record R's block st (``width`` rows of LANES)."""
    base = st * width * LN.LANES + q
    for i in range(count):
        out[i] = R[base + i * LN.LANES]


@njit(**_INLINE)
def _replay(q, Ps, P, T, RL, O, X, Ev, Im, tau, t_next, n, ws, Rx, Ra, Rs, Rc, Rok, steps, h):
    """Robot in lane q: its recorded substeps through the monitors (as :func:`_core._advance`).

    Returns the code :func:`_core.advance` would: REACHED, IMPACT or TERMINATED. Hands over to
    :func:`_core.advance` at the first substep that is not routine (see the module notes).
    """
    s, c, D, acc, s0, c0, xnew, xtry, pos, vel, Da, Xw, W, s1, c1, buf, dtp, imp, vb, rr = ws
    x = X[C.X_STATE : C.X_STATE + 2 * n]
    m = 2 * n
    touchdown = int(O[C.O_EXCHANGE]) == C.EX_TOUCHDOWN
    t0 = X[C.X_T]
    g_known = False
    g_x = 0.0
    _gather(Rs, 0, n, q, s0, n)
    _gather(Rc, 0, n, q, c0, n)
    for j in range(steps):
        tj = t0 + j * h
        _gather(Rx, j + 1, m, q, xnew, m)
        _gather(Rs, j + 1, n, q, s1, n)
        _gather(Rc, j + 1, n, q, c1, n)
        routine = Rok[j * LN.LANES + q] == 1.0 and C._finite(xnew)
        armed = touchdown and X[C.X_ARMED] > 0.0
        g1 = 0.0
        if routine and armed:
            g0 = g_x if g_known else C._guard(P, T, X, x, n, pos, vel, s0, c0)
            g1 = C._guard(P, T, X, xnew, n, pos, vel, s1, c1)
            routine = not (g0 > 0.0 and g1 <= 0.0)
        X[C.X_T] = tj
        if not routine:
            # From this substep's start on, the scalar loop (x holds that state). Its first
            # substep's reaction would overwrite the sample's (logged) one: keep it.
            r0 = rr[0]
            r1 = rr[1]
            code = C.advance(Ps, T, RL, O, X, Ev, Im, tau, t_next, n, ws)
            if j > 0:
                rr[0] = r0
                rr[1] = r1
            return code
        _gather(Ra, j, n, q, acc, n)
        C._monitor_contact_on(P, T, O, X, Ev, x, acc, n, s0, c0, vel)
        if j == 0:
            rr[0] = vel[0]
            rr[1] = vel[1]
        if X[C.X_STATUS] != C.RUNNING:
            return C.TERMINATED
        for i in range(m):
            x[i] = xnew[i]
        for i in range(n):
            s0[i] = s1[i]
            c0[i] = c1[i]
        g_known = armed
        g_x = g1
        X[C.X_T] = t_next if j == steps - 1 else t0 + (j + 1) * h
        C._monitor_state(P, T, O, X, Ev, x, n, s0, c0, pos, vel)
        if X[C.X_STATUS] != C.RUNNING:
            return C.TERMINATED
    return C.REACHED


#: Slack of the screen's tests (:func:`_screen`), in the monitors' units (N, m): a lane that
#: passes every test by more than this passes the replay's exact tests too. The screen does
#: the monitors' arithmetic in the same order on the same inputs (so the margin is rounding
#: to spare); it only decides whether the exact replay can be skipped, never a result.
SLACK = 1e-7
#: Watched points the screen's buffer holds (a model with more is always replayed).
NW_MAX = 8
#: Rows of the screen's parameter buffer after the per-link rows (5n + NW_MAX n): the stance
#: weight m g, the stance foot height, the terrain's height, mu, the hip's minimum height, the
#: arming distance, the walking direction, armed, guard watched, and "the screen applies".
(S_MG, S_FY, S_HGT, S_MU, S_HIPMIN, S_ARMD, S_DIR, S_ARMED, S_GUARD, S_APPLIES, S_SIZE) = range(11)
#: A run whose state X has this slot nonzero is always replayed (the tests compare the paths).
X_NO_SCREEN = C.X_SPARE


def screen_rows(n: int) -> int:
    """Rows (of LANES) of the screen's parameter buffer for n links."""
    return 5 * n + NW_MAX * n + S_SIZE


@njit(**_INLINE)
def _load_screen(M, q, P, T, X, O, n, fresh):
    """Lane q of the screen's buffer: robot (P, its stance's parameters; terrain T; state X;
    options O) at the start of its sample. Rows (n each): mu sx and mu sy (mu: the links'
    mass weights), the swing foot's point row times sx and times sy, the hip's times sy, then
    the watched points' rows times sy (NW_MAX * n), then the S_* scalars. The robot's
    constant rows are written only if ``fresh`` (the lane held another robot or stance
    before). Returns the robot's watched-point count."""
    L = LN.LANES
    o = (5 + NW_MAX) * n
    touchdown = int(O[C.O_EXCHANGE]) == C.EX_TOUCHDOWN
    ow = K.watched_offset(P)
    nw = int(P[ow])
    if fresh:
        osx, osy, _, omu, ofoot, ohip, _ = K._off(n)
        # Each row holds a product the monitors form first (w sx, w sy, ...; Python's
        # left-to-right order): the same numbers, a multiply per use saved in the screen.
        for j in range(n):
            sx = P[osx + j]
            sy = P[osy + j]
            M[j * L + q] = P[omu + j] * sx
            M[(n + j) * L + q] = P[omu + j] * sy
            M[(2 * n + j) * L + q] = P[ofoot + j] * sx
            M[(3 * n + j) * L + q] = P[ofoot + j] * sy
            M[(4 * n + j) * L + q] = P[ohip + j] * sy
        for k in range(min(nw, NW_MAX)):
            for j in range(n):
                M[(5 * n + k * n + j) * L + q] = P[ow + 1 + k * n + j] * P[osy + j]
        M[(o + S_MG) * L + q] = P[2] * P[1]
        M[(o + S_HGT) * L + q] = T[1]
        M[(o + S_MU) * L + q] = O[C.O_MU]
        M[(o + S_HIPMIN) * L + q] = O[C.O_HIPMIN]
        M[(o + S_ARMD) * L + q] = O[C.O_ARMD]
        M[(o + S_DIR) * L + q] = O[C.O_DIRECTION]
        M[(o + S_GUARD) * L + q] = 1.0 if touchdown else 0.0
    M[(o + S_FY) * L + q] = X[C.X_FY]
    M[(o + S_ARMED) * L + q] = 1.0 if X[C.X_ARMED] > 0.0 else 0.0
    # The screen covers flat ground, a watched-point count it holds, no monitor episode under
    # way (the replay would extend it) and no stall within the sample.
    applies = int(T[0]) == FLAT and nw <= NW_MAX and X[X_NO_SCREEN] == 0.0
    for slot in range(C.X_ACT_SLIP, C.X_ACT_SCUFF + 1):
        applies = applies and X[slot] == -1.0
    if touchdown:
        applies = applies and C._next_sample_time(O, X) - X[C.X_TSTEP] <= O[C.O_MAXSTEP] - SLACK
    M[(o + S_APPLIES) * L + q] = 1.0 if applies else 0.0
    return nw


@njit(**_INLINE)
def _screen(M, Rx, Ra, Rs, Rc, Rok, steps, n, nw, bad):
    """bad[q] = 0 where every recorded substep of lane q is clearly routine for the monitors.

    Per substep j, lane by lane: the positive-definiteness flag and a finite new state; the
    contact monitor at the substep's start (reaction upward, inside the friction cone:
    :func:`_core._monitor_contact_on`); after it the watched points above the terrain, the hip
    above its minimum (:func:`_core._monitor_state`) and the swing foot: armed, above the
    terrain (no touchdown); not armed, behind the arming distance and not scuffing. Each test
    is passed by more than :data:`SLACK` (or failed, or NaN: bad). Flat ground only
    (:func:`_load_screen`'s S_APPLIES); the torso angle and the stall are tested per robot.

    The catalogue's watched-point counts (4 for the 5-link models, 2 for the kneeless one) get
    copies with the count as a constant: the loop over the lanes then has a straight-line
    body, which LLVM vectorises across the lanes as it does the generated lane kernels. With
    the count read at run time the watched points' loop is the innermost and nothing
    vectorises (~240 against ~75 ns per robot and sample for 4 points; docs/sweeps.md, "The
    lane loop, third round").
    """
    if nw == 4:
        _screen_lanes(M, Rx, Ra, Rs, Rc, Rok, steps, n, 4, bad)
    elif nw == 2:
        _screen_lanes(M, Rx, Ra, Rs, Rc, Rok, steps, n, 2, bad)
    else:
        _screen_lanes(M, Rx, Ra, Rs, Rc, Rok, steps, n, nw, bad)


@njit(**_INLINE)
def _screen_lanes(M, Rx, Ra, Rs, Rc, Rok, steps, n, nw, bad):
    """:func:`_screen` for nw watched points (the lanes innermost, their tests in order)."""
    L = LN.LANES
    m = 2 * n
    o = (5 + NW_MAX) * n
    nbad = K._stack_array(1, 8)[0]  # LANES (literal: see the import-time check); not an argument,
    for q in range(L):  # so LLVM need not check it against the record for overlap
        nbad[q] = 0.0
    for j in range(steps):
        for q in range(L):
            rx = 0.0
            ry = 0.0
            p0 = 0.0
            p1 = 0.0
            hy = 0.0
            fin = 0.0
            for k in range(n):
                sk = Rs[(j * n + k) * L + q]
                ck = Rc[(j * n + k) * L + q]
                d = Rx[(j * m + n + k) * L + q]
                a = Ra[(j * n + k) * L + q]
                d2 = d * d
                rx += M[k * L + q] * (ck * a - sk * d2)  # (w sx) (...), as the monitor forms it
                ry += M[(n + k) * L + q] * (-sk * a - ck * d2)
                s1 = Rs[((j + 1) * n + k) * L + q]
                c1 = Rc[((j + 1) * n + k) * L + q]
                p0 += M[(2 * n + k) * L + q] * s1
                p1 += M[(3 * n + k) * L + q] * c1
                hy += M[(4 * n + k) * L + q] * c1
            for k in range(m):
                v = Rx[((j + 1) * m + k) * L + q]
                fin += v - v  # NaN unless finite
            fy = M[(o + S_FY) * L + q]
            hgt = M[(o + S_HGT) * L + q]
            deep = np.inf  # the lowest watched point (the monitor's starts at 0: no point, no depth)
            for p in range(nw):
                py = 0.0
                for k in range(n):
                    py += M[(5 * n + p * n + k) * L + q] * Rc[((j + 1) * n + k) * L + q]
                deep = min(deep, fy + py - hgt)
            r1 = ry + M[(o + S_MG) * L + q]
            mu = M[(o + S_MU) * L + q]
            cone = min(rx + mu * r1, -rx + mu * r1)
            g = fy + p1 - hgt
            hip = fy + hy - hgt
            armed = M[(o + S_ARMED) * L + q] > 0.0
            away = p0 * M[(o + S_DIR) * L + q] < M[(o + S_ARMD) * L + q] - SLACK
            foot = (armed & (g > SLACK)) | ((not armed) & away & (g > -1e-9 + SLACK))
            foot = foot | (M[(o + S_GUARD) * L + q] == 0.0)
            ok = (Rok[j * L + q] == 1.0) & (fin == 0.0) & (r1 > SLACK) & ((mu < 0.0) | (cone > SLACK))
            ok = ok & (deep > -1e-9 + SLACK) & (hip > M[(o + S_HIPMIN) * L + q] + SLACK) & foot
            nbad[q] += 0.0 if ok else 1.0
    for q in range(L):
        bad[q] = nbad[q]


@njit(**_INLINE)
def _quiet(q, P, O, X, ws, Rx, Ra, Rs, Rc, t_next, n, steps):
    """The replay's outcome for a lane the screen passed, if its torso stays within bounds:
    the state after the last substep, the sample's logged reaction (the contact monitor's at
    the first substep, :func:`_core._monitor_contact_on`'s own arithmetic), REACHED. Returns -1
    (replay instead) if the torso angle leaves its bound at some substep."""
    s, c, D, acc, s0, c0, xnew, xtry, pos, vel, Da, Xw, W, s1, c1, buf, dtp, imp, vb, rr = ws
    L = LN.LANES
    m = 2 * n
    torso = int(O[C.O_TORSO])
    for j in range(1, steps + 1):
        if abs(Rx[(j * m + torso) * L + q]) > O[C.O_TORSOMAX]:
            return -1
    x = X[C.X_STATE : C.X_STATE + m]
    _gather(Rs, 0, n, q, s0, n)
    _gather(Rc, 0, n, q, c0, n)
    _gather(Ra, 0, n, q, acc, n)
    K._ground_reaction(P, s0, c0, x[n:], acc, vel, n)
    rr[0] = vel[0]
    rr[1] = vel[1]
    _gather(Rx, steps, m, q, x, m)
    X[C.X_T] = t_next
    return C.REACHED


@njit(**_INLINE)
def _load_lane(B, Xl, q, P, prow, x, tau, n, k, otau, fresh):
    """Lane q of the lane buffer: robot parameters P[prow] (only if ``fresh``: the lane held
    another robot or stance before), state x, torques tau."""
    L = LN.LANES
    if fresh:
        for row in range(prow.shape[0]):
            B[row * L + q] = P[prow[row]]
    for i in range(2 * n):
        Xl[i * L + q] = x[i]
    for j in range(k):
        B[(otau + j) * L + q] = tau[j]


@njit(**_INLINE)
def _copy_lane(B, Xl, src, dst, rows, m):
    """Lane dst := lane src (the unused lanes run a copy, whose results are discarded)."""
    L = LN.LANES
    for row in range(rows):
        B[row * L + dst] = B[row * L + src]
    for i in range(m):
        Xl[i * L + dst] = Xl[i * L + src]


@njit(**_LEAF)
def drive_group_5_4(members, Ps, T, t_off, RL, O, LIM, X, Lg, lg_off, Ev, ev_off, Im, im_off, kinds, cp,
                    cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt, nt_off, ext, meas, scratch, codes,
                    prow, otau, B, Xl, Rx, Ra, Rs, Rc, Rok, Wk, D, Da, Xw, W, lane_of, rows, stances, M,
                    bad, held):  # fmt: skip
    """Run robots ``members`` (at most LANES indices into the batch's arrays, laid out as for
    :func:`_core.drive_many` but with the 2-D arrays stacked row-wise, see :func:`_robot`) of
    a 5-link, 4-input model to the end of their runs, their plants in lanes.

    All members share the control period O_DT and the substep O_H (``steps`` = O_DT / O_H
    substeps of O_H per full sample) and use RK4. ``prow`` lists the packed-parameter indices
    of the lane buffer's rows (``lanes_codegen.used_parameters``), ``otau`` its first torque
    row; ``B`` (layout rows x LANES), ``Xl`` and the records ``Rx, Ra, Rs, Rc, Rok`` (see
    :func:`bipedlab.dynamics.lanes.rk4_record`, with its scratch ``Wk``), the members' 2-D
    loop workspaces ``D, Da, Xw, W`` (member r's: row r; see :func:`_core._matrices`),
    ``lane_of, rows, stances`` (LANES ints), the screen's buffers ``M`` (:func:`screen_rows`
    x LANES) and ``bad`` (LANES) (:func:`_screen`), and ``held`` (LANES ints: which member
    and stance each lane's parameter rows hold). ``codes[i]`` gets robot i's
    :func:`_core.drive` return code (DONE, or BUFFER_FULL for a run to be continued by
    ``PreparedRun.advance``).

    The body is :func:`_drive_group` with the model's sizes as constants (the lanes'
    generated sizes, see lanes_codegen.SIZES): LLVM unrolls the replay's gathers, guard and
    monitors over the links. One function per size, each compiled only when a batch of its
    size first runs: one function for both sizes took twice as long to compile (471 s against
    232 s for the 5-link body alone, cold, docs/simulator.md), and a user of one model paid
    for both. (Tuples: a call of more than 30 arguments cannot be inlined.)
    """
    views = (T, t_off, Lg, lg_off, Ev, ev_off, Im, im_off, cp, cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt,
             nt_off)  # fmt: skip
    work = (prow, otau, B, Xl, Rx, Ra, Rs, Rc, Rok, Wk, D, Da, Xw, W, lane_of, rows, stances, M, bad, held)
    _drive_group(members, Ps, RL, O, LIM, X, kinds, ext, meas, scratch, codes, views, work, 5, 4)


@njit(**_LEAF)
def drive_group_3_3(members, Ps, T, t_off, RL, O, LIM, X, Lg, lg_off, Ev, ev_off, Im, im_off, kinds, cp,
                    cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt, nt_off, ext, meas, scratch, codes,
                    prow, otau, B, Xl, Rx, Ra, Rs, Rc, Rok, Wk, D, Da, Xw, W, lane_of, rows, stances, M,
                    bad, held):  # fmt: skip
    """:func:`drive_group_5_4` for a 3-link, 3-input model."""
    views = (T, t_off, Lg, lg_off, Ev, ev_off, Im, im_off, cp, cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt,
             nt_off)  # fmt: skip
    work = (prow, otau, B, Xl, Rx, Ra, Rs, Rc, Rok, Wk, D, Da, Xw, W, lane_of, rows, stances, M, bad, held)
    _drive_group(members, Ps, RL, O, LIM, X, kinds, ext, meas, scratch, codes, views, work, 3, 3)


@njit(**_INLINE)
def _drive_group(members, Ps, RL, O, LIM, X, kinds, ext, meas, scratch, codes, views, work, n, n_in):
    """:func:`drive_group_5_4` for n links and n_in inputs (constants in each caller)."""
    (T, t_off, Lg, lg_off, Ev, ev_off, Im, im_off, cp, cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt,
     nt_off) = views  # fmt: skip
    prow, otau, B, Xl, Rx, Ra, Rs, Rc, Rok, Wk, D, Da, Xw, W, lane_of, rows, stances, M, bad, held = work
    L = LN.LANES
    m = 2 * n
    count = members.shape[0]
    steps = int(Rok.shape[0] // L)
    h = O[members[0], C.O_H]
    nrows = B.shape[0] // L
    for r in range(count):
        codes[members[r]] = -1
    # held[q]: which member and stance (2 r + stance) lane q's parameter rows hold, -1 if none.
    for q in range(L):
        held[q] = -1
    while True:
        used = 0
        nw = 0
        for r in range(count):
            i = members[r]
            if codes[i] != -1:
                continue
            Ti, lg, ev, im, cpi, csi, rpi, nmi, nti, ws, wk, tau, qd, dqd, e = _robot(
                i, r, T, t_off, Lg, lg_off, Ev, ev_off, Im, im_off, cp, cp_off, cs, cs_off, rp, rp_off, nm,
                nm_off, nt, nt_off, scratch, D, Da, Xw, W, n, n_in)  # fmt: skip
            Xi = X[i]
            Oi = O[i]
            code = C._begin_sample(Ps[i], Ti, Oi, LIM[i], Xi, lg, ev, im, kinds[i], cpi, csi, rpi, nmi, nti,
                                   ext[i], meas[i], n, n_in, ws, wk, tau, qd, dqd, e)  # fmt: skip
            if code != C.GO:
                codes[i] = code
                continue
            row = int(Xi[C.X_NLOG]) - 1
            stance = int(Xi[C.X_STANCE])
            t_next = C._next_sample_time(Oi, Xi)
            full = abs((t_next - Xi[C.X_T]) - steps * h) <= 1e-12 and int(Oi[C.O_EXCHANGE]) != C.EX_TIMED
            if full:
                xi = Xi[C.X_STATE : C.X_STATE + m]
                fresh = held[used] != 2 * r + stance
                held[used] = 2 * r + stance
                _load_lane(B, Xl, used, Ps[i, stance], prow, xi, tau, n, n_in, otau, fresh)
                nw = max(nw, min(_load_screen(M, used, Ps[i, stance], Ti, Xi, Oi, n, fresh), NW_MAX))
                lane_of[used] = r
                rows[used] = row
                stances[used] = stance
                used += 1
                continue
            code = C.advance(Ps[i], Ti, RL, Oi, Xi, ev, im, tau, t_next, n, ws)
            end = C._end_sample(code, Ps[i], Oi, Xi, lg, kinds[i], cpi, csi, n, n_in, row, stance, ws, tau,
                                qd, dqd, e)  # fmt: skip
            if end == C.DONE:
                codes[i] = C.DONE
        if used == 0:
            done = True
            for r in range(count):
                if codes[members[r]] == -1:
                    done = False
            if done:
                return
            continue
        for q in range(used, L):
            _copy_lane(B, Xl, 0, q, nrows, m)
            held[q] = -1
        LN.rk4_record(B, Xl, h, steps, n, n_in, Rx, Ra, Rs, Rc, Rok, Wk)
        _screen(M, Rx, Ra, Rs, Rc, Rok, steps, n, nw, bad)
        o_applies = ((5 + NW_MAX) * n + S_APPLIES) * L
        for q in range(used):
            r = lane_of[q]
            i = members[r]
            Ti, lg, ev, im, cpi, csi, rpi, nmi, nti, ws, wk, tau, qd, dqd, e = _robot(
                i, r, T, t_off, Lg, lg_off, Ev, ev_off, Im, im_off, cp, cp_off, cs, cs_off, rp, rp_off, nm,
                nm_off, nt, nt_off, scratch, D, Da, Xw, W, n, n_in)  # fmt: skip
            Xi = X[i]
            Oi = O[i]
            stance = stances[q]
            t_next = C._next_sample_time(Oi, Xi)
            code = -1
            if bad[q] == 0.0 and M[o_applies + q] == 1.0:
                code = _quiet(q, Ps[i, stance], Oi, Xi, ws, Rx, Ra, Rs, Rc, t_next, n, steps)
            if code == -1:
                code = _replay(q, Ps[i], Ps[i, stance], Ti, RL, Oi, Xi, ev, im, tau, t_next, n, ws, Rx, Ra,
                               Rs, Rc, Rok, steps, h)  # fmt: skip
            end = C._end_sample(code, Ps[i], Oi, Xi, lg, kinds[i], cpi, csi, n, n_in, rows[q], stance, ws,
                                tau, qd, dqd, e)  # fmt: skip
            if end == C.DONE:
                codes[i] = C.DONE


@njit(**_INLINE)
def _group_work(n, nrows, steps):
    """The workspaces of one group (``B`` to ``held`` of :func:`drive_group_5_4`), allocated."""
    L = LN.LANES
    Rx, Ra, Rs, Rc, Rok, Wk = LN.record_buffers(n, steps)
    ints = np.zeros(4 * L, dtype=np.int64)
    B, Xl = np.zeros(nrows * L), np.zeros(2 * n * L)
    D, Da = np.zeros((L, n, n)), np.zeros((L, n + 2, n + 2))
    Xw, W = np.zeros((L, 4, n + 2)), np.zeros((L, 8, 2 * n))
    M, bad = np.zeros(((5 + NW_MAX) * n + S_SIZE) * L), np.zeros(L)
    lane_of, rows, stances, held = ints[:L], ints[L : 2 * L], ints[2 * L : 3 * L], ints[3 * L :]
    return B, Xl, Rx, Ra, Rs, Rc, Rok, Wk, D, Da, Xw, W, lane_of, rows, stances, M, bad, held


# One parallel loop per size, so that each size compiles on its own (see drive_group_5_4).
@njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def drive_lanes_5_4(groups, sizes, Ps, T, t_off, RL, O, LIM, X, Lg, lg_off, Ev, ev_off, Im, im_off,
                    kinds, cp, cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt, nt_off, ext, meas,
                    scratch, codes, prow, otau, nrows, steps):  # fmt: skip
    """:func:`drive_group_5_4` for every group, ``numba.prange`` over them (see :func:`drive_lanes`)."""
    for g in prange(groups.shape[0]):
        work = _group_work(5, nrows, steps)
        drive_group_5_4(groups[g, : sizes[g]], Ps, T, t_off, RL, O, LIM, X, Lg, lg_off, Ev, ev_off, Im,
                        im_off, kinds, cp, cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt, nt_off, ext,
                        meas, scratch, codes, prow, otau, *work)  # fmt: skip


@njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def drive_lanes_3_3(groups, sizes, Ps, T, t_off, RL, O, LIM, X, Lg, lg_off, Ev, ev_off, Im, im_off,
                    kinds, cp, cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt, nt_off, ext, meas,
                    scratch, codes, prow, otau, nrows, steps):  # fmt: skip
    """:func:`drive_group_3_3` for every group, ``numba.prange`` over them (see :func:`drive_lanes`)."""
    for g in prange(groups.shape[0]):
        work = _group_work(3, nrows, steps)
        drive_group_3_3(groups[g, : sizes[g]], Ps, T, t_off, RL, O, LIM, X, Lg, lg_off, Ev, ev_off, Im,
                        im_off, kinds, cp, cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt, nt_off, ext,
                        meas, scratch, codes, prow, otau, *work)  # fmt: skip


def drive_lanes(groups, sizes, Ps, T, t_off, RL, O, LIM, X, Lg, lg_off, Ev, ev_off, Im, im_off, kinds, cp,
                cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt, nt_off, ext, meas, scratch, codes, prow, otau,
                nrows, steps):  # fmt: skip
    """Run every group (rows of ``groups``, ``sizes[g]`` members each) to the end, the
    groups spread over numba's threads; the lane workspaces are allocated per group.

    Chooses the compiled loop of the batch's model size (:func:`drive_lanes_5_4` or
    :func:`drive_lanes_3_3`) here, in Python, so that only that size is ever compiled.
    """
    size = (int(Ps[0, 0, 0]), int(Ps[0, 0, 3]))
    loop = _LOOPS.get(size)
    if loop is None:
        have = " and ".join(map(str, _LOOPS))
        raise ValueError(f"the lanes have code for (links, inputs) = {have}, got {size}")
    loop(groups, sizes, Ps, T, t_off, RL, O, LIM, X, Lg, lg_off, Ev, ev_off, Im, im_off, kinds, cp,
         cp_off, cs, cs_off, rp, rp_off, nm, nm_off, nt, nt_off, ext, meas, scratch, codes, prow, otau,
         nrows, steps)  # fmt: skip


#: The compiled loop of each generated lane size (lanes_codegen.SIZES), in that order.
_LOOPS = {(5, 4): drive_lanes_5_4, (3, 3): drive_lanes_3_3}
if tuple(_LOOPS) != LC.SIZES:
    raise ImportError(f"_lanes_loop has loops for {tuple(_LOOPS)}, lanes_codegen generates {LC.SIZES}")
