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


def test_a_plot_against_a_mu_axis_of_inf_draws_the_frictionless_point(tmp_path, monkeypatch):
    """matplotlib drops an x of inf without a word: the axis is drawn as labels, inf the last one."""
    import matplotlib.axes

    from bipedlab.sweep.plots import plot_results

    rows = ["run_index,status,success,mu,average_tracking_error"]
    mus = ("1.0", "0.66", "inf")
    rows += [f"{i},completed_steps,True,{mu},{0.001 * (i + 1)}" for i, mu in enumerate(mus)]
    path = tmp_path / "mu.csv"
    path.write_text("\n".join(rows) + "\n")
    drawn, ticks = [], []
    plot = matplotlib.axes.Axes.plot
    set_xticks = matplotlib.axes.Axes.set_xticks

    def record(ax, *args, **kwargs):
        drawn.append(list(args[0]))
        return plot(ax, *args, **kwargs)

    def record_ticks(ax, positions, labels=None, **kwargs):
        ticks.append(list(labels))
        return set_xticks(ax, positions, labels, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "plot", record)
    monkeypatch.setattr(matplotlib.axes.Axes, "set_xticks", record_ticks)
    plot_results(path, tmp_path / "figures", x="mu")
    assert drawn and all(xs == [0, 1, 2] for xs in drawn)  # three finite places: none dropped
    assert ticks and all(t == ["0.66", "1.0", "inf"] for t in ticks)  # in order, inf last
