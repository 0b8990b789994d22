"""A friction axis may take +inf, as ``--mu inf`` and a scenario's ``mu = inf`` do (D113)."""

import math

import pytest

from bipedlab.sweep import load_config

SWEEP = """
[sweep]
seed = 1
[base]
steps = 2
[[axes]]
name = "{name}"
values = [{values}]
"""


def test_a_mu_axis_of_inf_makes_the_frictionless_scenario_and_a_canonical_hash():
    cfg = load_config(SWEEP.format(name="mu", values="0.66, inf"))
    assert [cfg.spec(i).settings["mu"] for i in range(cfg.n_runs)] == [0.66, math.inf]
    # the scenario's own spelling of infinite friction (the contact monitor's mu=None)
    assert [cfg.spec(i).scenario.mu for i in range(cfg.n_runs)] == [0.66, None]
    assert '"inf"' in cfg.canonical_json()  # strict JSON: the hash that keys the rows is defined
    assert cfg.hash != load_config(SWEEP.format(name="mu", values="0.66, 1.0")).hash


@pytest.mark.parametrize(("name", "values"), [("mu", "0.66, nan"), ("mu", "-inf"), ("bandwidth", "150, inf")])
def test_other_non_finite_values_are_still_refused_naming_the_axis(name, values):
    with pytest.raises(ValueError, match=rf"'{name}'.*values must be finite"):
        load_config(SWEEP.format(name=name, values=values))
