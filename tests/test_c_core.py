"""The compiled core in C (``_csrc/core.c``, loaded by ``bipedlab._ccore``) against the numba
loop it ports (``sim/_core.py``): the same runs, the same statuses and events, trajectories
equal to rounding (issue 19: W1's theta to 1e-9 rad, its impact times to 1e-9 s), the
generated header of offsets equal to what its generator writes, determinism, the NEED_TAU
protocol of a Python controller, and the dispatch (``BIPEDLAB_CORE``).

The numba side compiles on first use (minutes cold; the cache serves it after).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bipedlab import Status, TimedExchange, models, simulate
from bipedlab import _ccore as CC
from bipedlab.control import AbstractController, ComputedTorque, Passive
from bipedlab.sim import _gen_c
from test_sim import NaNAfter  # the same non-finite controller as the numba core's tests

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "benchmarks"

pytestmark = [
    pytest.mark.skipif(CC.load() is None, reason="the compiled core is not built"),
    pytest.mark.numba,  # each run under numba too: with -n, on one worker, which compiles it once
]


@contextlib.contextmanager
def core(name):
    """Run the block under one core (BIPEDLAB_CORE), restoring the environment after."""
    old = os.environ.get(CC.ENV)
    os.environ[CC.ENV] = name
    try:
        yield
    finally:
        if old is None:
            del os.environ[CC.ENV]
        else:
            os.environ[CC.ENV] = old


def both(fn):
    """fn() under the C core and under numba."""
    with core("c"):
        a = fn()
    with core("numba"):
        b = fn()
    return a, b


def w1():
    sys.path.insert(0, str(BENCH))
    try:
        import w1_trajectory
    finally:
        sys.path.remove(str(BENCH))
    return w1_trajectory.w1()


MODEL = models.get("tzafestas-small")
A, KNEE, RATE = 0.25, 0.2, 1.4
TH0 = np.array([-A, -A, 0.0, -A, -A - KNEE])
DTH0 = np.array([RATE, RATE, 0.0, 0.0, 0.0])
Q_REF = np.array([0.0, A, A, KNEE])


def walk(**kw):
    """The A-frame walker of tests/test_sim.py (computed torque holding a posture)."""
    bandwidth = kw.pop("bandwidth", 25.0)
    opts = dict(initial=(TH0, DTH0), steps=10, duration=8.0, contact="record", mu=None)
    opts.update(kw)
    return simulate(MODEL, ComputedTorque(MODEL, Q_REF, bandwidth=bandwidth), **opts)


# -- the generated header -------------------------------------------------------------------


def test_schema_header_is_what_its_generator_writes():
    committed = _gen_c.HEADER.read_text()
    assert committed == _gen_c.generate(), "run `python -m bipedlab.sim._gen_c` and rebuild"


def test_schema_header_offsets_follow_the_schema():
    """The generated macros evaluated for a size agree with schema.Record.offsets."""
    from bipedlab.sim import schema

    text = _gen_c.generate()
    n, n_in, n_cs = 5, 4, 3
    for rec in schema.RECORDS:
        offs = rec.offsets(n, n_in, n_cs)
        for f in rec.fields:
            fixed = f"#define BL_{rec.prefix}{f.name.upper()} "
            sized = f"#define BL_{rec.prefix}{f.name.upper()}_AT(n, n_in, n_cs) "
            line = next((ln for ln in text.splitlines() if ln.startswith((fixed, sized))), None)
            assert line is not None, (rec.name, f.name)
            expr = line.split(" ", 2)[2].split(") ", 1)[-1] if "_AT(" in line else line.split()[-1]
            assert eval(expr, {"n": n, "n_in": n_in, "n_cs": n_cs}) == offs[f.name], (rec.name, f.name)


# -- W1 and the statuses --------------------------------------------------------------------


@pytest.fixture(scope="module")
def w1_pair():
    return both(w1)


def test_w1_trajectory_equal_to_numba_to_1e9(w1_pair):
    c, nb = w1_pair
    assert c.status == nb.status == Status.COMPLETED_STEPS
    assert c.theta.shape == nb.theta.shape and len(c.impacts) == len(nb.impacts) == 10
    assert np.max(np.abs(c.theta - nb.theta)) <= 1e-9
    ti_c = np.array([i.time for i in c.impacts])
    ti_n = np.array([i.time for i in nb.impacts])
    assert np.max(np.abs(ti_c - ti_n)) <= 1e-9
    # the other logged columns agree to the same rounding (the reaction to the force scale)
    for name in ("dtheta", "tau", "reference", "error"):
        a, b = getattr(c, name), getattr(nb, name)
        assert np.allclose(a, b, rtol=1e-7, atol=1e-7, equal_nan=True), name
    assert np.allclose(c.reaction, nb.reaction, rtol=1e-7, atol=1e-6, equal_nan=True)
    assert [e.kind for e in c.events] == [e.kind for e in nb.events]


def _same_run(a, b, tol=1e-9):
    assert a.status == b.status
    assert a.t.shape == b.t.shape
    # the sample grid exactly; the located event times (an impact's row) to issue 19's 1e-9 s
    assert np.allclose(a.t, b.t, rtol=0, atol=1e-9)
    assert np.allclose(a.theta, b.theta, rtol=0, atol=tol, equal_nan=True)
    assert len(a.impacts) == len(b.impacts)
    assert [(e.kind, e.step) for e in a.events] == [(e.kind, e.step) for e in b.events]
    for ea, eb in zip(a.events, b.events, strict=True):
        assert ea.time == pytest.approx(eb.time, abs=1e-9)
        assert ea.end_time == pytest.approx(eb.end_time, abs=1e-9)
        assert ea.value == pytest.approx(eb.value, rel=1e-6, abs=1e-9)


class RaisesAt(AbstractController):
    n_inputs = 4

    def compute(self, m):
        if m.t >= 0.1:
            raise ZeroDivisionError("gain table empty")
        return np.zeros(4)


class PythonCT(AbstractController):
    """The compiled computed-torque law, called from Python at each sample (NEED_TAU)."""

    def __init__(self, ct):
        self.ct = ct
        self.n_inputs = ct.n_inputs

    def compute(self, m):
        return self.ct.compute(m)


LEAN = np.array([0.05, 0.05, 0.0, 0.3, -0.2])
RUNS = {
    "fell": lambda: simulate(MODEL, Passive(MODEL), initial=(LEAN, np.zeros(5)), duration=3.0, exchange=None,
                             contact="record"),
    # The fall's thresholds off: a knee's penetration episode from 0.38 s on flat ground, its start,
    # end and deepest value against numba's (which forms the watched points on every substep; the
    # C loop skips them where their clearance proves them above, D57), then slips and lift-offs.
    "penetration_episode": lambda: simulate(MODEL, Passive(MODEL), initial=(LEAN, np.zeros(5)), duration=0.8,
                                            exchange=None, contact="record", fall_hip_height=-10,
                                            fall_torso_angle=10),
    "slipped": lambda: walk(mu=0.05, contact="stop"),
    "liftoff": lambda: walk(mu=None, contact="stop", initial=(TH0, 4.0 * DTH0)),
    "inadmissible": lambda: simulate(MODEL, ComputedTorque(MODEL, np.array([0.0, 0.6, 0.6, 0.2]),
                                                           bandwidth=60.0),
                                     initial=(TH0, DTH0), steps=3, duration=2.0, contact="stop", mu=None),
    "nonfinite": lambda: simulate(MODEL, NaNAfter(0.1), initial=(LEAN, np.zeros(5)), duration=1.0,
                                  exchange=None, contact="record"),
    "controller_error": lambda: simulate(MODEL, RaisesAt(), initial=(TH0, np.zeros(5)), duration=1.0,
                                         exchange=None, contact="record", fall_hip_height=-10,
                                         fall_torso_angle=10),
    "zeno": lambda: walk(min_step_time=4.0),  # under max_step_time (5 s): D169 refuses one above it
    "stalled": lambda: walk(max_step_time=0.05),
    "torque_limit": lambda: walk(torque_limit=15.0, steps=3),
    "noise": lambda: walk(steps=3, torque_noise=0.5, measurement_noise=(1e-4, 1e-3), seed=7),
    "decimated_log": lambda: walk(steps=4, max_log_bytes=2**16),
    "adaptive": lambda: walk(steps=3, method="adaptive", rtol=1e-9, atol=1e-10),
    "timed": lambda: simulate(models.get("yang-kneeless"), Passive(models.get("yang-kneeless")),
                              initial=(np.array([0.0, 0.0, 0.05]), np.zeros(3)), steps=3,
                              exchange=TimedExchange(0.3), mu=None, contact="record", fall_hip_height=-10,
                              fall_torso_angle=10),
}  # fmt: skip
EXPECTED = {
    "fell": Status.FELL, "slipped": Status.SLIPPED, "liftoff": Status.LIFTOFF, "nonfinite": Status.NONFINITE,
    "controller_error": Status.CONTROLLER_ERROR, "inadmissible": Status.INADMISSIBLE_IMPACT,
    "zeno": Status.ZENO, "stalled": Status.STALLED,
}  # fmt: skip


@pytest.mark.parametrize("name", sorted(RUNS))
def test_every_status_and_path_equal_between_cores(name):
    c, nb = both(RUNS[name])
    if name in EXPECTED:
        assert c.status == EXPECTED[name], (c.status, c.message)
    _same_run(c, nb)
    if name == "decimated_log":
        assert c.settings.get("log_stride", 1) > 1


def test_buffer_growth_is_exercised():
    """A run longer than the first buffers (BUFFER_FULL, then the buffers grown): the same
    rows under both cores, and more rows than the first log holds."""
    c, nb = both(lambda: walk(steps=10))
    _same_run(c, nb)
    assert c.t.size > 1024


def test_python_controller_through_need_tau_equals_the_compiled_law():
    """A Python controller (NEED_TAU at every sample) running the compiled law gives the run
    of the compiled law, under C."""
    with core("c"):
        ref = walk(steps=10)
        ct = ComputedTorque(MODEL, Q_REF, bandwidth=25.0)
        r = simulate(
            MODEL, PythonCT(ct), initial=(TH0, DTH0), steps=10, duration=8.0, contact="record", mu=None
        )
    # long enough that the buffers grow mid-run (BUFFER_FULL, new arrays: new addresses)
    assert r.status == ref.status and r.n_steps == 10 and r.t.size > 1024
    np.testing.assert_array_equal(r.theta, ref.theta)
    np.testing.assert_array_equal(r.tau, ref.tau)


# -- determinism and dispatch --------------------------------------------------------------


def _digest(r):
    h = hashlib.sha256()
    for name in ("t", "theta", "dtheta", "tau", "error", "reaction"):
        h.update(np.ascontiguousarray(getattr(r, name)).tobytes())
    return h.hexdigest()


def test_determinism_in_process_and_in_a_fresh_process():
    noisy = dict(steps=3, torque_noise=0.5, measurement_noise=(1e-4, 1e-3), seed=7)
    with core("c"):
        a, b = walk(**noisy), walk(**noisy)
    assert _digest(a) == _digest(b)
    code = (
        f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); import test_c_core as T; "
        f"print(T._digest(T.walk(**{noisy!r})))"
    )
    env = {**os.environ, CC.ENV: "c"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert out.stdout.strip() == _digest(a)


def test_env_var_selects_the_core_and_refuses_nonsense():
    with core("c"):
        assert CC.choice() == "c"
    with core("numba"):
        assert CC.choice() == "numba"
    with core("fortran"), pytest.raises(ValueError, match="BIPEDLAB_CORE.*fortran"):
        CC.choice()


def test_forcing_c_without_the_library_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(CC, "_tried", True)
    monkeypatch.setattr(CC, "_lib", None)
    with core("c"), pytest.raises(RuntimeError, match="not built"):
        CC.choice()
    monkeypatch.setattr(CC, "_warned", False)
    with pytest.warns(RuntimeWarning, match="running on numba"):
        assert CC.choice() == "numba"


def test_engine_kernels_are_the_c_ones_and_agree():
    from bipedlab.dynamics import kernels
    from bipedlab.dynamics.engine import Engine

    with core("c"):
        e = Engine(MODEL)
    assert isinstance(e.K, CC.Kernels)
    with core("numba"):
        e_nb = Engine(MODEL)
    assert e_nb.K is kernels
    rng = np.random.default_rng(3)
    th, dth, tau = rng.normal(size=5), rng.normal(size=5), rng.normal(size=4)
    np.testing.assert_allclose(e.forward_dynamics(th, dth, tau), e_nb.forward_dynamics(th, dth, tau),
                               rtol=1e-12, atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(e.mass_matrix(th), e_nb.mass_matrix(th), rtol=1e-14, atol=1e-14)
    ia, ib = e.impact(th, dth), e_nb.impact(th, dth)
    np.testing.assert_allclose(ia.dtheta, ib.dtheta, rtol=1e-11, atol=1e-11)
    with pytest.raises(ValueError, match="theta"):
        e.forward_dynamics(np.full(5, np.nan), dth, tau)


def test_split_log_equals_numbas():
    """split_log's columns (C) against the numba sweep, on random rows."""
    from bipedlab.sim import _core
    from bipedlab.sim.simulate import _columns

    n, n_in, n_cs, m = 5, 4, 2, 37
    rows = np.random.default_rng(0).normal(size=(m, _core.log_width(n, n_in, n_cs)))
    rows[:, _core.C_STANCE] = np.arange(m) % 2
    rows[:, _core.C_STEP] = np.arange(m) // 3
    a, b = _columns(m, n, n_in, n_cs), _columns(m, n, n_in, n_cs)
    CC.split_log(rows, n, n_in, *a)
    _core.split_log(rows, n, n_in, *b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("name", ["tzafestas-small", "yang-kneeless"])
def test_integrator_steps_agree_with_numbas(name):
    """One RK4 substep (the 5-link constant-size copy and the run-time-size one) and one
    Dormand-Prince step, C against numba, from random states: equal to rounding."""
    from bipedlab.sim import _core

    m = models.get(name)
    n, k = m.n_links, m.n_inputs
    P = m.engine.packed(0)
    rng = np.random.default_rng(11)
    for _ in range(5):
        x = np.concatenate([rng.normal(0, 0.3, n), rng.normal(0, 1.0, n)])
        tau = rng.normal(0, 5.0, k)
        out = {}
        for who, mod in (("c", CC), ("numba", _core)):
            s0, c0 = np.sin(x[:n]), np.cos(x[:n])
            z = np.zeros
            ws = dict(W=z((8, 2 * n)), s=z(n), c=z(n), D=z((n, n)), acc=z(n))
            xr = np.zeros(2 * n)
            ok = mod.rk4_step(P, x, tau, 5e-4, n, xr, ws["W"], ws["s"], ws["c"], ws["D"], ws["acc"], s0, c0)
            xd = np.zeros(2 * n)
            ok2, err = mod.dopri_step(P, x, tau, 1e-3, n, 1e-9, 1e-10, xd, ws["W"], ws["s"], ws["c"], ws["D"],
                                      ws["acc"])  # fmt: skip
            out[who] = (bool(ok), xr, bool(ok2), xd, err)
        (a_ok, a_x, a_ok2, a_xd, a_err), (b_ok, b_x, b_ok2, b_xd, b_err) = out["c"], out["numba"]
        assert a_ok == b_ok and a_ok2 == b_ok2
        np.testing.assert_allclose(a_x, b_x, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(a_xd, b_xd, rtol=1e-13, atol=1e-13)
        # The error estimate sums h (b - b*)_j k_j, whose weights add to zero: it cancels to
        # ~1e-14 from terms ~1e-5, so rounding moves it by ~1e-5 of itself.
        assert a_err == pytest.approx(b_err, rel=1e-3)
        assert not np.array_equal(a_x, x)  # it moved


def test_build_flags_keep_ieee_semantics():
    from bipedlab import _build

    f = _build.flags()
    assert "-ffast-math" not in f and "-Ofast" not in f
    if not f[0].startswith("/"):
        assert "-O3" in f and "-fno-math-errno" in f
    assert set(_build.exported()) >= {"bl_drive", "bl_split_log", "bl_state_derivative_forced_into"}


def test_the_first_walk_compiles_nothing_with_numba(tmp_path):
    """Issue 19: with the C core built, the first `bipedlab walk` (an empty numba cache of its
    own) compiles no numba function: every compiled call on its path is C. The count can fail:
    the same process, switched to the numba core after the walk, counts the terrain's compile
    (one process for both: the probe needed no fresh interpreter of its own, D126)."""
    code = (
        "import os, sys, numba.core.event as ev\n"
        "n = [0]\n"
        "class Count(ev.Listener):\n"
        "    def on_start(self, event): n[0] += 1\n"
        "    def on_end(self, event): pass\n"
        "ev.register('numba:compile', Count())\n"
        "from bipedlab.cli import main\n"
        f"rc = main(['walk', '--steps', '2', '--no-animation', '--quiet', '--out', {str(tmp_path)!r}])\n"
        "print('compiles', n[0], 'rc', rc)\n"
        # the check can fail: the numba core compiles on the same path, counted by the same listener
        f"os.environ[{CC.ENV!r}] = 'numba'\n"
        "import bipedlab.terrain as T; T.Flat().height(0)\n"
        "print('probe compiles', n[0])\n"
    )
    env = {**os.environ, CC.ENV: "c", "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "compiles 0 rc 0" in out.stdout, out.stdout + out.stderr[-2000:]
    probe = [ln for ln in out.stdout.splitlines() if ln.startswith("probe compiles ")]
    assert len(probe) == 1 and int(probe[0].split()[-1]) > 0, out.stdout + out.stderr[-2000:]
