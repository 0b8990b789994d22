"""What D117 (refusespeed2) made cheaper for a mixed plan's one-step runs gives the same runs, bit for bit.

A re-armed computed-torque controller (``ComputedTorque.rearmed``: one controller per search, its
reference replaced at each step) runs as a controller made anew with that reference, whatever its
template ran before; a result frozen without forming its deferred fields (``freeze_result``) counts the
bytes the memo evicts by as the fields formed would, and every field formed after is read-only; the
initial state's check on a shared option set's packed staircase finds the heights the terrain's own
``height`` finds. Compared with fresh runs in this process, not with stored numbers.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest

from bipedlab import models, simulate
from bipedlab.control import ComputedTorque
from bipedlab.sim.simulate import freeze_result
from bipedlab.terrain import Staircase

MODEL = models.get("tzafestas-small")
A, KNEE, RATE = 0.25, 0.2, 1.4
TH0 = np.array([-A, -A, 0.0, -A, -A - KNEE])
DTH0 = np.array([RATE, RATE, 0.0, 0.0, 0.0])
Q_A = np.array([0.0, A, A, KNEE])
Q_B = np.array([0.05, A - 0.1, A + 0.1, KNEE + 0.1])
SERIES = ("t", "theta", "dtheta", "tau", "reference", "error", "internal", "reaction", "foot")


def _same(r, s):
    for name in SERIES:
        assert np.array_equal(getattr(r, name), getattr(s, name), equal_nan=True), name
    assert r.status == s.status and len(r.impacts) == len(s.impacts)
    for i, j in zip(r.impacts, s.impacts, strict=True):
        assert i.theta.tobytes() == j.theta.tobytes() and i.dtheta_plus.tobytes() == j.dtheta_plus.tobytes()


@pytest.mark.parametrize("python_loop", [False, True], ids=["compiled", "python"])
def test_a_rearmed_controller_runs_as_a_new_one_and_carries_nothing_from_its_template(python_loop):
    """The blend (0.05 s) captures each step's starting errors in the controller's state: a template run
    first (on another reference, to its impact) leaves its captured state behind; the re-armed copy's run
    is the new controller's, bit for bit, and the template still tracks its own reference."""
    opts = dict(initial=(TH0, DTH0), steps=1, duration=0.6, contact="record", mu=None)
    opts["python_loop"] = python_loop
    template = ComputedTorque(MODEL, Q_A, bandwidth=25.0, blend=0.05)
    first = simulate(MODEL, template, **opts)
    if python_loop:  # the Python loop's law writes the controller's own state: the blend captured there
        assert np.any(template.state() != 0.0)
    again = template.rearmed(Q_B)
    fresh = ComputedTorque(MODEL, Q_B, bandwidth=25.0, blend=0.05)
    assert np.array_equal(again.state(), fresh.state())  # nothing captured yet
    _same(simulate(MODEL, again, **opts), simulate(MODEL, fresh, **opts))
    # the template is unchanged: its reference, and its run
    assert np.array_equal(template.reference_signal.tables[0].coefficients[0, :, 0], Q_A)
    _same(simulate(MODEL, template, **opts), first)
    assert not np.array_equal(first.tau[:20], simulate(MODEL, fresh, **opts).tau[:20])
    # one re-armed after another: each its own reference
    twice = again.rearmed(Q_A)
    _same(simulate(MODEL, twice, **opts), first)
    with pytest.raises(ValueError, match=r"reference must have shape \(4,\)") as bad:  # as a new one's
        template.rearmed(Q_A[:3])
    with pytest.raises(ValueError) as new:
        ComputedTorque(MODEL, Q_A[:3], bandwidth=25.0, blend=0.05)
    assert str(bad.value) == str(new.value)


def _nbytes_formed(r):
    return sum(v.nbytes for f in fields(r) if isinstance(v := getattr(r, f.name), np.ndarray))


def test_a_frozen_result_counts_its_bytes_unformed_and_freezes_each_field_as_it_is_formed():
    ct = ComputedTorque(MODEL, Q_A, bandwidth=25.0)
    opts = dict(initial=(TH0, DTH0), steps=1, duration=0.6, contact="record", mu=None)
    r, s = simulate(MODEL, ct, **opts), simulate(MODEL, ct, **opts)
    r.theta  # noqa: B018 - one series formed before the freeze, the rest after
    size = freeze_result(r)
    assert size == _nbytes_formed(s) > 0
    _same(r, s)  # the same values
    for f in fields(r):
        v = getattr(r, f.name)
        if isinstance(v, np.ndarray):
            assert not v.flags.writeable, f.name
    for i in r.impacts:
        with pytest.raises(ValueError, match="read-only"):
            i.dtheta_plus[0] = 0.0
    assert freeze_result(r) == size  # again, every field formed: the same count
    assert s.theta.flags.writeable  # its twin, not frozen


def test_the_shared_staircase_check_finds_the_terrains_own_heights():
    """A staircase's option set shared by a second run checks the initial state on the packed staircase:
    an impossible state is still refused, naming the same point, and a possible one runs as the first."""
    ct = ComputedTorque(MODEL, Q_A, bandwidth=25.0)
    stairs = Staircase(rises=(0.03, -0.02, 0.05), tread=0.3, start=0.2)
    opts = dict(terrain=stairs, steps=1, duration=0.2, mu=None)
    first = simulate(MODEL, ct, initial={"theta": TH0, "dtheta": DTH0, "foot": (0.35, 0.03)}, **opts)
    low = {"theta": TH0, "dtheta": DTH0, "foot": (0.35, -0.05)}  # the foot below the first tread
    with pytest.raises(ValueError, match="below the terrain") as shared:
        simulate(MODEL, ct, initial=low, **opts)
    words = str(shared.value)
    with pytest.raises(ValueError, match="below the terrain") as alone:  # an option set of its own
        simulate(MODEL, ct, initial=low, **{**opts, "duration": 0.21})
    assert words == str(alone.value)
    _same(simulate(MODEL, ct, initial={"theta": TH0, "dtheta": DTH0, "foot": (0.35, 0.03)}, **opts), first)
    # the foot's height from the packed staircase where none is given: the terrain's own
    auto = simulate(MODEL, ct, initial={"theta": TH0, "dtheta": DTH0, "foot": (0.35, None)}, **opts)
    assert auto.foot[0, 1] == stairs.height(0.35) == 0.03
