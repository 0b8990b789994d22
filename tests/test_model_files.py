"""Models as files (bipedlab.models.files), the command line's --model FILE and the stair-design cache
(bipedlab.design_cache): round trips, every class of bad field refused naming field, value and file, a
file model walked from the command line, the cache's key and its read-back."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from bipedlab import Scenario, design_cache, models
from bipedlab.cli import main
from bipedlab.gaits import stair_designs as SD
from bipedlab.gaits.stair_homotopy import ContinuedDesign, StairDesigns
from bipedlab.models import files

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "models"

HEAVY = """\
# tzafestas-small with a heavier torso and longer shank in leg 1
name = "heavy-small"
base = "tzafestas-small"
[torso]
mass = 16.0
[leg1.shank]
length = 0.35
"""

#: Both legs changed alike (Tzafestas's gait holds one posture for both legs).
SYMMETRIC = """\
name = "sym-small"
base = "tzafestas-small"
torso = { mass = 16.0 }
thigh = { length = 0.32, com = 0.25 }
"""


@pytest.fixture(autouse=True)
def _own_registry():
    """Each test's registrations and stair rows undone after it (the registry is process-wide)."""
    own, table, gaps = dict(files._OWN), dict(SD.STAIR_TABLE), dict(SD.DESCENT_GAPS)
    yield
    files._OWN.clear()
    files._OWN.update(own)
    SD.STAIR_TABLE.clear()
    SD.STAIR_TABLE.update(table)
    SD.DESCENT_GAPS.clear()
    SD.DESCENT_GAPS.update(gaps)


def write(tmp_path, text, name="biped.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


# -- round trips ----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", models.names())
def test_round_trip_of_every_catalogue_model(name):
    m = models.get(name)
    data = m.to_mapping()
    assert models.from_mapping(data, register_it=False) == m
    assert models.from_mapping(json.loads(json.dumps(data)), register_it=False) == m
    assert models.from_mapping(tomllib.loads(models.to_toml(m)), register_it=False) == m
    # the data is plain: a copy of it does not share the model's state
    assert json.loads(json.dumps(data)) == data


def test_a_changed_model_is_the_base_with_those_numbers(tmp_path):
    m = models.load(write(tmp_path, HEAVY))
    base = models.get("tzafestas-small")
    assert m.name == "heavy-small" and models.get("heavy-small") is m
    assert models.base_of("heavy-small") == models.base_of("heavy-small~perturbed") == "tzafestas-small"
    assert m.torso.mass == 16.0 and m.legs[1][0].length == 0.35
    assert m.legs[0] == base.legs[0] and m.legs[1][1] == base.legs[1][1]  # the rest untouched
    assert "torso.mass 14.79 -> 16" in m.notes and "leg1.shank.length 0.332 -> 0.35" in m.notes
    # the same biped built independently, by scaling the catalogue model: the same dynamics
    ref = base.perturbed(mass={"torso": 16.0 / 14.79}, length={"leg1.shank": 0.35 / 0.332})
    theta, dtheta = [0.1, -0.2, 0.05, 0.3, 0.1], [1.0, 0.5, -0.2, 2.0, -1.0]
    for stance in (0, 1):
        assert np.allclose(m.mass_matrix(theta, stance), ref.mass_matrix(theta, stance), rtol=1e-12)
        assert np.allclose(m.bias(theta, dtheta, stance), ref.bias(theta, dtheta, stance), rtol=1e-12)
    # its full description reads back to it, from TOML and from JSON
    full = write(tmp_path, models.to_toml(m), "full.toml")
    assert models.load(full, register_it=False) == m
    js = write(tmp_path, json.dumps(m.to_mapping()), "full.json")
    assert models.load(js, register_it=False) == m


def test_a_full_description_without_base_walks_as_the_nearest_catalogue_biped_of_its_kind(tmp_path):
    data = models.get("tzafestas-human").to_mapping()
    data["name"] = "my-human"
    data["torso"]["mass"] = 45.0
    m = models.from_mapping(data)
    assert models.base_of(m) == "tzafestas-human"  # the five-link structure, the human's leg length
    data = models.get("yang-kneeless").to_mapping()
    data["name"] = "my-yang"
    assert models.base_of(models.from_mapping(data)) == "yang-kneeless"
    # no catalogue biped of its structure: its own, and no gait walks it (a refusal naming it)
    data = models.get("compass-gait").to_mapping()
    data["name"] = "odd-walker"
    for leg in data["legs"]:
        leg[0]["name"] = "strut"  # another segment name: not the compass gait's structure
    models.from_mapping(data)
    assert models.base_of("odd-walker") == "odd-walker"
    with pytest.raises(ValueError, match="odd-walker"):
        Scenario(model="odd-walker")


# -- every bad field refused at the boundary ------------------------------------------------------------
SEG = '{name="leg", mass=1, length=1, com=0.5, inertia=1}'
JOINTS = '[{name="ground", outer=0}, {name="hip", inner=0, outer=1}, {name="hip2", inner=1, outer=2}]'


def full(legs=f"[[{SEG}], [{SEG}]]", joints=JOINTS, extra=""):
    """A full description of a three-link walker (as in docs/guide/adding-a-model.md), one field changed."""
    torso = SEG.replace('"leg"', '"torso"')
    return f"{extra}\nlegs = {legs}\ntorso = {torso}\njoints = {joints}\n"


BAD = [
    # (file text, what the message must hold)
    ('base = "tzafestas-small"\nmas = 3.0', ["'mas'", "accepted"]),  # unknown top-level key
    ('base = "tzafestas-small"\n[torso]\nmas = 3.0', ["'mas'", "torso"]),  # unknown key in a segment
    ('base = "tzafestas-small"\n[leg0.foot]\nmass = 3.0', ["leg0.foot", "shank"]),  # unknown segment
    ('base = "tzafestas-small"\n[torso]\nmass = nan', ["torso.mass", "nan"]),  # non-finite
    ('base = "tzafestas-small"\n[thigh]\ninertia = inf', ["thigh.inertia", "inf"]),
    ('base = "tzafestas-small"\n[torso]\nmass = -3.0', ["torso.mass", "-3.0", "positive"]),  # negative
    ('base = "tzafestas-small"\n[shank]\nlength = 0.0', ["shank.length", "0.0"]),
    ('base = "tzafestas-small"\n[shank]\ncom = -0.1', ["shank.com", "-0.1"]),
    ('base = "tzafestas-small"\n[shank]\ncom = 0.4', ["shank.com", "0.4", "beyond", "0.332"]),  # off link
    ('base = "tzafestas-small"\n[leg1.thigh]\nlength = 0.2', ["leg1.thigh.com", "0.236", "beyond"]),
    ('base = "tzafestas-small"\n[torso]\nmass = "heavy"', ["torso.mass", "'heavy'", "number"]),  # types
    ('base = "tzafestas-small"\n[torso]\nmass = true', ["torso.mass", "True", "number"]),
    ('base = "tzafestas-small"\ntorso = 3.0', ["torso", "3.0", "table"]),
    ("base = 3", ["base", "3", "string"]),
    ('base = "nao"', ["base", "'nao'", "catalogue"]),
    ('base = "tzafestas-small"\nname = "rabbit"', ["name", "'rabbit'", "catalogue"]),
    ('base = "tzafestas-small"\nname = "a~b"', ["name", "'a~b'", "~"]),
    ('base = "tzafestas-small"\ngravity = -9.81', ["gravity", "-9.81"]),
    ('mass = 3.0', ["base", "full description", "mass"]),  # neither kind of file
    ('legs = []\ntorso = {}\njoints = []', ["legs", "[]"]),  # a full description's fields
    ('legs = [[], []]\ntorso = {}\njoints = []', ["legs[0]", "[]"]),
    (full(legs=f'[[{{name="leg", mass=1, length=1, com=0.5}}], [{SEG}]]'), ["legs[0][0].inertia", "missing"]),
    (full(extra="swing_frame = [1, 0]"), ["swing_frame", "[1, 0]"]),
    (full(joints=JOINTS.replace("outer=1}", "outer=1, sign=2}")), ["joints[1].sign", "2"]),
    (full(joints=JOINTS.replace("outer=1}", "outer=7}")), ["hip", "out of range"]),
    (full(joints=JOINTS.replace("outer=0}", "outer=0, spring=3}")), ["'spring'", "joints[0]"]),
    (full(extra='model = "x"'), ["'model'", "full description"]),
]


@pytest.mark.parametrize("text, words", BAD, ids=[f"bad{k}" for k in range(len(BAD))])
def test_a_bad_field_is_refused_naming_it_its_value_and_the_file(tmp_path, text, words):
    p = write(tmp_path, text)
    with pytest.raises(ValueError) as err:
        models.load(p)
    msg = str(err.value)
    assert str(p) in msg, msg
    for w in words:
        assert w in msg, (w, msg)
    assert "biped" not in files._OWN  # nothing registered


def test_bad_files_and_bad_json(tmp_path):
    with pytest.raises(ValueError, match="not valid TOML"):
        models.load(write(tmp_path, "torso = ["))
    with pytest.raises(ValueError, match=r"torso\.mass = nan"):  # JSON's NaN is refused like TOML's
        models.load(write(tmp_path, '{"base": "tzafestas-small", "torso": {"mass": NaN}}', "b.json"))
    with pytest.raises(ValueError, match="not valid JSON"):
        models.load(write(tmp_path, "{", "b.json"))
    with pytest.raises(ValueError, match="cannot read"):
        models.load(tmp_path / "absent.toml")


def test_the_example_files_load():
    heavy = models.load(EXAMPLES / "heavy-torso-small.toml")
    base = models.get("tzafestas-small")
    assert heavy.torso.mass == pytest.approx(1.05 * base.torso.mass, rel=1e-12) and heavy.legs == base.legs
    walker = models.load(EXAMPLES / "my-walker.json")
    assert walker.n_links == 3 and walker.n_inputs == 2 and models.base_of(walker) == "my-walker"
    D = walker.mass_matrix([0.2, 0.1, -0.3])
    assert np.allclose(D, D.T) and np.all(np.linalg.eigvalsh(D) > 0)


# -- the command line ----------------------------------------------------------------------------------
@pytest.mark.usefixtures("figures_unwritten")
def test_cli_walks_a_model_file_on_flat_ground(tmp_path, capsys):
    p = write(tmp_path, SYMMETRIC)
    out = tmp_path / "walk"
    code = main(["walk", "--model", str(p), "--steps", "3", "--no-animation", "--quiet", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    assert s["settings"]["model"] == "sym-small" and s["gait"] == "tzafestas" and s["steps"] == 3
    assert s["status"] == "completed_steps" and s["all_impacts_admissible"]
    # the walk is the file's biped: the same scenario on the catalogue biped walks differently
    own = Scenario(model="sym-small", steps=3).run()
    cat = Scenario(model="tzafestas-small", steps=3).run()
    assert own.duration == pytest.approx(s["duration"], abs=1e-9)
    assert not np.allclose(own.tau[: len(cat.tau) // 2], cat.tau[: len(cat.tau) // 2])
    # legs of two builds: Tzafestas's gait (one posture for both legs) is refused, naming how, exit 2
    asym = write(tmp_path, HEAVY, "asym.toml")
    code = main(["walk", "--model", str(asym), "--steps", "3",
                 "--no-animation", "--quiet", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "two legs are alike" in err and "shank.length 0.332 / 0.35" in err


def test_cli_model_neither_name_nor_file_names_both(tmp_path, capsys):
    assert main(["walk", "--model", "nao", "--steps", "1", "--out", str(tmp_path / "w")]) == 2
    err = capsys.readouterr().err
    assert "unknown model 'nao'; known:" in err and "tzafestas-small" in err and "no model file 'nao'" in err
    assert main(["walk", "--model", str(tmp_path / "nao.toml"), "--out", str(tmp_path / "w")]) == 2
    assert "no such model file" in capsys.readouterr().err
    bad = write(tmp_path, 'base = "tzafestas-small"\n[torso]\nmass = -1.0')
    assert main(["walk", "--model", str(bad), "--out", str(tmp_path / "w")]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "torso.mass = -1.0" in err
    assert main(["models", "--show", str(bad)]) == 2


def test_cli_models_show_and_toml(tmp_path, capsys):
    p = write(tmp_path, HEAVY)
    assert main(["models", "--show", str(p), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["name"] == "heavy-small" and report["walks_as"] == "tzafestas-small"
    assert report["file"] == str(p)
    m = models.get("heavy-small")
    assert np.allclose(report["mass_matrix"], m.mass_matrix(np.zeros(5)))
    assert main(["models", "tzafestas-small", "--toml"]) == 0
    text = capsys.readouterr().out
    mine = models.from_mapping(tomllib.loads(text))  # a start for one's own: it reads back, renamed
    assert mine.name == "my-tzafestas-small" and mine.legs == models.get("tzafestas-small").legs
    urdf = tmp_path / "heavy.urdf"  # export-model takes the file too: the torso's mass is the file's
    assert main(["export-model", str(p), "--format", "urdf", "--out", str(urdf)]) == 0
    assert '<mass value="16.0"/>' in urdf.read_text() and '<mass value="14.79"/>' not in urdf.read_text()


def test_config_holds_the_model_inline_or_as_a_file_relative_to_it(tmp_path):
    from bipedlab import config

    sub = tmp_path / "cfg"
    sub.mkdir()
    write(sub, HEAVY)
    cfg = write(sub, 'model = "biped.toml"\nsteps = 2\n', "walk.toml")
    assert config.load(cfg).scenario.model == "heavy-small"
    inline = write(tmp_path, 'steps = 2\n[model]\nname = "inline-small"\nbase = "tzafestas-small"\n'
                             '[model.thigh]\nmass = 5.5\n', "inline.toml")  # fmt: skip
    s = config.load(inline).scenario
    assert s.model == "inline-small" and models.get("inline-small").legs[0][1].mass == 5.5
    text = 'steps = 2\n[model]\nname = "b"\nbase = "tzafestas-small"\n[model.thigh]\nmass = -5.5\n'
    bad = write(tmp_path, text, "b.toml")
    with pytest.raises(ValueError, match=r"\[model\] table of .*b\.toml.*thigh\.mass = -5\.5"):
        config.load(bad)
    bad = write(tmp_path, text.replace('name = "b"\n', ""), "b.toml")
    with pytest.raises(ValueError, match=r"\[model\] table of .*b\.toml: name is missing"):
        config.load(bad)


# -- the stair-design cache ----------------------------------------------------------------------------
def small_row(rise=0.10, tread=0.362):
    """The catalogue's own row at ``rise``: a real design, standing in for a continued one."""
    return SD.STAIR_TABLE[SD._key("tzafestas-small", rise, tread)]


def counting_designer(calls, refuse=None):
    def design(model, rises, tread, log=None):
        calls.append((model.name, tuple(rises), tread))
        found = tuple(ContinuedDesign(model.name, "tzafestas-small", r, tread, *small_row(r), (1.0,), 1, 0.0)
                      for r in rises if r != refuse)  # fmt: skip
        refused = {refuse: f"rise {refuse:g} m: stalls 40.0 % of the way"} if refuse in rises else {}
        return StairDesigns(model.name, "tzafestas-small", tread, found, refused)

    return design


def test_the_cache_key_changes_with_every_parameter_and_not_with_the_name():
    m = models.from_mapping({"name": "k-small", "base": "tzafestas-small", "torso": {"mass": 15.0}})
    key = design_cache.design_key(m, [0.10], 0.362, "tzafestas-small")
    data = m.to_mapping()
    changed = []
    for where in [("torso",), ("legs", 0, 0), ("legs", 0, 1), ("legs", 1, 0), ("legs", 1, 1)]:
        for field in ("mass", "length", "com", "inertia"):
            d = json.loads(json.dumps(data))
            seg = d[where[0]] if len(where) == 1 else d["legs"][where[1]][where[2]]
            seg[field] *= 0.999
            changed.append(models.from_mapping(d, register_it=False))
    d = json.loads(json.dumps(data))
    d["gravity"] = 9.80
    changed.append(models.from_mapping(d, register_it=False))
    keys = {design_cache.design_key(c, [0.10], 0.362, "tzafestas-small") for c in changed}
    assert len(keys) == len(changed) and key not in keys
    assert design_cache.design_key(m, [0.11], 0.362, "tzafestas-small") != key
    assert design_cache.design_key(m, [0.10], 0.363, "tzafestas-small") != key
    assert design_cache.design_key(m, [0.10], 0.362, "tzafestas-human") != key
    renamed = models.from_mapping({**data, "name": "other", "notes": "x"}, register_it=False)
    assert design_cache.design_key(renamed, [0.10], 0.362, "tzafestas-small") == key


def test_the_cache_key_changes_with_the_version(monkeypatch):
    m = models.get("tzafestas-small")
    key = design_cache.design_key(m, [0.10], 0.362, "tzafestas-small")
    monkeypatch.setattr(design_cache, "__version__", "99.0")
    assert design_cache.design_key(m, [0.10], 0.362, "tzafestas-small") != key


def test_the_cache_key_changes_with_the_designers_revision(monkeypatch):
    from bipedlab.gaits import stair_homotopy

    m = models.get("tzafestas-small")
    key = design_cache.design_key(m, [0.10], 0.362, "tzafestas-small")
    monkeypatch.setattr(stair_homotopy, "REVISION", stair_homotopy.REVISION + 1)
    assert design_cache.design_key(m, [0.10], 0.362, "tzafestas-small") != key


def test_rows_for_a_rise():
    assert design_cache.rows_for([0.10]) == (0.10,)
    assert design_cache.rows_for([0.105, 0.10]) == (0.10, 0.11)
    assert design_cache.rows_for([-0.035]) == (-0.04, -0.03)
    m = models.from_mapping({"name": "l-small", "base": "tzafestas-small", "torso": {"mass": 15.5}})
    calls = []
    with pytest.raises(design_cache.DesignRefused, match="within 1 cm of level ground"):
        design_cache.ensure_stairs(m, [0.005], 0.362, designer=counting_designer(calls))
    assert calls == []


def test_a_cached_row_is_read_back_instead_of_designed_again(tmp_path, monkeypatch):
    monkeypatch.setenv("BIPEDLAB_CACHE", str(tmp_path / "cache"))
    assert design_cache.cache_dir() == tmp_path / "cache"
    m = models.from_mapping({"name": "c-small", "base": "tzafestas-small", "torso": {"mass": 15.5}})
    calls, notes = [], []
    design = counting_designer(calls)
    design_cache.ensure_stairs(m, [0.10], 0.362, notice=notes.append, designer=design)
    assert len(calls) == 1 and SD._key("c-small", 0.10, 0.362) in SD.STAIR_TABLE
    files_written = list((tmp_path / "cache" / "stair-designs").glob("*.json"))
    assert len(files_written) == 1 and "designed" in notes[-1]
    row = SD.STAIR_TABLE[SD._key("c-small", 0.10, 0.362)]
    assert design_cache.ensure_stairs(m, [0.10], 0.362, designer=design) is None  # registered: nothing to do
    assert len(calls) == 1
    # a fresh process (the row not registered) reads the row back, under the model's name, without designing
    del SD.STAIR_TABLE[SD._key("c-small", 0.10, 0.362)]
    got = design_cache.ensure_stairs(m, [0.10], 0.362, notice=notes.append, designer=design)
    assert len(calls) == 1 and "read from the cache" in notes[-1]
    assert SD.STAIR_TABLE[SD._key("c-small", 0.10, 0.362)] == row and got.designs[0].model == "c-small"
    # the same biped under another name reads the same file; another biped designs anew
    twin = models.from_mapping({"name": "c-twin", "base": "tzafestas-small", "torso": {"mass": 15.5}})
    design_cache.ensure_stairs(twin, [0.10], 0.362, designer=design)
    assert len(calls) == 1 and SD.STAIR_TABLE[SD._key("c-twin", 0.10, 0.362)] == row
    other = models.from_mapping({"name": "c-other", "base": "tzafestas-small", "torso": {"mass": 15.6}})
    design_cache.ensure_stairs(other, [0.10], 0.362, designer=design)
    assert len(calls) == 2
    # without the cache: designed again, nothing written
    del SD.STAIR_TABLE[SD._key("c-small", 0.10, 0.362)]
    design_cache.ensure_stairs(m, [0.10], 0.362, cache=False, designer=design)
    assert len(calls) == 3 and len(list((tmp_path / "cache" / "stair-designs").glob("*.json"))) == 2


def test_a_refused_design_is_refused_with_its_words_and_exits_2(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("BIPEDLAB_CACHE", str(tmp_path / "cache"))
    m = models.from_mapping({"name": "r-small", "base": "tzafestas-small", "torso": {"mass": 18.0}})
    calls = []
    with pytest.raises(design_cache.DesignRefused, match="stalls 40.0 % of the way"):
        design_cache.ensure_stairs(m, [0.10, 0.11], 0.362, designer=counting_designer(calls, refuse=0.11))
    assert SD._key("r-small", 0.10, 0.362) in SD.STAIR_TABLE  # the row found is kept
    # the command line: exit 2, the design's words on stderr (the designer the walk calls, counted)
    from bipedlab.gaits import stair_homotopy

    monkeypatch.setattr(stair_homotopy, "design_stairs", counting_designer(calls, refuse=0.12))
    p = write(tmp_path, 'name = "r2-small"\nbase = "tzafestas-small"\n[torso]\nmass = 18.0\n')
    code = main(["walk", "--model", str(p), "--terrain", "stairs", "--stair-height", "0.12", "--steps", "2",
                 "--no-animation", "--out", str(tmp_path / "w")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and "stalls 40.0 % of the way" in err and "no stair design for r2-small" in err
    assert calls[-1][:2] == ("r2-small", (0.12,)) and not (tmp_path / "w" / "summary.json").exists()
    n = len(calls)  # again: the refusal is read from the cache; with --no-design-cache designed anew
    assert main(["walk", "--model", str(p), "--terrain", "stairs", "--stair-height", "0.12", "--steps", "2",
                 "--no-animation", "--out", str(tmp_path / "w")]) == 2  # fmt: skip
    assert len(calls) == n and "a cached refusal" in capsys.readouterr().err
    assert main(["walk", "--model", str(p), "--terrain", "stairs", "--stair-height", "0.12", "--steps", "2",
                 "--no-animation", "--no-design-cache", "--out", str(tmp_path / "w")]) == 2  # fmt: skip
    assert len(calls) == n + 1 and "stalls 40.0 %" in capsys.readouterr().err


def test_an_unreadable_cache_file_is_designed_again(tmp_path, monkeypatch):
    monkeypatch.setenv("BIPEDLAB_CACHE", str(tmp_path))
    m = models.from_mapping({"name": "u-small", "base": "tzafestas-small", "torso": {"mass": 15.5}})
    calls, lines = [], []
    design_cache.ensure_stairs(m, [0.10], 0.362, designer=counting_designer(calls))
    (path,) = (tmp_path / "stair-designs").glob("*.json")
    path.write_text('{"format": 1, "designs": [', encoding="utf-8")  # half a file
    del SD.STAIR_TABLE[SD._key("u-small", 0.10, 0.362)]
    design_cache.ensure_stairs(m, [0.10], 0.362, designer=counting_designer(calls), log=lines.append)
    assert len(calls) == 2 and "unreadable" in lines[0] and json.loads(path.read_text())["designs"]


def test_the_cache_is_not_inside_the_package(monkeypatch):
    import bipedlab

    monkeypatch.delenv("BIPEDLAB_CACHE", raising=False)
    pkg = design_cache.Path(bipedlab.__file__).resolve().parent
    d = design_cache.cache_dir().resolve()
    assert pkg not in d.parents and d != pkg and d.name == "bipedlab"


# -- slow: the real design and walk from the command line ---------------------------------------------
@pytest.mark.slow
def test_cli_designs_stairs_for_a_heavier_torso_file_model_and_walks_them(tmp_path, monkeypatch, capsys):
    """examples/models/heavy-torso-small.toml (a 5 % heavier torso than tzafestas-small's) at 0.10 m: designed
    (no cache yet), registered, walked 10 stairs from the command line (exit 0); the walk checked on its
    trajectory; a second walk reads the cached row instead of designing it (the designer's calls counted)."""
    from bipedlab.gaits import stair_homotopy
    from stair_checks import assert_clean_flight, scenario_walk

    monkeypatch.setenv("BIPEDLAB_CACHE", str(tmp_path / "cache"))
    calls = []
    real = stair_homotopy.design_stairs

    def counted(*a, **k):
        calls.append(a[1])
        return real(*a, **k)

    monkeypatch.setattr(stair_homotopy, "design_stairs", counted)
    p = EXAMPLES / "heavy-torso-small.toml"  # the guide's example file: torso 5 % heavier
    out = tmp_path / "walk"
    argv = ["walk", "--model", str(p), "--terrain", "stairs", "--stair-height", "0.10", "--steps", "10",
            "--stair-count", "12", "--no-animation", "--quiet", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    assert calls == [[0.10]]
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "completed_steps" and s["steps"] == 10 and s["gait"] == "tzafestas-stairs"
    m = models.get("heavy-torso-small")
    r = scenario_walk("heavy-torso-small", 0.10, steps=10)  # the command line's scenario, events recorded
    npz = np.load(out / "result.npz")
    assert np.allclose(npz["theta"], r.theta, atol=1e-12)  # it is the walk the command line made
    assert_clean_flight(r, 0.10, 10, 0.362, m, 0.66)
    # again, as a new process would: the row is read from the cache, not designed
    del SD.STAIR_TABLE[SD._key("heavy-torso-small", 0.10, 0.362)]
    assert main(argv) == 0
    assert calls == [[0.10]] and "read from the cache" in capsys.readouterr().err


def test_a_staircase_reads_each_rises_row_and_the_rows_between(tmp_path, monkeypatch):
    """A listed staircase reads every whole centimetre between two successive rises of one sign (the mixed
    plans try the designs halfway between a step's rise and the one before), each row its rise's own design:
    read from the cache where that rise was designed alone before, else designed alone (and cached), the
    midpoints of rows 1 cm apart walked; where a rise is refused alone, the set is designed together (D86's
    second route may reach it from another row of the set)."""
    assert design_cache.rows_for((0.05, 0.08, 0.10, -0.04, -0.02)) == (-0.04, -0.03, -0.02, 0.05, 0.06, 0.07,
                                                                       0.08, 0.09, 0.10)  # fmt: skip
    assert design_cache.rows_for((0.06, -0.03, 0.06)) == (-0.03, 0.06)  # no row between signs
    monkeypatch.setenv("BIPEDLAB_CACHE", str(tmp_path))
    m = models.from_mapping({"name": "j-small", "base": "tzafestas-small"})  # the catalogue's numbers
    calls = []
    for r in (0.10, 0.08):
        design_cache.ensure_stairs(m, [r], 0.362, designer=counting_designer(calls))
    for r in (0.10, 0.08):
        del SD.STAIR_TABLE[SD._key("j-small", r, 0.362)]
    notes = []
    got = design_cache.ensure_stairs(m, [0.08, 0.10], 0.362, notice=notes.append,
                                     designer=counting_designer(calls))  # fmt: skip
    assert [c[1] for c in calls] == [(0.10,), (0.08,), (0.09,)]  # only the row between designed, alone
    assert "designed: 3 of 3 rows" in notes[-1] and [d.rise for d in got.designs] == [0.08, 0.09, 0.10]
    assert SD.STAIR_TABLE[SD._key("j-small", 0.09, 0.362)][0] == small_row(0.09)[0]
    for r in (0.08, 0.09, 0.10):
        del SD.STAIR_TABLE[SD._key("j-small", r, 0.362)]
    design_cache.ensure_stairs(m, [0.10, 0.08], 0.362, notice=notes.append, designer=counting_designer(calls))
    assert len(calls) == 3 and "read from the cache: 3 of 3 rows" in notes[-1]  # the set's own file
    with pytest.raises(design_cache.DesignRefused, match="stalls 40.0 %"):
        design_cache.ensure_stairs(m, [0.06, 0.07], 0.362, designer=counting_designer(calls, refuse=0.06))
    assert [c[1] for c in calls[3:]] == [(0.06,), (0.06, 0.07)]  # refused alone: the set designed together
