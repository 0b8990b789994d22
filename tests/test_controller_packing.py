"""The built-in laws' packed parameters and reference, kept between runs while their sources hold (D66).

``CompiledController.compiled`` packs the law's parameters and the reference once and repacks when a
source's values differ. The sources are writeable arrays (the gains, the output maps, the reference's
tables), so a cache keyed on the objects' identity would hand a run the values of an earlier one;
these tests change each kind of source in place between runs and compare with a controller built
afresh from the changed values.
"""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models, simulate
from bipedlab.control import ComputedTorque, JointPD, SlidingMode
from bipedlab.gaits.reference import PiecewisePolynomial, StepReference

M = models.get("tzafestas-small")
TH0 = np.array([0.05, 0.05, 0.0, 0.3, -0.2])


def _ramp(slope: float) -> StepReference:
    """A linear reference from 0.1 rad (one piece, degree 1) on every actuated joint."""
    c = np.zeros((1, 4, 2))
    c[0, :, 0], c[0, :, 1] = 0.1, slope
    return StepReference((PiecewisePolynomial(np.array([0.0, 1.0]), c),))


def _packed(ctrl):
    kind, cp, cs, rp = ctrl.compiled()
    return kind, cp, rp


def _same(a, b) -> bool:
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def _run(ctrl):
    return simulate(M, ctrl, initial=(TH0, np.zeros(5)), duration=0.04, exchange=None, contact="record",
                    fall_hip_height=-10, fall_torso_angle=10)  # fmt: skip


@pytest.mark.parametrize("law", ["ct", "smc", "pd"])
def test_an_unchanged_controller_packs_as_a_fresh_one(law):
    build = {"ct": lambda: ComputedTorque(M, _ramp(0.2), bandwidth=40.0, blend=0.01),
             "smc": lambda: SlidingMode(M, _ramp(0.2), bandwidth=40.0, integral_fraction=0.2),
             "pd": lambda: JointPD(M, _ramp(0.2), bandwidth=20.0)}[law]  # fmt: skip
    a, b = build(), build()
    first = _packed(a)
    again = _packed(a)  # from the cache
    fresh = _packed(b)
    for x, y, z in zip(first[1:], again[1:], fresh[1:], strict=True):
        assert _same(x, y) and _same(x, z)
    assert a.compiled()[1] is not a.compiled()[1]  # each call's arrays are its own


def test_gains_changed_in_place_reach_the_next_run():
    ct = ComputedTorque(M, _ramp(0.2), bandwidth=40.0)
    r1 = _run(ct)
    ct.kp *= 4.0  # in place: the same array object
    ct.kd[:] = 2.0 * ct.kd
    r2 = _run(ct)
    fresh = ComputedTorque(M, _ramp(0.2), kp=ct.kp.copy(), kd=ct.kd.copy())
    assert _same(_packed(ct)[1], _packed(fresh)[1])
    assert np.array_equal(r2.tau, _run(fresh).tau, equal_nan=True)
    assert not np.array_equal(r1.tau, r2.tau, equal_nan=True)


def test_a_reference_changed_in_place_reaches_the_next_run():
    ct = ComputedTorque(M, _ramp(0.2), bandwidth=40.0)
    r1 = _run(ct)
    table = ct.reference_signal.tables[0]
    table.coefficients[0, :, 1] = -0.5  # the table's own array, changed in place
    table.knots[1] = 2.0
    r2 = _run(ct)
    c = np.zeros((1, 4, 2))
    c[0, :, 0], c[0, :, 1] = 0.1, -0.5
    fresh = ComputedTorque(M, StepReference((PiecewisePolynomial(np.array([0.0, 2.0]), c),)), bandwidth=40.0)
    assert _same(_packed(ct)[2], _packed(fresh)[2])
    assert np.array_equal(r2.error, _run(fresh).error, equal_nan=True)
    assert not np.array_equal(r1.error, r2.error, equal_nan=True)


def test_rebound_and_scalar_sources_are_repacked():
    smc = SlidingMode(M, _ramp(0.2), bandwidth=40.0, integral_fraction=0.2)
    _packed(smc)
    smc.eta = 2.5 * smc.eta  # a plain number rebound
    smc._S_out[0, 0] += 1.0  # an output map changed in place
    smc.reference_signal = _ramp(-0.3)  # the reference rebound
    fresh_cp = smc._cp()
    kind, cp, rp = _packed(smc)
    assert _same(cp, fresh_cp)
    assert _same(rp, _ramp(-0.3).packed())


def test_a_returned_array_changed_by_its_caller_leaves_the_cache():
    pd = JointPD(M, _ramp(0.2), bandwidth=20.0)
    kind, cp, rp = _packed(pd)
    want_cp, want_rp = cp.copy(), rp.copy()
    cp[:] = 0.0
    rp[:] = 0.0
    assert _same(_packed(pd)[1], want_cp) and _same(_packed(pd)[2], want_rp)
