"""The compass gait walks passively down a ramp from the main job (bipedlab/passive.py)."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import Scenario
from bipedlab.cli import main


def _scenario(slope, steps=20):
    return Scenario(model="compass-gait", terrain="slope", terrain_options={"slope": slope}, steps=steps)


def _post_impact_states(r):
    """theta, dtheta at the first sample of each step (just after each exchange)."""
    idx = [int(np.flatnonzero(r.step == k)[0]) for k in range(1, int(r.step.max()) + 1)]
    return np.hstack([r.theta[idx], r.dtheta[idx]])


@pytest.mark.parametrize("slope", [-0.03, -0.0524])
def test_the_walker_starts_on_its_passive_cycle_and_stays_there(slope):
    r = _scenario(slope).run()
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == 20 and r.all_impacts_admissible()
    assert np.nanmax(np.abs(r.tau)) == 0.0  # passive: no torque (the last sample, at the impact, has none)
    x = _post_impact_states(r)
    # Started on the period-one cycle: every step starts where the last did (Newton's residual
    # 1e-10, amplified by the cycle's multipliers, |lambda| < 1) ...
    assert np.abs(x - x[0]).max() < 1e-6
    # ... and the walker descends the ramp: the stance foot's drop per step is the slope times the step.
    feet = r.foot[[int(np.flatnonzero(r.step == k)[0]) for k in range(1, 21)]]
    assert np.allclose(np.diff(feet[:, 1]), slope * np.diff(feet[:, 0]), atol=1e-9)


def test_past_the_period_doubling_the_walk_ends_with_an_honest_status():
    r = _scenario(-0.1).run()
    assert not r.success and r.n_steps < 20 and r.status.name in ("LIFTOFF", "FELL", "SLIP")


def test_a_rising_ramp_and_level_ground_are_refused_with_the_reason(capsys):
    rising = ["walk", "--model", "compass-gait", "--terrain", "slope", "--slope", "0.02", "--steps", "2"]
    assert main(rising) == 2
    assert "needs a downhill ramp" in capsys.readouterr().err
    assert main(["walk", "--model", "compass-gait", "--steps", "2"]) == 2
    err = capsys.readouterr().err
    assert "compass-gait" in err and "slope" in err and err.count("\n") == 1


def test_the_passive_walk_from_the_command_line(tmp_path, capsys):
    out = tmp_path / "walk"
    args = ["walk", "--model", "compass-gait", "--terrain", "slope", "--slope", "-0.0524", "--steps", "4"]
    code = main([*args, "--no-animation", "--out", str(out)])
    assert code == 0 and (out / "summary.json").is_file() and (out / "stick.png").is_file()
    assert "controller passive, gait passive-cycle" in capsys.readouterr().out


def test_a_ramp_too_steep_for_the_cycle_search_says_the_walk_falls(capsys):
    """usertrial (D159): at -20 % the search's start falls before a step (its residual NaN): the refusal says
    so in words, with the slopes where the cycle is found, not "residual nan"."""
    assert main(["walk", "--model", "compass-gait", "--terrain", "slope", "--slope=-0.2", "--steps", "3",
                 "--quiet"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "falls before completing a step" in err and "nan" not in err and "-0.01 to -0.1" in err
