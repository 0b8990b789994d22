"""The hybrid simulator: events, integration, monitors, statuses, determinism, bad options.

The walking scenario used throughout: ``tzafestas-small`` under computed torque holding an
"A-frame" posture (straight stance knee, hips at +-a, swing knee flexed by k). Started leaning
back with forward rates, the robot vaults over its stance leg, the swing foot comes down ahead,
and it keeps stepping (~0.33 s steps): a real sequence of touchdowns, impacts and exchanges.
"""

from __future__ import annotations

import hashlib
import math
import subprocess
import sys
import time

import numpy as np
import pytest

from bipedlab import Flat, HeightFunction, Stairs, Status, TimedExchange, models, simulate
from bipedlab.control import AbstractController, ComputedTorque, Passive
from bipedlab.sim import EventKind
from plain_rk4 import plain_rk4

A, KNEE, RATE = 0.25, 0.2, 1.4
MODEL = models.get("tzafestas-small")
TH0 = np.array([-A, -A, 0.0, -A, -A - KNEE])
DTH0 = np.array([RATE, RATE, 0.0, 0.0, 0.0])
Q_REF = np.array([0.0, A, A, KNEE])


def walker(**kw):
    return ComputedTorque(MODEL, Q_REF, bandwidth=kw.pop("bandwidth", 25.0))


def walk(**kw):
    opts = dict(initial=(TH0, DTH0), steps=10, duration=8.0, contact="record", mu=None)
    opts.update(kw)
    return simulate(MODEL, walker(), **opts)


@pytest.fixture(scope="module")
def reference_walk():
    return walk()


def test_walk_takes_ten_steps(reference_walk):
    r = reference_walk
    assert r.status == Status.COMPLETED_STEPS and r.success
    assert r.n_steps == 10
    assert all(i.step_length > 0.1 for i in r.impacts)
    # Each impact was located on the ground: the new stance foot's height is the terrain's.
    for imp in r.impacts:
        assert abs(imp.foot[1]) <= 1e-10
    # The log restarts the stance labelling at each exchange.
    assert set(np.unique(r.step)) == set(range(11))
    assert np.all(np.diff(r.t) >= 0)


def test_touchdown_time_located_to_1e9_s(reference_walk):
    """The guard's root along the integrator's own trajectory: |g| <= |v_y| * 1e-9."""
    for imp in reference_walk.impacts:
        vy = (MODEL.engine.point_jacobian("swing_foot", imp.theta, imp.stance_before) @ imp.dtheta_minus)[1]
        height = imp.foot[1]
        assert vy < 0.0
        assert abs(height) <= abs(vy) * 1e-9 + 1e-15


def test_impacts_recorded_with_invariants(reference_walk):
    eng = MODEL.engine
    for imp in reference_walk.impacts:
        r = MODEL.impact(imp.theta, imp.dtheta_minus, imp.stance_before)
        assert np.allclose(r.dtheta, imp.dtheta_plus, rtol=0, atol=1e-12)
        assert np.allclose(r.impulse, imp.impulse, rtol=0, atol=1e-12)
        ke0 = eng.kinetic_energy(imp.theta, imp.dtheta_minus, imp.stance_before)
        v = np.concatenate([imp.dtheta_plus, imp.trailing_foot_velocity])
        assert 0.5 * v @ eng.flight_mass_matrix(imp.theta, imp.stance_before) @ v <= ke0
        assert imp.admissible == bool(np.all(imp.margins > 0))


def test_rk4_and_adaptive_agree_at_every_impact(reference_walk):
    """Issue target: <= 1e-5 rad in every angle at every impact over a 10-step walk."""
    ref = walk(method="adaptive", rtol=1e-11, atol=1e-12)
    rk4 = reference_walk
    assert ref.n_steps == rk4.n_steps == 10
    worst = max(np.abs(a.theta - b.theta).max() for a, b in zip(rk4.impacts, ref.impacts, strict=True))
    assert worst <= 1e-5
    times = max(abs(a.time - b.time) for a, b in zip(rk4.impacts, ref.impacts, strict=True))
    assert times <= 1e-5


def test_impact_count_matches_dense_step_run(reference_walk):
    dense = walk(substep=0.00005)
    assert dense.n_steps == reference_walk.n_steps
    for a, b in zip(dense.impacts, reference_walk.impacts, strict=True):
        assert abs(a.time - b.time) < 1e-6


def test_scuff_at_lift_off_is_not_a_touchdown(reference_walk):
    """The trailing foot dips at lift-off in this gait: recorded as scuffs, never as steps."""
    scuffs = reference_walk.events_of(EventKind.SCUFF)
    assert scuffs, "the scenario is meant to scuff"
    touchdowns = reference_walk.events_of(EventKind.TOUCHDOWN)
    assert len(touchdowns) == 10
    for s in scuffs:
        assert not any(abs(s.time - t.time) < 1e-12 for t in touchdowns)


def test_no_retrigger_after_reset_over_1000_post_impact_states():
    """Random touchdown states -> impact map -> relabel; the next step starts without an impact."""
    rng = np.random.default_rng(30)
    eng = MODEL.engine
    l1, l2, l4, l5 = (s.length for s in MODEL.links(0)[:2] + MODEL.links(0)[3:])
    done = 0
    while done < 1000:
        th = np.empty(5)
        th[:4] = rng.uniform([-0.1, -0.1, -0.2, 0.0], [0.5, 0.5, 0.2, 0.6])
        # Put the swing foot on the ground (eq. (1b) = 0), ahead of the stance foot.
        cos5 = (l1 * np.cos(th[0]) + l2 * np.cos(th[1]) - l4 * np.cos(th[3])) / l5
        if abs(cos5) > 1:
            continue
        th[4] = np.arccos(cos5) * rng.choice([-1, 1])
        if MODEL.swing_foot(th)[0] <= 0.05:
            continue
        dth = rng.uniform(-2, 2, 5)
        if eng.swing_foot_velocity(th, dth)[1] >= 0:
            continue
        hit = MODEL.impact(th, dth)
        th1, dth1 = MODEL.relabel(th, hit.dtheta)
        r = simulate(
            MODEL, Passive(MODEL), initial=(th1, dth1, ), duration=0.02, contact="record",
            fall_hip_height=-10, fall_torso_angle=10,
        )  # fmt: skip
        assert r.n_steps == 0, (th, dth)
        done += 1


def test_passive_swing_conserves_energy():
    """tau = 0, no exchange, 0.5 s of falling (rates up to ~40 rad/s).

    RK4 at 0.5 ms: global error ~ h^4 |d^5 x| ~ 1e-9 of the kinetic energy here; DOPRI5 with
    rtol = 1e-10 accumulates ~1e-11. Tolerances sit one order above what each method reaches.
    """
    eng = MODEL.engine
    th0 = np.array([0.05, 0.05, 0.0, 0.3, -0.2])
    kw = dict(initial=(th0, np.zeros(5)), duration=0.5, exchange=None, contact="record",
              fall_hip_height=-10, fall_torso_angle=10)  # fmt: skip
    for method, tol in (("rk4", 1e-8), ("adaptive", 1e-9)):
        r = simulate(MODEL, Passive(MODEL), method=method, **kw)
        assert r.status == Status.COMPLETED_DURATION
        E = np.array([eng.total_energy(a, b) for a, b in zip(r.theta, r.dtheta, strict=True)])
        K = np.array([eng.kinetic_energy(a, b) for a, b in zip(r.theta, r.dtheta, strict=True)])
        assert np.abs(E - E[0]).max() / K.max() <= tol, method


def test_rk4_is_fourth_order():
    th0 = np.array([0.05, 0.05, 0.0, 0.3, -0.2])
    kw = dict(initial=(th0, np.array([0.5, 0.2, -0.3, 1.0, -1.0])), duration=0.4, exchange=None,
              contact="record", fall_hip_height=-10, fall_torso_angle=10)  # fmt: skip
    exact = simulate(MODEL, Passive(MODEL), method="adaptive", rtol=1e-13, atol=1e-14, **kw).theta[-1]
    errors = []
    for h in (0.008, 0.004, 0.002):
        r = simulate(MODEL, Passive(MODEL), control_period=h, substep=h, **kw)
        errors.append(np.abs(r.theta[-1] - exact).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 4.0) < 0.3), orders


class NaNAfter(AbstractController):
    n_inputs = 4

    def __init__(self, t_bad):
        self.t_bad = t_bad

    def compute(self, m):
        return np.full(4, np.nan) if m.t >= self.t_bad else np.zeros(4)


def test_nan_torque_gives_nonfinite_at_that_sample_and_keeps_data():
    th0 = np.array([0.05, 0.05, 0.0, 0.3, -0.2])
    r = simulate(MODEL, NaNAfter(0.1), initial=(th0, np.zeros(5)), duration=1.0, exchange=None,
                 contact="record")  # fmt: skip
    assert r.status == Status.NONFINITE and not r.success
    assert abs(r.t[-1] - 0.1) < 1e-12
    assert np.isfinite(r.theta).all() and np.isfinite(r.tau[:-1]).all()
    assert r.events_of(EventKind.NONFINITE)


class Hold(AbstractController):
    """A Python PD holding the Yang biped upright on its actuated ankle."""

    n_inputs = 3

    def compute(self, m):
        return -400.0 * m.q - 40.0 * m.dq


def test_stuck_robot_ends_stalled_in_bounded_time():
    yang = models.get("yang-kneeless")
    t0 = time.perf_counter()
    r = simulate(yang, Hold(), initial=(np.array([0.0, 0.0, 0.3]), np.zeros(3)), steps=3,
                 max_step_time=0.5, mu=None)  # fmt: skip
    assert r.status == Status.STALLED
    assert time.perf_counter() - t0 < 30.0
    assert r.t[-1] == pytest.approx(0.5, abs=0.01)


def test_zeno_detected():
    """Declare every step 'too short': five in a row end the run as Zeno. (4 s, under max_step_time's
    5 s: a min_step_time above it is refused, D169; the gait's steps last ~0.27 s.)"""
    r = walk(min_step_time=4.0)
    assert r.status == Status.ZENO and r.n_steps == 5


def test_fall_ends_run_and_keeps_data():
    th0 = np.array([0.05, 0.05, 0.0, 0.3, -0.2])
    r = simulate(MODEL, Passive(MODEL), initial=(th0, np.zeros(5)), duration=3.0, exchange=None,
                 contact="record")  # fmt: skip
    assert r.status == Status.FELL
    assert r.events_of(EventKind.FALL)
    assert r.t.size > 10 and np.isfinite(r.theta).all()
    assert "fell" in r.message


def test_slip_with_low_friction():
    r = walk(mu=0.05, contact="stop")
    assert r.status == Status.SLIPPED
    slip = r.events_of(EventKind.SLIP)[0]
    assert slip.value < 0


def test_python_controller_path_is_identical_to_compiled(reference_walk):
    r = walk(python_loop=True)
    for name in ("t", "theta", "dtheta", "tau", "reference", "error"):
        assert np.array_equal(getattr(r, name), getattr(reference_walk, name), equal_nan=True), name
    assert len(r.impacts) == len(reference_walk.impacts)


def _digest(r):
    h = hashlib.sha256()
    for name in ("t", "theta", "dtheta", "tau", "error", "reaction"):
        h.update(np.ascontiguousarray(getattr(r, name)).tobytes())
    return h.hexdigest()


def test_determinism_in_process_and_in_a_fresh_process(reference_walk):
    noisy = dict(torque_noise=0.5, measurement_noise=(1e-4, 1e-3), seed=7)
    a, b = walk(**noisy), walk(**noisy)
    assert _digest(a) == _digest(b)
    assert _digest(walk(**{**noisy, "seed": 8})) != _digest(a)
    code = (
        "import sys; sys.path.insert(0, {path!r}); import test_sim as T; "
        "print(T._digest(T.walk(**{noisy!r})))"
    ).format(path=str(__import__("pathlib").Path(__file__).parent), noisy=noisy)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == _digest(a)


def test_torque_limit_is_respected():
    r = walk(torque_limit=15.0)
    assert np.nanmax(np.abs(r.tau)) <= 15.0 and r.peak_torque() <= 15.0


def test_timed_exchange_happens_on_time():
    yang = models.get("yang-kneeless")
    r = simulate(yang, Hold(), initial=(np.array([0.0, 0.0, 0.0]), np.zeros(3)), steps=3,
                 exchange=TimedExchange(0.64), mu=None, contact="record")  # fmt: skip
    assert r.status == Status.COMPLETED_STEPS
    assert [i.time for i in r.impacts] == pytest.approx([0.64, 1.28, 1.92], abs=1e-12)
    assert all(i.timed for i in r.impacts)


def test_stairs_and_height_function_terrain():
    # A low first stair: the walker steps onto it, or trips on its riser; never passes through.
    stairs = Stairs(rise=0.02, tread=0.25, start=0.3, count=5)
    r = walk(terrain=stairs)
    assert r.status in (Status.COMPLETED_STEPS, Status.TRIPPED)
    for imp in r.impacts:
        assert imp.foot[1] == pytest.approx(stairs.height(imp.foot[0]))
    bumpy = HeightFunction(lambda x: 0.005 * np.sin(8 * x), x_min=-1, x_max=10)
    r2 = walk(terrain=bumpy)
    assert r2.n_steps >= 1
    for imp in r2.impacts:
        assert imp.foot[1] == pytest.approx(bumpy.height(imp.foot[0]), abs=1e-9)


def test_flat_ground_at_a_height():
    r = walk(terrain=Flat(0.5), steps=3)
    assert r.n_steps == 3 and all(abs(i.foot[1] - 0.5) < 1e-10 for i in r.impacts)


def test_metrics_and_export(reference_walk, tmp_path):
    r = reference_walk
    m = r.metrics()
    assert m["steps"] == 10 and m["status"] == "completed_steps"
    assert m["mean_speed"] > 0 and m["peak_torque"] > 0 and m["cost_of_transport"] > 0
    # The final row (the state where the run stopped) carries no control sample: NaN.
    assert np.isnan(r.error[-1]).all() and np.isfinite(r.error[:-1]).all()
    t, e = r.t[:-1], np.abs(r.error[:-1]).sum(axis=1)
    assert r.average_tracking_error() == pytest.approx(np.trapezoid(e, t) / (t[-1] - t[0]))
    r.to_npz(tmp_path / "run.npz")
    data = np.load(tmp_path / "run.npz", allow_pickle=False)
    assert np.array_equal(data["theta"], r.theta) and data["impact_time"].size == 10
    r.to_csv(tmp_path / "run.csv")
    header = (tmp_path / "run.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "step", "stance"] and "tau4" in header
    assert np.isfinite(r.reaction[:-1]).all()


# -- bad options ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(control_period=-0.002), "control_period"),
        (dict(control_period=0.0), "control_period"),
        (dict(substep=0.004), r"substep \(0.004 s\) must not exceed control_period"),
        (dict(method="euler"), "method"),
        (dict(steps=0), "steps"),
        (dict(steps=None, duration=None), "give steps or duration"),
        (dict(exchange="sometimes"), "exchange"),
        (dict(mu=-0.3), "mu"),
        (dict(contact="ignore"), "contact"),
        (dict(torque_limit=-1.0), "torque_limit"),
        (dict(torque_noise=[1.0, 1.0]), "torque_noise"),
        (dict(measurement_noise=-1.0), "measurement_noise"),
        (dict(initial=(np.zeros(4), np.zeros(5))), "initial theta"),
        (dict(initial=(TH0, [0, 0, np.nan, 0, 0])), "initial dtheta must be finite"),
        (dict(initial=(np.array([0.8, 0.8, 0, 0, 0]), np.zeros(5))), "swing_foot is .* below the terrain"),
        (dict(terrain="flat"), "terrain"),
        (dict(duration=-1.0), "duration"),
    ],
)
def test_bad_options(kw, message):
    opts = dict(initial=(TH0, DTH0), steps=3)
    opts.update(kw)
    with pytest.raises(ValueError, match=message):
        simulate(MODEL, walker(), **opts)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: Stairs(rise=-0.1), "stairs rise"),
        (lambda: Stairs(tread=0.0), "stairs tread"),
        (lambda: Stairs(count=0), "stairs count"),
        (lambda: Stairs(direction="sideways"), "stairs direction"),
        (lambda: Stairs(rise=1.0, tread=0.2), "not a stair"),
        (lambda: Flat(float("nan")), "terrain level"),
        (lambda: HeightFunction(lambda x: np.where(x > 0.5, np.inf, 0.0), x_min=-1, x_max=1), "not finite"),
        (lambda: HeightFunction(3.0), "callable"),
    ],
)
def test_bad_terrain(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_controller_model_mismatch():
    with pytest.raises(ValueError, match="controller drives 3 joints"):
        simulate(MODEL, Hold(), initial=(TH0, DTH0), steps=1)


# -- the fast path's arithmetic -------------------------------------------------------------------


def test_stage_trigonometry_by_angle_addition_matches_libm():
    """The RK4 stages' sin, cos by angle addition agree with libm's to an ulp or two.

    The stage angle is theta0 + a k; the series path gives the sine of the exact sum, libm the
    sine of its rounding, so they may differ by the rounding of the sum (<= 1.1e-16 here) times
    the derivative plus an ulp: 4.5e-16 bounds both. Beyond SHIFT_MAX (and for NaN) the kernel
    falls back to libm on the rounded stage angle itself: then the result is libm's, bit for bit.
    """
    from bipedlab.dynamics import kernels as K

    rng = np.random.default_rng(3)
    n = 2000
    th0 = rng.uniform(-3.0, 3.0, n)
    a = 0.5 * 0.0005
    k = rng.uniform(-1.0, 1.0, n) * K.SHIFT_MAX / a  # |a k| up to SHIFT_MAX
    k[:4] = [0.0, K.SHIFT_MAX / a, -K.SHIFT_MAX / a, 1e-300]
    theta = th0 + a * k
    s, c = np.empty(n), np.empty(n)
    K.shift_trig_into(np.sin(th0), np.cos(th0), theta, k, a, s, c)
    assert np.max(np.abs(s - np.sin(theta))) < 4.5e-16
    assert np.max(np.abs(c - np.cos(theta))) < 4.5e-16
    big = np.array([1.01, -3.0, 40.0, np.nan]) * K.SHIFT_MAX / a
    th_big = th0[:4] + a * big
    s4, c4 = np.empty(4), np.empty(4)
    K.shift_trig_into(np.sin(th0[:4]), np.cos(th0[:4]), th_big, big, a, s4, c4)
    assert np.array_equal(s4, np.sin(th_big), equal_nan=True)
    assert np.array_equal(c4, np.cos(th_big), equal_nan=True)
    assert np.isnan(s4[3]) and np.isnan(c4[3])


def test_rk4_substep_matches_a_plain_rk4():
    """One compiled substep (angle-addition stages, FMA) against RK4 written out on the public
    forward dynamics with libm trigonometry: the same step to rounding (1e-13 relative)."""
    from bipedlab.sim import _core as C

    rng = np.random.default_rng(5)
    P = MODEL.engine.packed(0)
    n = MODEL.n_links
    h = 0.0005
    W = np.zeros((8, 2 * n))
    ws = [np.zeros(n) for _ in range(4)]
    D = np.zeros((n, n))

    for _ in range(20):
        x = np.concatenate([TH0 + rng.uniform(-0.3, 0.3, n), rng.normal(0.0, 3.0, n)])
        tau = rng.normal(0.0, 20.0, MODEL.n_inputs)
        plain = plain_rk4(MODEL, x, tau, h)
        out = np.zeros(2 * n)
        s, c, acc, _ = ws
        ok = C.rk4_step(P, x, tau, h, n, out, W, s, c, D, acc, np.sin(x[:n]), np.cos(x[:n]))
        assert ok
        assert np.max(np.abs(out - plain) / (np.abs(plain - x) + 1e-300)) < 1e-9  # the increment
        assert np.max(np.abs(out - plain)) < 1e-13 * max(1.0, np.max(np.abs(plain)))


def _workspaces(n):
    """The tuple of workspaces ``_core.advance`` takes, in the driver's order."""
    v = [np.zeros(n), np.zeros(n), np.zeros((n, n))]
    v += [np.zeros(k) for k in (n, n, n, 2 * n, 2 * n, 2, 2)]
    v += [np.zeros((n + 2, n + 2)), np.zeros((4, n + 2)), np.zeros((8, 2 * n))]
    return tuple(v + [np.zeros(k) for k in (n, n, 2 * n, n, 2, 2, 2)])


def _single_support_run(model, th, dth, substep):
    from bipedlab.sim.simulate import prepare

    ct = ComputedTorque(model, np.zeros(model.n_inputs), bandwidth=10.0)
    return prepare(model, ct, initial=(th, dth), duration=1.0, exchange=None, contact="record",
                   mu=None, substep=substep)  # fmt: skip


def test_advance_substep_is_rk4_step_bit_for_bit():
    """The fused substep of ``advance`` (5-link copy, its workspaces on the stack) and
    ``rk4_step``, which re-steps to locate events, are the same arithmetic: equal bits."""
    from bipedlab.sim import _core as C

    rng = np.random.default_rng(11)
    n, h = MODEL.n_links, 0.0005
    for _ in range(10):
        th, dth = TH0 + rng.uniform(-0.05, 0.05, n), rng.normal(0.0, 2.0, n)
        tau = rng.normal(0.0, 10.0, MODEL.n_inputs)
        run = _single_support_run(MODEL, th, dth, h)
        x0 = run.X[C.X_STATE : C.X_STATE + 2 * n].copy()
        code = C.advance(run.Ps, run.T, run.RL, run.O, run.X, run.Ev, run.Im, tau, h, n, _workspaces(n))
        assert code == C.REACHED and run.X[C.X_T] == h
        out, W, D = np.zeros(2 * n), np.zeros((8, 2 * n)), np.zeros((n, n))
        s, c, acc = np.zeros(n), np.zeros(n), np.zeros(n)
        s0 = np.array([math.sin(v) for v in x0[:n]])  # libm, as advance's _trig
        c0 = np.array([math.cos(v) for v in x0[:n]])
        assert C.rk4_step(run.Ps[0], x0, tau, h, n, out, W, s, c, D, acc, s0, c0)
        assert np.array_equal(run.X[C.X_STATE : C.X_STATE + 2 * n], out)


def test_chained_accepted_state_trigonometry_stays_at_libm():
    """The accepted state's sines and cosines come by angle addition from the previous
    substep's, re-anchored on libm every MAX_CHAIN substeps: along 50 substeps (the 3-link
    model, whose advance keeps them in the caller's workspace) within MAX_CHAIN ulps of libm's."""
    from bipedlab.sim import _core as C

    yang = models.get("yang-kneeless")
    n, h = yang.n_links, 1e-4
    run = _single_support_run(yang, np.zeros(3), np.zeros(3), h)
    ws = _workspaces(n)
    tau = np.array([1.0, -0.5, 0.3])
    worst = 0.0
    for j in range(1, 51):  # inside chains, at their ends and right after re-anchoring
        run.X[C.X_T] = 0.0
        run.X[C.X_STATE : C.X_STATE + 2 * n] = [0.4, -0.5, 0.7, 1.5, -2.0, 0.5]
        C.advance(run.Ps, run.T, run.RL, run.O, run.X, run.Ev, run.Im, tau, j * h, n, ws)
        x = run.X[C.X_STATE : C.X_STATE + n]
        for got, ref in ((ws[4], np.sin(x)), (ws[5], np.cos(x))):
            worst = max(worst, float(np.max(np.abs(got - ref) / np.spacing(np.abs(ref)))))
    assert 0.0 < worst <= C.MAX_CHAIN  # about an ulp per chained substep at most; not bitwise libm


class _Recorder(AbstractController):
    """PD on the joints that records what it was measured, and says whether it reads ddtheta."""

    n_inputs = 4

    def __init__(self, needs):
        self.needs_acceleration = needs
        self.seen = []

    def compute(self, m):
        self.seen.append((m.t, m.theta.copy(), m.dtheta.copy(), m.ddtheta.copy()))
        return -400.0 * (m.q[1:] - Q_REF) - 40.0 * m.dq[1:]


@pytest.mark.parametrize("needs", [False, True])
def test_accelerometer_only_for_controllers_that_read_it(needs):
    """ddtheta is NaN unless needs_acceleration; then it is D^-1 (E tau - h - G) at the previous
    sample's state under the torques applied there (an accelerometer read after actuation)."""
    ctl = _Recorder(needs)
    r = simulate(MODEL, ctl, initial=(TH0, DTH0), duration=0.05, exchange=None, mu=None, contact="record")
    dd = np.array([s[3] for s in ctl.seen])
    assert np.isnan(dd[0]).all()
    if not needs:
        assert np.isnan(dd).all()
        return
    assert np.isfinite(dd[1:]).all()
    for k in range(1, len(ctl.seen)):
        want = MODEL.forward_dynamics(r.theta[k - 1], r.dtheta[k - 1], r.tau[k - 1])
        assert np.allclose(dd[k], want, rtol=1e-12, atol=1e-12)


def test_swing_foot_offsets_are_the_engine_s_swing_foot_at_every_sample():
    """The whole log's swing-foot offsets (both stances at once) against the engine's one-state
    forward kinematics, sample by sample, over a walk that changes stance."""
    from bipedlab import Scenario

    r = Scenario(steps=3).run()
    assert set(np.unique(r.stance)) == {0, 1}
    got = r.swing_foot_offsets()
    eng = r.model.engine
    want = np.array([eng.swing_foot(th, int(s)) for th, s in zip(r.theta, r.stance, strict=True)])
    assert got.shape == (len(r.t), 2)
    assert np.allclose(got, want, rtol=0.0, atol=1e-12)
