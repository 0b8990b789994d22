"""Scenarios: plain-data walks with validated fields, shared by the walk job and the sweeps."""

import numpy as np
import pytest

from bipedlab.scenario import Scenario


def test_default_scenario_walks_and_round_trips():
    s = Scenario(steps=3)
    assert Scenario.from_mapping(s.to_dict()) == s
    r = s.run()
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == 3


def test_plant_is_perturbed_and_estimate_is_nominal():
    s = Scenario(uncertainty=0.45, pattern="heavy", steps=1)
    assert np.isclose(s.plant().torso.mass, 1.45 * s.estimate().torso.mass)
    assert s.estimate().name == "tzafestas-small"


@pytest.mark.parametrize(
    "data, match",
    [
        ({"modle": "rabbit"}, "unknown scenario key 'modle'"),
        ({"model": "robot"}, "unknown model 'robot'"),
        ({"controller": "lqr"}, "unknown controller 'lqr'"),
        ({"terrain": "ice"}, "unknown terrain 'ice'"),
        ({"bandwidth": "fast"}, "bandwidth must be a number"),
        ({"bandwidth": -1.0}, "bandwidth"),
        ({"steps": 2.5}, "steps must be an integer"),
        ({"steps": 0}, "steps must be a positive integer"),
        ({"seed": -3}, "seed must be a non-negative integer"),
        ({"pattern": "odd"}, "unknown pattern 'odd'"),
        ({"control_period": 0.0}, "control_period"),
    ],
)
def test_bad_settings_name_the_key(data, match):
    with pytest.raises(ValueError, match=match):
        Scenario.from_mapping(data)


def test_no_gait_for_a_model_is_a_clear_error():
    with pytest.raises(ValueError, match="gait 'tzafestas' is for the 5-link bipeds"):
        Scenario(model="rabbit", steps=1).gait_plan()


def test_local_pd_walks_at_the_fast_sampling_its_literal_gains_need():
    """K_P = lambda^2, K_D = 2 lambda (eq. (26)) on these light links: 20 us sampling walks."""
    r = Scenario(controller="pd", steps=3, control_period=2e-5).run()
    assert r.status.name == "COMPLETED_STEPS" and r.n_steps == 3
    assert r.all_impacts_admissible()
