"""Sweep files: validation (errors name the entry), run layout, random streams, config hash."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.sweep import load_config
from bipedlab.sweep.axes import parse_axis


def cfg(axes=(), **sweep):
    head = {"seed": 11, **sweep}
    return {"sweep": head, "base": {"steps": 3}, "axes": list(axes)}


@pytest.mark.parametrize(
    "axes, message",
    [
        ([{"name": "uncertanty", "values": [0.1]}], "axes[0] 'uncertanty': unknown axis"),
        ([{"name": "simulate.nosuch", "values": [1]}], "axes[0] 'simulate.nosuch': unknown axis"),
        ([{"name": "initial.theta_offset.0", "values": [0.1]}], "unknown axis 'initial.theta_offset.0'"),
        ([{"name": "mu", "values": []}], "axes[0] 'mu': values is empty"),
        ([{"name": "mu", "linspace": [0.5, 1.0, 0]}], "axes[0] 'mu': empty range (linspace num = 0)"),
        ([{"name": "mu", "uniform": [1.0, 1.0]}], "axes[0] 'mu': empty range (uniform from 1.0 to 1.0)"),
        ([{"name": "steps", "integers": [5, 2]}], "axes[0] 'steps': empty range (integers from 5 to 2)"),
        ([{"name": "mu", "choice": []}], "axes[0] 'mu': choice is empty"),
        ([{"name": "mu", "values": [0.5], "uniform": [0, 1]}], "axes[0] 'mu': give exactly one of"),
        ([{"name": "mu", "range": [0, 1]}], "axes[0] 'mu': unknown key 'range'"),
        ([{"name": "mu", "values": [0.5, "x"]}], "axes[0] 'mu': values mix num and str"),
        ([{"values": [1.0]}], "axes[0]: an axis needs a name"),
        (
            [{"name": "mu", "values": [0.5]}, {"name": "mu", "values": [0.6]}],
            "axes[1] 'mu': the axis is given",
        ),
        ([{"name": "mu", "values": [0.5, -1.0]}], "axes[0] 'mu' value -1.0: mu must be a positive"),
        ([{"name": "controller", "values": ["ct", "nope"]}], "axes[0] 'controller' value 'nope': unknown"),
        ([{"name": "mu", "loguniform": [0.0, 1.0]}], "axes[0] 'mu': loguniform needs 0 < low"),
    ],
)
def test_invalid_axes_name_the_entry(axes, message):
    with pytest.raises(ValueError) as err:
        load_config(cfg(axes))
    assert message in str(err.value)


@pytest.mark.parametrize(
    "data, message",
    [
        ({"sweep": {}}, "[sweep]: seed is required"),
        ({"sweep": {"seed": -1}}, "[sweep] seed must be an integer >= 0, got -1"),
        ({"sweep": {"seed": 1.5}}, "[sweep] seed must be an integer >= 0, got 1.5"),
        ({"sweep": {"seed": "7"}}, "[sweep] seed must be an integer >= 0, got '7'"),
        ({"sweep": {"seed": True}}, "[sweep] seed must be an integer >= 0, got True"),
        ({"sweep": {"seed": 1, "draws": 0}}, "[sweep] draws must be an integer >= 1, got 0"),
        ({"sweep": {"seed": 1, "lanes": "yes"}}, "[sweep] lanes must be true or false, got 'yes'"),
        ({"sweep": {"seed": 1, "sed": 2}}, "[sweep]: unknown key 'sed'"),
        ({"sweep": {"seed": 1}, "bse": {}}, "unknown sweep table 'bse'"),
        ({"sweep": {"seed": 1}, "base": {"modle": "rabbit"}}, "[base]: unknown scenario key 'modle'"),
        ({"sweep": {"seed": 1}, "simulate": {"substeps": 1e-3}}, "[simulate]: unknown option 'substeps'"),
        ({"sweep": {"seed": 1}, "initial": {"speed": 1.0}}, "[initial]: unknown key 'speed'"),
        ({"sweep": {"seed": 1}, "axes": {"name": "mu"}}, "axes must be an array of tables"),
    ],
)
def test_invalid_tables_name_the_entry(data, message):
    with pytest.raises(ValueError) as err:
        load_config(data)
    assert message in str(err.value)


def test_toml_file_errors(tmp_path):
    with pytest.raises(ValueError, match="cannot read sweep file"):
        load_config(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[sweep\nseed = 1\n")
    with pytest.raises(ValueError, match="is not valid TOML"):
        load_config(bad)


def test_run_layout_grid_product_times_draws():
    c = load_config(
        cfg(
            [
                {"name": "uncertainty", "values": [0.1, 0.2, 0.3]},
                {"name": "controller", "values": ["ct", "pd"]},
                {"name": "gait_options.rate", "uniform": [1.2, 1.4]},
            ],
            draws=4,
        )
    )
    assert c.n_runs == 3 * 2 * 4
    seen = set()
    for i in range(c.n_runs):
        s = c.spec(i)
        # first grid axis slowest, draws innermost
        assert s.settings["uncertainty"] == [0.1, 0.2, 0.3][i // 8]
        assert s.settings["controller"] == ["ct", "pd"][(i // 4) % 2]
        assert s.draw == i % 4 and s.seed_key == str(i)
        assert s.scenario.uncertainty == s.settings["uncertainty"]
        assert s.scenario.gait_options["rate"] == s.settings["gait_options.rate"]
        assert 1.2 <= s.settings["gait_options.rate"] < 1.4
        seen.add(s.scenario.seed)
    assert len(seen) == c.n_runs  # one independent stream per run
    with pytest.raises(ValueError, match=r"run index must be an integer in \[0, 24\), got 24"):
        c.spec(24)


def test_streams_are_the_spawn_keys_of_the_root_seed():
    c = load_config(cfg([{"name": "mu", "uniform": [0.5, 1.0]}], draws=5))
    for i in range(c.n_runs):
        axes_stream, seed_stream = np.random.SeedSequence(11, spawn_key=(i,)).spawn(2)
        expected = np.random.Generator(np.random.PCG64(axes_stream)).uniform(0.5, 1.0)
        assert c.spec(i).settings["mu"] == expected
        assert c.spec(i).scenario.seed == int(seed_stream.generate_state(1, np.uint64)[0] >> np.uint64(1))


def test_fixed_seed_and_seed_axis_win_over_the_stream():
    c = load_config({"sweep": {"seed": 3, "draws": 2}, "base": {"steps": 3, "seed": 42}})
    assert {c.spec(i).scenario.seed for i in range(2)} == {42}
    c = load_config(cfg([{"name": "seed", "values": [5, 6]}]))
    assert [c.spec(i).scenario.seed for i in range(2)] == [5, 6]


def test_hash_depends_on_physics_not_on_name_or_spelling():
    a = load_config(cfg([{"name": "mu", "values": [0.5, 1.0]}], name="a"))
    b = load_config(cfg([{"name": "mu", "linspace": [0.5, 1.0, 2]}], name="b"))
    assert a.hash != b.hash  # values and linspace are different axis descriptions
    c = load_config(cfg([{"name": "mu", "values": [0.5, 1.0]}], name="c"))
    assert a.hash == c.hash and len(a.hash) == 64
    d = load_config(cfg([{"name": "mu", "values": [0.5, 1.0]}], name="a", seed=12))
    assert d.hash != a.hash
    # an explicit default is the same physics as the default
    e = load_config({"sweep": {"seed": 11}, "base": {"steps": 3, "mu": 0.66}, "axes": a.canonical()["axes"]})
    assert e.hash == a.hash


def test_initial_and_simulate_targets():
    c = load_config(
        {
            "sweep": {"seed": 1},
            "base": {"steps": 3},
            "initial": {"dtheta_offset": [0.0, 0.1]},
            "simulate": {"substep": 0.00025},
            "axes": [
                {"name": "initial.speed_scale", "values": [0.9, 1.1]},
                {"name": "initial.theta_offset.3", "values": [0.02]},
                {"name": "simulate.control_period", "values": [0.001]},
            ],
        }
    )
    s = c.spec(1)
    assert s.initial == {"speed_scale": 1.1, "theta_offset": {3: 0.02}, "dtheta_offset": {2: 0.1}}
    assert s.simulate == {"substep": 0.00025, "control_period": 0.001}


def test_parse_axis_expands_linspace_and_draws_plain_scalars():
    ax = parse_axis("axes[0]", {"name": "uncertainty", "linspace": [0.1, 2.0, 20]})
    assert len(ax) == 20 and ax.spec[0] == 0.1 and ax.spec[-1] == 2.0
    rng = np.random.default_rng(0)
    ints = parse_axis("a", {"name": "steps", "integers": [2, 3]})
    vals = {ints.draw(rng) for _ in range(50)}
    assert vals == {2, 3} and all(type(v) is int for v in vals)
    ch = parse_axis("a", {"name": "controller", "choice": ["ct", "pd"]})
    assert {ch.draw(rng) for _ in range(50)} == {"ct", "pd"}
    lu = parse_axis("a", {"name": "mu", "loguniform": [0.1, 10.0]})
    draws = np.array([lu.draw(rng) for _ in range(2000)])
    assert draws.min() >= 0.1 and draws.max() <= 10.0
    assert abs(np.mean(np.log10(draws))) < 0.05  # log-uniform: symmetric in log10 about 0


def test_example_sweep_files_load():
    from pathlib import Path

    files = sorted((Path(__file__).resolve().parents[1] / "examples" / "sweeps").glob("*.toml"))
    assert len(files) >= 3
    for f in files:
        c = load_config(f)
        assert c.n_runs >= 1 and c.spec(c.n_runs - 1).index == c.n_runs - 1
    assert load_config(files[-1].with_name("tzafestas_uncertainty.toml")).n_runs == 3 * 20 * 50  # ct, smc, pd
