"""A sweep over a model of one's own (a model file or an inline table, bipedlab.models.files): read once
where the sweep is loaded, carried in the config, registered again wherever a run is made."""

import json

import pytest

from bipedlab.models import files
from bipedlab.sweep.config import load_config
from bipedlab.sweep.runner import run_indices

HEAVY = """name = "heavy-torso"
base = "tzafestas-small"
[torso]
mass = {mass}
"""

SWEEP = """[sweep]
seed = 3
[base]
model = {model}
steps = 2
[[axes]]
name = "uncertainty"
values = [0.0, 0.1]
"""


def _sweep(tmp_path, model='"heavy.toml"', mass=15.5):
    (tmp_path / "heavy.toml").write_text(HEAVY.format(mass=mass))
    path = tmp_path / "own.toml"
    path.write_text(SWEEP.format(model=model))
    return load_config(str(path))


def test_a_model_file_is_read_relative_to_the_sweep_and_its_numbers_key_the_hash(tmp_path,
                                                                                  restore_registries):
    cfg = _sweep(tmp_path)
    assert cfg.base["model"] == "heavy-torso" and set(cfg.models) == {"heavy-torso"}
    assert cfg.models["heavy-torso"]["torso"]["mass"] == 15.5 and cfg.models["heavy-torso"]["base"] == (
        "tzafestas-small")
    assert cfg.canonical()["models"] == cfg.models
    heavier = _sweep(tmp_path, mass=16.0)  # same name, other numbers: another sweep
    assert heavier.hash != cfg.hash
    catalogue = load_config(SWEEP.format(model='"tzafestas-small"'))  # no model of one's own: no key
    assert catalogue.models == {} and "models" not in catalogue.canonical()


def test_a_fresh_worker_registers_the_sweeps_model_before_its_runs(tmp_path, restore_registries):
    cfg = _sweep(tmp_path)
    files._OWN.clear()  # as a spawned worker process starts: the catalogue alone
    spec = cfg.spec(1)
    assert spec.error == "" and spec.scenario.model == "heavy-torso"
    assert files._OWN["heavy-torso"].model.torso.mass == 15.5 and files._OWN["heavy-torso"].base == (
        "tzafestas-small")
    files._OWN.clear()
    rows = run_indices(cfg, [0, 1])
    assert [r["status"] for r in rows] == ["completed_steps"] * 2
    assert all(json.loads(r["scenario"])["scenario"]["model"] == "heavy-torso" for r in rows)


def test_an_axis_over_models_takes_files_and_bad_ones_are_named(tmp_path, restore_registries):
    (tmp_path / "heavy.toml").write_text(HEAVY.format(mass=15.5))
    path = tmp_path / "axis.toml"
    path.write_text(SWEEP.format(model='"tzafestas-small"')
                    + '[[axes]]\nname = "model"\nvalues = ["tzafestas-small", "heavy.toml"]\n')
    cfg = load_config(str(path))
    assert cfg.axes[1].spec == ("tzafestas-small", "heavy-torso") and set(cfg.models) == {"heavy-torso"}
    path.write_text(SWEEP.format(model='"missing.toml"'))
    with pytest.raises(ValueError, match=r"\[base\] model: model 'missing.toml': no such model file"):
        load_config(str(path))
    (tmp_path / "bad.toml").write_text(HEAVY.format(mass=-1.0))
    path.write_text(SWEEP.format(model='"tzafestas-small"')
                    + '[[axes]]\nname = "model"\nvalues = ["bad.toml"]\n')
    with pytest.raises(ValueError, match=r"axes\[1\] values\[0\]: .*mass"):
        load_config(str(path))


def test_an_inline_model_table_is_a_model_of_ones_own(restore_registries):
    cfg = load_config(SWEEP.format(model='"x"').replace('model = "x"\n', "")
                      + '[base.model]\nname = "inline-heavy"\nbase = "tzafestas-small"\n'
                        '[base.model.torso]\nmass = 15.0\n')  # fmt: skip
    assert cfg.base["model"] == "inline-heavy" and cfg.models["inline-heavy"]["torso"]["mass"] == 15.0
