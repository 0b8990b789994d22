"""What a biped of one's own walks (docs/decisions.md D102 (ownbiped2), benchmarks/own_models_envelope.py):
flat ground at its base's settings or the nearest that walks it (design_cache.flat_settings), every walk
checked on the nominal model before it is walked (design_cache.prepare_walk), and the refusals' words for
what bipedlab does not do for its own bipeds. The slow tests walk sampled copies up and down stairs,
checked on the trajectory (tests/stair_checks.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bipedlab import Scenario, design_cache, models
from bipedlab.cli import main
from bipedlab.gaits import stair_designs as SD
from bipedlab.models import files

#: A copy of tzafestas-small within x0.7-1.3 per segment (benchmarks/own_models_envelope.py, seed 102,
#: copy 4): at the base's flat-ground settings its stance foot slips just after the first impact.
SLIPPER = """\
name = "{name}"
base = "tzafestas-small"
[torso]
mass = 17.13062921534651
length = 0.4005592103765912
com = 0.23242324552715785
inertia = 0.02522670306132977
[shank]
mass = 2.268608882087302
length = 0.35641699845508384
com = 0.2029000382771411
inertia = 0.025724956996799758
[thigh]
mass = 3.8312606744334627
length = 0.233958966588785
com = 0.18282886130779225
inertia = 0.026739400530390447
"""


@pytest.fixture(autouse=True)
def _own_registry():
    """Each test's registrations and stair rows undone after it (the registries are process-wide)."""
    from bipedlab.gaits.stair_envelope import MODEL_OPTIONS

    registries = (files._OWN, SD.STAIR_TABLE, SD.DESCENT_GAPS, MODEL_OPTIONS)
    saved = [dict(r) for r in registries]
    yield
    for registry, old in zip(registries, saved, strict=True):
        registry.clear()
        registry.update(old)


def slipper(tmp_path, name="slip-small"):
    p = tmp_path / f"{name}.toml"
    p.write_text(SLIPPER.format(name=name), encoding="utf-8")
    return p


def assert_clean_on_its_trajectory(r, steps, mu=0.66):
    """Recomputed from what the run recorded: the steps made, every impulse upward and inside the cone
    (Chevallereau et al. 2004, eq. (20)), the trailing foot lifting off, the support reaction upward and
    inside the cone at every sample."""
    assert r.status.success and r.n_steps == steps, r.status
    for i in r.impacts:
        assert i.impulse[1] > 0.0 and abs(i.impulse[0]) < mu * i.impulse[1]
        assert i.trailing_foot_velocity[1] > 0.0
    ft, fn = r.reaction[:, 0], r.reaction[:, 1]
    ok = np.isfinite(fn)
    assert ok.sum() > 100 and np.all(fn[ok] > 0.0) and np.all(np.abs(ft[ok]) < mu * fn[ok])


def _counted(monkeypatch):
    """Every simulation from here on counted (Scenario.run and bipedlab walk call bipedlab.sim.simulate)."""
    import bipedlab.sim

    calls, real = [], bipedlab.sim.simulate

    def simulate(*args, **kwargs):
        calls.append(kwargs.get("contact", "stop"))
        return real(*args, **kwargs)

    monkeypatch.setattr(bipedlab.sim, "simulate", simulate)
    return calls


# -- flat ground --------------------------------------------------------------------------------------
def test_a_copy_that_slips_at_its_bases_settings_walks_at_the_nearest_that_holds(tmp_path):
    m = models.load(slipper(tmp_path))
    s = Scenario(model=m.name, steps=20)
    before = design_cache.dry_run(s)
    assert before.events_of("slip")  # the base's settings: the stance foot slips
    words = design_cache.violation(before, 0.66)
    assert "slips at step" in words and "mu = 0.66" in words
    point = design_cache.flat_settings(s)
    assert point and set(point) == set(design_cache.FLAT_GRID)
    assert all(v in design_cache.FLAT_GRID[k] for k, v in point.items())
    ready = design_cache.prepare_walk(s)
    assert dict(ready.gait_options) == point
    assert_clean_on_its_trajectory(ready.run(contact="record"), 20)


def test_a_copy_that_walks_at_its_bases_settings_keeps_them(tmp_path):
    m = models.from_mapping({"name": "mild-small", "base": "tzafestas-small", "torso": {"mass": 15.5}})
    s = Scenario(model=m.name, steps=20)
    assert design_cache.flat_settings(s) == {} and design_cache.prepare_walk(s) == s
    c = Scenario(model="tzafestas-small", steps=20)  # a catalogue model: untouched, nothing walked
    assert design_cache.prepare_walk(c) is c


def test_no_flat_setting_is_refused_naming_what_fails_and_the_cli_exits_2(tmp_path, monkeypatch, capsys):
    small = models.get("tzafestas-small")
    from bipedlab.scenario import TZAFESTAS_WALK

    base = TZAFESTAS_WALK["tzafestas-small"]
    monkeypatch.setattr(design_cache, "FLAT_GRID", {k: (base[k],) for k in ("step_time", "swing_fraction",
                                                                            "q_h", "q_k")})  # fmt: skip
    p = slipper(tmp_path)
    with pytest.raises(design_cache.DesignRefused) as err:
        design_cache.flat_settings(Scenario(model=models.load(p).name, steps=20))
    text = str(err.value)
    assert "no flat-ground gait for slip-small" in text and "tzafestas-small's settings" in text
    assert "slips at step" in text and "mu = 0.66" in text and "step_time 0.4-0.4" in text
    out = tmp_path / "w"
    code = main(["walk", "--model", str(p), "--steps", "20", "--no-animation", "--out", str(out)])
    assert code == 2 and "no flat-ground gait for slip-small" in capsys.readouterr().err
    assert not (out / "summary.json").exists() and small is models.get("tzafestas-small")


@pytest.mark.usefixtures("figures_unwritten")
def test_the_cli_walks_the_slipping_copy_at_the_settings_it_names(tmp_path, capsys, monkeypatch):
    """... and walks the search's clean walk at them, not simulating it again (D110 (ownreuse))."""
    p = slipper(tmp_path)
    out = tmp_path / "w"
    calls = _counted(monkeypatch)
    code = main(["walk", "--model", str(p), "--steps", "20", "--no-animation", "--quiet", "--out", str(out)])
    assert len(calls) == 2  # the base's settings (a slip), the first grid point (clean: the walk)
    err = capsys.readouterr().err
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "completed_steps" and s["steps"] == 20 and s["all_impacts_admissible"]
    opts = s["settings"]["gait_options"]
    assert opts and "walking it at " + ", ".join(f"{k} = {v:g}" for k, v in opts.items()) in err


# -- the check before the walk ------------------------------------------------------------------------
def test_bipedlabs_own_settings_that_fail_are_refused_before_the_walk(tmp_path, capsys):
    """The slipping copy at a friction below what its walk needs, flat ground's settings bipedlab's own (no
    gait options): refused before the walk (exit 2), naming mu, nothing written."""
    p = slipper(tmp_path)
    out = tmp_path / "w"
    code = main(["walk", "--model", str(p), "--steps", "20", "--mu", "0.2", "--no-animation",
                 "--out", str(out)])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and "no flat-ground gait for slip-small" in err and "mu = 0.2" in err, err
    assert "gait options of your own (a config file's gait_options) are walked as given" in err
    assert not (out / "summary.json").exists()


@pytest.mark.usefixtures("figures_unwritten")
def test_the_users_gait_options_that_slip_are_walked_to_the_slip_exit_1(tmp_path, capsys, monkeypatch):
    """The slipping copy at its base's settings given as gait options in a config file (D110 (ownreuse)):
    the user's walk, walked as asked: the check's finding said before it (step, time, mu), the walk ending
    with its own status and events, its outputs written, exit 1 as for any walk that falls. Simulated twice:
    the check (which is the walk: reused) and the dry run that words the finding."""
    slipper(tmp_path)
    cfg = tmp_path / "walk.toml"
    cfg.write_text('model = "slip-small.toml"\nsteps = 20\n[gait_options]\nq_h = 0.40\n', encoding="utf-8")
    calls = _counted(monkeypatch)
    out = tmp_path / "w"
    code = main(["walk", "--config", str(cfg), "--no-animation", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 1, err
    assert "note: with the gait options given (q_h = 0.4) slip-small does not walk terrain flat clean" in err
    assert "slips at step 2 (t = 0.305 s)" in err and "mu = 0.66" in err and "walked as asked" in err
    assert "the walk ended early (slipped) after 1 steps" in err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "slipped" and s["steps"] == 1 and s["settings"]["gait_options"] == {"q_h": 0.4}
    assert [e["kind"] for e in s["events"]] == ["slip"] and (out / "events.csv").is_file()
    assert calls == ["stop", "record"]


#: A copy whose swing knee, at these gait options, lifts too little: the swing foot passes 1.2 mm below the
#: ground in every step (a scuff) and the walk goes on, every impact admissible.
SCUFFER = """\
steps = 4
[model]
name = "scuff-small"
base = "tzafestas-small"
[model.torso]
mass = 15.5295
[gait_options]
knee_lift = 0.3
lift_fraction = 0.7
"""


def test_the_users_gait_options_that_scuff_are_walked_as_asked_the_scuffs_said(tmp_path, monkeypatch):
    """A scuff is a contact event the walk survives (D110 (ownreuse)): the user's walk (a config file's model
    and gait options, read as bipedlab walk reads them) is made ready, not refused; the check's finding
    names the first scuff, its depth and the count; the check is the walk, complete (the command line's exit
    0) with the scuffs in its events, simulated once. Refused where bipedlab chose the settings (_clean)."""
    from bipedlab import config

    cfg = tmp_path / "walk.toml"
    cfg.write_text(SCUFFER, encoding="utf-8")
    s = config.load(str(cfg)).scenario
    calls, said = _counted(monkeypatch), []
    ready = design_cache.ready_walk(s, notice=said.append)
    assert calls == ["stop"] and ready.scenario == s
    r = ready.result
    assert r.status.success and r.n_steps == 4 and all(i.admissible for i in r.impacts)
    assert [e.kind.name for e in r.events if e.kind.name not in ("TOUCHDOWN", "EXCHANGE")] == ["SCUFF"] * 3
    assert not design_cache._clean(r, 4)
    assert ready.finding.startswith("the swing foot scuffs the ground at step 2 (t = 0.349 s), 1.2 mm below")
    assert "3 scuffs in the walk, no other contact event" in ready.finding
    assert said == [f"note: with the gait options given (knee_lift = 0.3, lift_fraction = 0.7) scuff-small "
                    f"does not walk terrain flat clean on its nominal model: {ready.finding}; walked as "
                    f"asked (bipedlab refuses only the settings it chooses)"]  # fmt: skip


def test_a_clean_own_walk_is_its_check_bit_for_bit_and_a_perturbed_one_is_not_reused(tmp_path):
    """The check's result (contact events ending it, as the walk's) against a fresh Scenario.run(): every
    time series byte for byte, the events, the impacts, the status (D110 (ownreuse)). With uncertainty the
    plant is another robot: nothing reused. A walk given another model's simulation refuses it."""
    m = models.from_mapping({"name": "mild-small", "base": "tzafestas-small", "torso": {"mass": 15.5}})
    s = Scenario(model=m.name, steps=4)
    ready = design_cache.ready_walk(s)
    fresh = s.run()
    got = ready.result
    assert ready.scenario == s and ready.finding is None and got is not fresh
    assert got.status == fresh.status and got.n_steps == 4 and got.events == fresh.events
    for name in ("t", "theta", "dtheta", "tau", "reference", "error", "foot", "reaction", "stance", "step"):
        assert getattr(got, name).tobytes() == getattr(fresh, name).tobytes(), name
    assert [(i.time, i.impulse.tobytes()) for i in got.impacts] == [(i.time, i.impulse.tobytes())
                                                                      for i in fresh.impacts]  # fmt: skip
    assert got.settings == fresh.settings
    shaken = design_cache.ready_walk(s.replace(uncertainty=0.1, seed=3))
    assert shaken.result is None and shaken.scenario.uncertainty == 0.1
    from bipedlab.walk import walk

    with pytest.raises(ValueError, match="simulated: a walk of 'mild-small', not of this scenario's"):
        walk(Scenario(steps=2), tmp_path / "w", simulated=got, animation=False)
    # the same model walked otherwise: another walk's outputs would be written under this one's settings
    for other, words in ((s.replace(steps=3), "its steps 4, this scenario's 3"),
                         (s.replace(mu=None), "its mu 0.66, this scenario's None"),
                         (s.replace(controller="smc"), "its controller ComputedTorque, this scenario's")):
        with pytest.raises(ValueError, match=rf"simulated: not this scenario's walk \({words}"):
            walk(other, tmp_path / "w", simulated=got, animation=False)
    assert not (tmp_path / "w").exists()


# -- what bipedlab does not do for its own bipeds: refused before any design ------------------------------
def test_the_robust_designs_are_refused_for_an_own_biped_before_any_design(tmp_path, monkeypatch, capsys):
    """--robust-design reads ROBUST_DESIGNS, searched for the catalogue bipeds only: refused naming the flag,
    the bipeds it holds and the model, before a stair row is designed (the designer is never called)."""
    from bipedlab.gaits import stair_homotopy

    calls = []
    monkeypatch.setattr(stair_homotopy, "design_stairs", lambda *a, **k: calls.append(a))
    monkeypatch.setenv("BIPEDLAB_CACHE", str(tmp_path / "cache"))
    p = slipper(tmp_path, "rob-small")
    code = main(["walk", "--model", str(p), "--terrain", "stairs", "--stair-height", "0.10",
                 "--robust-design", "--no-animation", "--out", str(tmp_path / "w")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and calls == [], err
    assert "robust_design (--robust-design)" in err and "catalogue bipeds only" in err
    assert "tzafestas-small" in err and "(rob-small, walking as tzafestas-small)" in err

# -- slow: sampled copies up and down stairs, designed as the command line designs them ------------------
#: Two of benchmarks/own_models_envelope.py's copies (seed 102): #0 within x0.8-1.2, #4 within x0.7-1.3.
#: (mass kg, length m, com m, inertia kg m^2) of each segment.
COPIES = {
    "own20-102-0": {
        "torso": (12.62499466155263, 0.4930668302521363, 0.2861005064425976, 0.036870105663308735),
        "shank": (2.012518027817281, 0.35061693567297264, 0.1995981953078067, 0.03186323544782099),
        "thigh": (6.062952441896839, 0.30378489366396927, 0.23739481756522104, 0.03949083850416217),
    },
    "own30-102-4": {  # SLIPPER: slips on flat ground at its base's settings
        "torso": (17.13062921534651, 0.4005592103765912, 0.23242324552715785, 0.02522670306132977),
        "shank": (2.268608882087302, 0.35641699845508384, 0.2029000382771411, 0.025724956996799758),
        "thigh": (3.8312606744334627, 0.233958966588785, 0.18282886130779225, 0.026739400530390447),
    },
}


def copy_model(name):
    fields = ("mass", "length", "com", "inertia")
    data = {"name": name, "base": "tzafestas-small",
            **{seg: dict(zip(fields, v, strict=True)) for seg, v in COPIES[name].items()}}  # fmt: skip
    return models.from_mapping(data)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(COPIES))
@pytest.mark.parametrize("rise", (0.10, -0.04))
def test_a_sampled_copy_walks_stairs_up_and_down_clean_on_its_trajectory(name, rise, tmp_path, monkeypatch):
    """The rows designed for the copy (design_cache.prepare_walk, as the command line: ~5-15 s of CPU a
    rise), then 20 stairs walked through Scenario and checked on the trajectory: every touchdown on its
    own stair, inside its tread, every impact admissible, the reaction in the cone, no contact event, the
    feet clear of the staircase (going up) or of the nose (going down)."""
    from stair_checks import assert_clean_descent, assert_clean_flight, scenario_walk

    monkeypatch.setenv("BIPEDLAB_CACHE", str(tmp_path))
    m = copy_model(name)
    s = Scenario(model=name, terrain="stairs", stair_height=rise, stair_count=22, steps=20)
    assert design_cache.prepare_walk(s) == s  # designed, registered and checked; nothing changed
    assert SD._key(name, rise, 0.362) in SD.STAIR_TABLE
    r = scenario_walk(name, rise)
    if rise > 0:
        assert_clean_flight(r, rise, 20, 0.362, m, 0.66)
    else:
        assert [i.foot[1] for i in r.impacts] == pytest.approx(list(rise * np.arange(1, 21)), abs=1e-9)
        assert_clean_descent(r, rise, 0.362)
