"""Landing-point feedback on the stair climbs (issue 18, docs/decisions.md D45): the evaluator's
grid selection and blend (C and numba), and the feedback on the simulated trajectory: the landing
offsets converge, every impact admissible, no slip, lift-off or scuff."""

import math

import numpy as np
import pytest

from bipedlab import _ccore, models
from bipedlab.gaits import landing as LD
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits import stair_envelope as SE
from bipedlab.gaits.reference import (
    LandingFeedback,
    PiecewisePolynomial,
    StepReference,
    reference_eval,
    reference_eval_at,  # fmt: skip
)
from test_stair_envelope import assert_clean_climb

SMALL = models.get("tzafestas-small")
TREAD = 0.362


def _evaluators():
    out = [("numba", reference_eval_at)]
    if _ccore.use_c():
        out.append(("c", _ccore.reference_eval_at()))
    return out


def _line(c, d, T=1.0):
    """q = c + d t on [0, T] for two joints (the second one negated)."""
    return PiecewisePolynomial([0.0, T], [[[c, d], [-c, -d]]])


def _grid_reference(first=2, n_grid=4, u_lo=0.05, du=0.02, edge=0.2, tread=0.3, u_nominal=0.09):
    tables = [_line(-1.0, 0.0), _line(-2.0, 0.0)][:first] + [_line(float(i), 0.5 * i) for i in range(n_grid)]
    fb = LandingFeedback(first=first, n_grid=n_grid, u_lo=u_lo, du=du, edge=edge, tread=tread,
                         u_nominal=u_nominal)
    return StepReference(tuple(tables), landing=fb)


def _eval(f, rp, t, step, x, nj=2):
    q, dq, ddq = np.empty(nj), np.empty(nj), np.empty(nj)
    f(rp, t, step, x, q, dq, ddq)
    return q, dq, ddq


@pytest.mark.parametrize("label,f", _evaluators(), ids=[e[0] for e in _evaluators()])
def test_grid_tables_are_chosen_by_the_foot_and_blended(label, f):
    """Steps before ``first`` read their own table; later steps blend the two grid tables around
    u = (x - edge) mod tread linearly (value and rates), clamp outside, and read u_nominal for NaN."""
    ref = _grid_reference()
    rp = ref.packed()
    assert rp[0] == -len(ref.tables)  # the flag: a negated table count
    t = 0.4
    for step, c in ((0, -1.0), (1, -2.0)):
        q, dq, _ = _eval(f, rp, t, step, 0.2 + 0.07)
        assert q[0] == c and dq[0] == 0.0
    for k in (0, 3, 11):  # the offset is read modulo the tread, on any stair
        for u in (0.05, 0.06, 0.083, 0.1099):
            s = (u - 0.05) / 0.02
            i, a = int(math.floor(s)), s - math.floor(s)
            q, dq, ddq = _eval(f, rp, t, 5, 0.2 + k * 0.3 + u)
            want = (1 - a) * (i + 0.5 * i * t) + a * ((i + 1) + 0.5 * (i + 1) * t)
            assert q[0] == pytest.approx(want, abs=1e-12) and q[1] == pytest.approx(-want, abs=1e-12)
            assert dq[0] == pytest.approx((1 - a) * 0.5 * i + a * 0.5 * (i + 1), abs=1e-12)
            assert ddq[0] == 0.0
    assert _eval(f, rp, t, 5, 0.2 + 0.01)[0][0] == pytest.approx(0.0 + 0.0 * t)  # below the grid: first
    assert _eval(f, rp, t, 5, 0.2 + 0.25)[0][0] == pytest.approx(3.0 + 1.5 * t)  # above: last
    q_nan = _eval(f, rp, t, 5, math.nan)[0]
    assert q_nan[0] == pytest.approx(_eval(f, rp, t, 5, 0.2 + 0.09)[0][0], abs=1e-12)
    # After a table's end the value is held with zero rates (each grid table as a plain one).
    q, dq, ddq = _eval(f, rp, 1.5, 5, 0.2 + 0.06)
    assert q[0] == pytest.approx(0.5 * 0.0 + 0.5 * (1.0 + 0.5 * 1.0)) and dq[0] == 0.0 and ddq[0] == 0.0


def test_reference_eval_reads_a_feedback_reference_at_its_nominal_offset():
    ref = _grid_reference()
    rp = ref.packed()
    a, b = np.empty((3, 2)), np.empty((3, 2))
    reference_eval(rp, 0.3, 4, a[0], a[1], a[2])
    reference_eval_at(rp, 0.3, 4, 0.2 + ref.landing.u_nominal, b[0], b[1], b[2])
    assert np.allclose(a, b, atol=1e-14)


def test_a_plain_reference_ignores_the_foot_and_packs_as_before():
    rng = np.random.default_rng(5)
    tables = tuple(PiecewisePolynomial(np.cumsum(rng.uniform(0.1, 0.3, 4)), rng.normal(size=(3, 2, 6)))
                   for _ in range(3))  # fmt: skip
    rp = StepReference(tables).packed()
    assert rp[0] == 3 and rp.size == 4 + 3 * (1 + 4 + 3 * 2 * 6)
    for f in (e[1] for e in _evaluators()):
        for t in (0.05, 0.3, 0.7, 2.0):
            for step in range(5):
                ref = np.empty((3, 2))
                reference_eval(rp, t, step, ref[0], ref[1], ref[2])
                for x in (math.nan, -3.0, 0.4, 17.0):
                    got = np.empty((3, 2))
                    f(rp, t, step, x, got[0], got[1], got[2])
                    assert np.allclose(got, ref, rtol=1e-13, atol=1e-13)  # C rounds its own way


@pytest.mark.skipif(not _ccore.use_c(), reason="the compiled core is not built")
def test_c_and_numba_agree_on_random_feedback_references():
    rng = np.random.default_rng(11)
    f_c = _ccore.reference_eval_at()
    for _ in range(30):
        nj, n_grid, first = int(rng.integers(1, 5)), int(rng.integers(2, 7)), int(rng.integers(0, 3))
        tables = []
        for _ in range(first + n_grid):
            m = int(rng.integers(1, 5))
            knots = np.cumsum(rng.uniform(0.05, 0.3, m + 1)) - 0.1
            tables.append(PiecewisePolynomial(knots, rng.normal(size=(m, nj, int(rng.integers(1, 7))))))
        tread = float(rng.uniform(0.2, 0.5))
        fb = LandingFeedback(first=first, n_grid=n_grid, u_lo=float(rng.uniform(0.0, 0.1)),
                             du=float(rng.uniform(0.005, 0.05)), edge=float(rng.uniform(-1, 1)), tread=tread,
                             u_nominal=float(rng.uniform(0.0, tread)))  # fmt: skip
        rp = StepReference(tuple(tables), landing=fb).packed()
        for t in rng.uniform(-0.2, 1.5, 8):
            for step in range(first + 3):
                for x in (*rng.uniform(-2.0, 5.0, 4), math.nan):
                    a, b = np.empty((3, nj)), np.empty((3, nj))
                    reference_eval_at(rp, float(t), step, float(x), a[0], a[1], a[2])
                    f_c(rp, float(t), step, float(x), b[0], b[1], b[2])
                    assert np.allclose(a, b, rtol=1e-12, atol=1e-9 * (1 + np.abs(a).max()))


def test_bad_feedback_is_refused_naming_the_field():
    with pytest.raises(ValueError, match="n_grid"):
        LandingFeedback(first=1, n_grid=1, u_lo=0.0, du=0.01, edge=0.2, tread=0.3, u_nominal=0.1)
    with pytest.raises(ValueError, match="du"):
        LandingFeedback(first=1, n_grid=3, u_lo=0.0, du=0.0, edge=0.2, tread=0.3, u_nominal=0.1)
    fb = LandingFeedback(first=1, n_grid=3, u_lo=0.0, du=0.01, edge=0.2, tread=0.3, u_nominal=0.1)
    with pytest.raises(ValueError, match="must end at the last"):
        StepReference((_line(0, 0),) * 3, landing=fb)
    with pytest.raises(ValueError, match="gain"):
        LD.landing_gait(SMALL, 0.10, TREAD, gain=2.5)
    with pytest.raises(ValueError, match="anchor"):
        LD.landing_gait(SMALL, 0.10, TREAD, anchor="somewhere")


def test_the_stride_map_is_monotone_in_the_falls_timing():
    """The handle: one step's stride from the limit cycle grows with the delay of the fall (about
    0.6 m per unit of the step time at 10 cm), so the grid delays the fall of a foot that stands
    behind u* and advances it ahead."""
    _, des = LD.landing_gait(SMALL, 0.10, TREAD)
    assert np.all(np.diff(des.strides[des.shifts >= 0.0]) > 0.0)
    assert 0.4 < des.sensitivity < 0.8
    assert np.all(np.diff(des.grid_shifts) <= 1e-12)  # farther forward on the tread: an earlier fall


def _offsets_spread(result, tread, frm):
    u = LD.landing_offsets(result, tread)[frm:]
    return float(np.ptp(u))


def test_landing_offsets_converge_on_the_exact_model_where_the_timed_design_drifts():
    """7 cm (the design whose foot left the climbing window soonest: 77 stairs): 60 stairs with
    feedback clean, the offset within 1 mm of its limit from stair 10 on; the timed design's offset
    moves by more than 5 cm over the same stairs."""
    rise, steps = 0.07, 60
    r = LD.simulate_landing(SMALL, rise, TREAD, steps=steps)
    assert_clean_climb(r, rise, TREAD, steps)
    assert _offsets_spread(r, TREAD, 10) < 1e-3
    timed = SE.simulate_case(SMALL, rise, TREAD, SD.stair_design(SMALL.name, rise, TREAD), steps=steps)
    u = LD.landing_offsets(timed, TREAD)
    assert len(u) > 20 and np.ptp(u[10:]) > 0.05


def test_feedback_climbs_a_corner_the_timed_design_does_not():
    """SMC at Table III's 45 %, heavy corner, 7 cm: the timed design slips in step 1; with the
    landing feedback 20 stairs clean (REGION_45_LANDING)."""
    rise = 0.07
    plant = SE.corner_plant(SMALL, "heavy")
    design = SD.stair_design(SMALL.name, rise, TREAD)
    timed = SE.simulate_case(SMALL, rise, TREAD, design, plant=plant, smc=True)
    assert not SD.clean(timed, rise)
    r = LD.simulate_landing(SMALL, rise, TREAD, plant=plant, smc=True, steps=20)
    assert_clean_climb(r, rise, TREAD, 20)
    assert "heavy" in LD.REGION_45_LANDING[("tzafestas-small", 7, 362)]


def test_a_rise_whose_feedback_plan_fails_on_the_nominal_model_is_refused():
    with pytest.raises(ValueError, match="landing feedback at rise 0.12 m.*no plan climbs 60 stairs"):
        LD.landing_gait(models.get("tzafestas-human"), 0.12, 0.533)


def _claims():
    out = []
    for (name, cm, mm), corners in LD.REGION_45_LANDING.items():
        for c in SE.CORNERS:
            out.append((name, cm / 100.0, mm / 1000.0, c, c in corners))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name,rise,tread,corner,claimed", _claims(),
                         ids=[f"{n}-{r:.2f}-{t}-{c}" for n, r, t, c, _ in _claims()])  # fmt: skip
def test_the_45_percent_landing_region_both_ways(name, rise, tread, corner, claimed):
    """Every (rise, corner) REGION_45_LANDING claims climbs 20 stairs cleanly with landing feedback;
    every one it leaves out does not."""
    M = models.get(name)
    r = LD.simulate_landing(M, rise, tread, plant=SE.corner_plant(M, corner), smc=True, steps=20)
    if claimed:
        assert_clean_climb(r, rise, tread, 20)
    else:
        assert not (SD.clean(r, rise) and len(r.impacts) >= 20)


@pytest.mark.slow
@pytest.mark.parametrize("name,rise,tread", sorted({(n, cm / 100.0, mm / 1000.0)
                                                   for n, cm, mm in LD.REGION_45_LANDING}))  # fmt: skip
def test_the_exact_model_climbs_200_stairs_with_the_foot_in_place(name, rise, tread):
    """The exact model under CT on a long flight: every stair clean, the offset within 1 cm of u*
    from the first steady step on (u* may be that step's landing, not the starting step's); where
    OFF_TARGET records that it is not (D70 (lowhuman)), the largest error recorded."""
    M = models.get(name)
    plan, des = LD.landing_gait(M, rise, tread)
    r = LD.simulate_landing(M, rise, tread, steps=200)
    assert_clean_climb(r, rise, tread, 200)
    err = float(np.max(np.abs(LD.landing_offsets(r, tread)[1:] - des.target)))
    key = SD._key(name, rise, tread)
    if key in LD.OFF_TARGET:
        assert err >= 0.01 and err == pytest.approx(LD.OFF_TARGET[key], abs=5e-4), err
    else:
        assert err < 0.01, err


@pytest.mark.skipif(_ccore.load() is None, reason="the compiled core is not built")
@pytest.mark.numba  # numba's loop: with -n, on the worker that compiles it for test_c_core
def test_the_c_core_and_the_numba_fallback_walk_the_feedback_alike(monkeypatch):
    """8 stairs at 7 cm with landing feedback: the same impacts and trajectory under both cores
    (the numba loop compiles on first use: minutes cold)."""
    out = {}
    for name in ("c", "numba"):
        monkeypatch.setenv(_ccore.ENV, name)
        out[name] = LD.simulate_landing(SMALL, 0.07, TREAD, steps=8)
    a, b = out["c"], out["numba"]
    assert len(a.impacts) == len(b.impacts) == 8
    assert [i.time for i in a.impacts] == pytest.approx([i.time for i in b.impacts], abs=1e-9)
    assert np.allclose(a.theta, b.theta, atol=1e-9)
    assert np.allclose(LD.landing_offsets(a, TREAD), LD.landing_offsets(b, TREAD), atol=1e-9)


def test_the_return_map_gives_u_the_multiplier_the_law_sets():
    """10 cm, CT on the exact model: with the reference reading u, the return map keeps u in its chart
    (not carried, D33); the cycle is stable with u among its coordinates, and u's own row has
    multiplier 1 - g (the grid's law), where the timed design's is exactly 1."""
    from bipedlab.analysis.poincare import analyze
    from bipedlab.control import ComputedTorque
    from bipedlab.terrain import Stairs

    plan, des = LD.landing_gait(SMALL, 0.10, TREAD)
    ct = ComputedTorque(SMALL, plan.reference, bandwidth=150.0, outputs=plan.outputs)
    res = analyze(plant=SMALL, controller=ct, initial=(plan.theta0, plan.dtheta0), mu=0.66,
                  terrain=Stairs(rise=0.10, tread=TREAD, start=LD.START, count=21), control_period=0.002,
                  substep=0.0005, steps=(1e-5,))  # fmt: skip
    assert res.return_map.carried == () and res.return_map.landing_feedback
    assert res.verdict == "stable" and res.spectral_radius < 0.8
    t = res.extras["tread_offset"]
    assert t["multiplier"] == pytest.approx(1.0 - des.gain, abs=0.03)
    assert abs(t["drift"]) < 1e-6  # at the fixed point the foot stays where it lands
    assert abs(res.fixed_point.x[-1] - des.target) < 0.005


@pytest.mark.usefixtures("figures_unwritten")
def test_the_command_line_climbs_with_landing_feedback_exit_0(tmp_path, capsys):
    import json

    from bipedlab.cli import main

    code = main(["walk", "--terrain", "stairs", "--stair-height", "0.07", "--landing-feedback",
                 "--steps", "30", "--out", str(tmp_path / "x"), "--quiet", "--no-animation"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    summary = json.loads((tmp_path / "x" / "summary.json").read_text())
    assert summary["status"] == "completed_steps" and summary["steps"] == 30
    assert summary["all_impacts_admissible"]


@pytest.mark.parametrize("height, words", [
    ("-0.01", "landing feedback is for a uniform flight of stairs up"),
    ("0.08,0.09", "landing feedback is for a uniform flight of stairs up"),
])  # fmt: skip
def test_the_command_line_refuses_landing_feedback_off_a_uniform_climb(tmp_path, capsys, height, words):
    from bipedlab.cli import main

    code = main(["walk", "--terrain", "stairs", "--stair-height", height, "--landing-feedback",
                 "--steps", "1", "--out", str(tmp_path / "x"), "--quiet"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and words in err, err


def test_the_envelope_studys_landing_rows_agree_with_the_stored_claim():
    """terrain-envelope's quick form (CI) walks the middle tabulated rise with landing feedback: its
    rows say the exact model climbs and the corners as REGION_45_LANDING claims."""
    from bipedlab.studies.base import StudyResult
    from bipedlab.studies.terrain_envelope import landing_rows

    res = StudyResult("t", "t")
    landing_rows(res, quick=True)
    rows = {r.quantity: r.ours for r in res.rows}
    for short, name, tread in (("small", "tzafestas-small", 0.362), ("human", "tzafestas-human", 0.533)):
        rises = SD.tabulated(name, tread)
        h = rises[len(rises) // 2]
        assert rows[f"landing feedback: rises up, CT exact, {short}, tread {tread} m"].endswith("(1 of 1)")
        for c in SE.CORNERS:
            got = rows[f"landing feedback: rises up, SMC {c} 45 %, {short}, tread {tread} m"]
            claimed = c in LD.REGION_45_LANDING[SD._key(name, h, tread)]
            assert got.endswith("(1 of 1)" if claimed else "(0 of 1)"), (c, got)
