"""The lane loop in C (``_csrc/lanes.c``, ``bipedlab._ccore_lanes``; D40 (clanes)).

The closed loop itself is tested against :func:`bipedlab.simulate` by tests/test_lanes_loop.py,
which runs on the C lane loop whenever the library is built (and on numba's under
``BIPEDLAB_CORE=numba``). Here: the generated C header is its generator's output; the C lane
plant (``rk4_record``) against the scalar C RK4 step, substep by substep; the C sine and
cosine against libm; the C screen against the monitors' tests written in numpy (the reference
of tests/test_lanes_screen.py); and a lane sweep that compiles nothing with numba.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from bipedlab import _ccore as CC
from bipedlab import _ccore_lanes as CL
from bipedlab import models
from bipedlab.dynamics import lanes, lanes_codegen
from bipedlab.sim import _lanes_loop as LL
from test_lanes_screen import STEPS, _case, _reference

pytestmark = pytest.mark.skipif(CC.load() is None, reason="the compiled core is not built")
L = lanes.LANES


def test_generated_c_header_is_the_generators_output():
    """``_csrc/lanes_generated.h`` is what ``lanes_codegen.c_header()`` writes now (the lane
    kernels, the layout, the constants): no hand edit, no stale copy."""
    path = CC._HERE / "_csrc" / lanes_codegen.C_HEADER
    assert path.read_text() == lanes_codegen.c_header()


def test_the_c_header_takes_the_loops_constants_from_their_modules():
    """The header's constants are the Python modules' values (the generator reads them), so
    a change of one there reaches the C side by regeneration; the lane state slot is schema.h's."""
    text = lanes_codegen.c_header()
    assert f"#define BL_LANE_MAX_CHAIN {lanes.MAX_CHAIN}\n" in text
    assert f"#define BL_LANE_NW_MAX {LL.NW_MAX}\n" in text
    assert f"#define BL_LANE_SLACK {float(LL.SLACK).hex()}\n" in text
    assert "#define BL_LANE_X_NO_SCREEN BL_X_SPARE\n" in text
    for n, k in lanes_codegen.SIZES:
        rows = lanes_codegen.used_parameters(n, k)
        assert f"BL_LANE_PROW_{n}_{k}[{len(rows)}] = {{{', '.join(map(str, rows))}}};" in text
        assert f"#define BL_LANE_ROWS_{n}_{k} {lanes_codegen.layout(n, k)['rows']}\n" in text


def _plants(name, count, seed):
    m = models.get(name)
    rng = np.random.default_rng(seed)
    return [m.perturbed(mass=rng.uniform(0.8, 1.2), inertia=rng.uniform(0.8, 1.2)) for _ in range(count)]


@pytest.mark.parametrize("name", ["tzafestas-small", "yang-kneeless"])
def test_c_record_follows_the_scalar_rk4_substep_by_substep(name):
    """bl_lanes_rk4_record: every recorded state is the scalar C RK4's after that many substeps
    (to rounding: the lane derivative is regrouped, Tzafestas eq. (6)-(11) either way), the
    recorded sines and cosines are the states' (to the chain's ulps), the stage-1 accelerations
    the derivative's; a lane whose mass matrix is not positive definite is flagged alone."""
    plants = _plants(name, 6, seed=7)
    m = plants[0]
    n, k = m.n_links, m.n_inputs
    Ps = [p.engine.packed(0).copy() for p in plants]
    rng = np.random.default_rng(8)
    x0 = np.c_[rng.uniform(-0.3, 0.3, (6, n)), rng.uniform(-2.0, 2.0, (6, n))]
    tau = rng.uniform(-3, 3, (6, k))
    steps, h = 6, 5e-4

    def record(Ps):
        g = lanes.pack(Ps)
        g._set("x", x0, 2 * n)
        g._set("tau", tau, k)
        o = g.layout
        X = g.buffer[o["x"] : o["x"] + 2 * n].reshape(-1).copy()
        Rx, Ra = np.empty((steps + 1) * 2 * n * L), np.empty(steps * n * L)
        Rs, Rc, Rok = np.empty((steps + 1) * n * L), np.empty((steps + 1) * n * L), np.empty(steps * L)
        CL.rk4_record(g.buffer.reshape(-1), X, h, steps, n, k, Rx, Ra, Rs, Rc, Rok)
        return (Rx.reshape(steps + 1, 2 * n, L), Ra.reshape(steps, n, L), Rs.reshape(steps + 1, n, L),
                Rc.reshape(steps + 1, n, L), Rok.reshape(steps, L), X.reshape(2 * n, L))  # fmt: skip

    Rx, Ra, Rs, Rc, Rok, X = record(Ps)
    assert (Rok[:, :6] == 1.0).all()
    assert np.array_equal(X, Rx[steps])
    W, s, c, D, acc = np.zeros((8, 2 * n)), np.zeros(n), np.zeros(n), np.zeros((n, n)), np.zeros(n)
    for r in range(6):
        x = x0[r].copy()
        for st in range(steps + 1):
            assert np.abs(Rx[st, :, r] - x).max() <= 1e-11 * (1 + np.abs(x).max()), (r, st)
            bound = (lanes.MAX_CHAIN + 2) * 2.0**-53
            assert np.abs(Rs[st, :, r] - np.sin(Rx[st, :n, r])).max() <= bound
            assert np.abs(Rc[st, :, r] - np.cos(Rx[st, :n, r])).max() <= bound
            if st == steps:
                break
            dx = np.empty(n)
            assert CC._lib.bl_forward_dynamics_into(
                CC._ptr(Ps[r], "P"), CC._ptr(Rx[st, :n, r].copy(), "th"),
                CC._ptr(Rx[st, n:, r].copy(), "dth"), CC._ptr(tau[r].copy(), "tau"), CC._ptr(dx, "out"),
                CC._ptr(s, "s"), CC._ptr(c, "c"),
                CC._ptr(D, "D"), n,
            )  # fmt: skip
            assert np.allclose(Ra[st, :, r], dx, rtol=1e-12, atol=1e-12 * np.abs(dx).max())
            xo = np.empty(2 * n)
            CC.rk4_step(Ps[r], x, tau[r], h, n, xo, W, s, c, D, acc, np.sin(x[:n]), np.cos(x[:n]))
            x = xo
    Ps[4][lanes_codegen.HEADER + 2 * n] = -1.0  # D_00 < 0 for robot 4
    Rok = record(Ps)[4]
    assert Rok[0, :6].tolist() == [1.0, 1.0, 1.0, 1.0, 0.0, 1.0]


def test_c_lane_record_refuses_a_size_it_has_no_code_for():
    z = np.zeros(4096)
    with pytest.raises(ValueError, match="no lane code for 4 links"):
        CL.rk4_record(z, z.copy(), 1e-3, 1, 4, 3, z.copy(), z.copy(), z.copy(), z.copy(), z.copy())


def test_the_c_lane_loop_refuses_a_size_it_has_no_code_for():
    """As the numba loop: a size without generated lane code (only 5/4 and 3/3) is refused
    by name before anything runs."""
    Ps = np.zeros((1, 2, 8))
    Ps[0, 0, 0], Ps[0, 0, 3] = 4, 3
    args = [None] * 34
    args[2] = Ps
    with pytest.raises(ValueError, match=r"\(5, 4\) and \(3, 3\), got \(4, 3\)"):
        CL.drive_lanes(*args)
    assert CL.SIZES == lanes_codegen.SIZES


def test_c_sincos_is_within_two_ulps_of_libm_and_falls_back_beyond_its_range():
    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(-4, 4, 50000), rng.uniform(-1e5, 1e5, 50000), [0.0, -0.0, math.pi / 4]])
    s, c = np.empty_like(x), np.empty_like(x)
    CL.sincos_into(x, s, c)
    for got, want in ((s, np.sin(x)), (c, np.cos(x))):
        err = np.abs(got - want)
        assert err.max() <= 2.3e-16
        big = np.abs(want) > 1e-3
        assert (err[big] <= 2 * np.spacing(np.abs(want[big]))).all()
    assert (s != np.sin(x)).any()  # the polynomial, not libm
    far = np.array([1e7, -3e9, np.nan, np.inf])
    s, c = np.empty(4), np.empty(4)
    CL.sincos_into(far, s, c)
    with np.errstate(invalid="ignore"):
        np.testing.assert_array_equal(s, np.sin(far))
        np.testing.assert_array_equal(c, np.cos(far))


@pytest.mark.parametrize("n, nw", [(5, 4), (5, 2), (5, 3), (5, 0), (3, 2)])
def test_c_screen_verdicts_equal_the_monitors_tests(n, nw):
    """bl_lanes_screen on the random records of tests/test_lanes_screen.py (NaN states,
    failed factorisations, lifted feet, deep points, slips, touchdowns, scuffs): the verdicts of
    the numpy evaluation of the monitors' tests, lane by lane."""
    rng = np.random.default_rng(1000 * n + nw)
    passed = failed = 0
    for _ in range(200):
        prm, rec, (M, Rx, Ra, Rs, Rc, Rok) = _case(rng, n, nw)
        bad = np.full(L, -1.0)
        CL.screen(M, Rx, Ra, Rs, Rc, Rok, STEPS, n, nw, bad)
        with np.errstate(invalid="ignore"):
            np.testing.assert_array_equal(bad, _reference(prm, rec, n, nw))
        passed += int((bad == 0).sum())
        failed += int((bad > 0).sum())
    assert passed > 50 and failed > 50


_SWEEP = """\
[sweep]
name = "c-lanes"
seed = 19
draws = 3
lanes = true

[base]
model = "{model}"
controller = "{controller}"
gait = "{gait}"
pattern = "random"
steps = 2

[[axes]]
name = "uncertainty"
linspace = [0.05, 0.3, 3]
"""


def test_a_lane_sweep_compiles_nothing_with_numba(tmp_path):
    """Issue 19 (D40): with the C core built, a lane sweep (``bipedlab sweep``, lanes on, the
    5-link and the 3-link sizes) and a lane batch compile no numba function, from an empty
    numba cache of their own: the lane loop is C."""
    for model, controller, gait in (("tzafestas-small", "ct", "tzafestas"), ("yang-kneeless", "ct", "yang")):
        (tmp_path / f"{model}.toml").write_text(_SWEEP.format(model=model, controller=controller, gait=gait))
    code = (
        "import numba.core.event as ev\n"
        "n = [0]\n"
        "class Count(ev.Listener):\n"
        "    def on_start(self, event): n[0] += 1\n"
        "    def on_end(self, event): pass\n"
        "ev.register('numba:compile', Count())\n"
        "import numpy as np\n"
        "from bipedlab.cli import main\n"
        "from bipedlab import models\n"
        "from bipedlab.control import JointPD\n"
        "from bipedlab.sim.batch import simulate_batch\n"
        "rc = 0\n"
        f"for name in ('tzafestas-small', 'yang-kneeless'):\n"
        f"    rc |= main(['sweep', {str(tmp_path)!r} + '/' + name + '.toml', '--workers', '0', '--out',\n"
        f"               {str(tmp_path)!r} + '/' + name + '.csv', '--no-progress'])\n"
        "m = models.get('yang-kneeless')\n"
        "pd = JointPD(m, np.zeros(3), bandwidth=8.0)\n"
        "x0 = (np.zeros(3), np.array([0.4, -0.6, 0.3]))\n"
        "r = simulate_batch([m, m], [pd, pd], lanes=True, initial=x0, duration=0.2, exchange=None, mu=None,\n"
        "                   contact='record')\n"
        "print('compiles', n[0], 'rc', rc, 'rows', r[0].t.size)\n"
    )
    env = {**os.environ, CC.ENV: "c", "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert "compiles 0 rc 0 rows 101" in out.stdout, out.stdout + out.stderr[-2000:]
    for name in ("tzafestas-small", "yang-kneeless"):
        assert len((tmp_path / f"{name}.csv").read_text().splitlines()) == 1 + 9  # 3 levels x 3 draws
    # the check can fail: under the numba core the lane plant compiles (its cheapest piece here)
    env[CC.ENV] = "numba"
    probe = code.split("import numpy as np")[0] + (
        "import numpy as np\nfrom bipedlab.dynamics import lanes\n"
        "x = np.zeros(3)\nlanes.sincos_into(x, x.copy(), x.copy())\nprint('compiles', n[0])\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0 and "compiles 0" not in out.stdout, out.stdout + out.stderr[-2000:]
