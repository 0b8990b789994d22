"""The engine of a perturbed plant, built from its structure kept: bitwise the one-pass build.

``layout.build`` derives what depends on a model's structure once (``layout._Structure``) and
fills in the parameters per model; :func:`reference_build` below is the one-pass derivation it
replaced, kept verbatim as the reference. Every array of every layout must be bitwise equal
for the catalogue's models and random perturbations of them (masses, inertias, lengths, COM
distances), in both stances; so must what the engine derives from them.
"""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import models
from bipedlab.dynamics import layout
from bipedlab.dynamics.engine import Engine
from bipedlab.dynamics.layout import Layout
from bipedlab.models.uncertainty import PATTERNS, perturb

FIELDS = ("frames", "A", "com_rows", "masses", "inertias", "lengths", "M", "mu", "E", "R", "packed")


def reference_build(model, stance: int) -> Layout:
    """The one-pass derivation of layout.build before the structure was kept (verbatim)."""
    links = model.links(stance)
    n = len(links)
    nseg = len(model.legs[0])
    torso = nseg
    frames = np.ones((n, 2), dtype=np.int64)
    frames[torso + 1 :] = model.swing_frame

    names, rows, com_rows = [], [], np.zeros(n, dtype=np.int64)

    def add(name, row):
        names.append(name)
        rows.append(np.array(row, dtype=np.float64))
        return len(rows) - 1

    # Stance leg, from the foot up: joints at cumulative lengths, COM d_k along link k.
    zero = np.zeros(n)
    add("stance_foot", zero)
    joint = zero.copy()
    stance_joint_names = ["stance_knee"] if nseg == 2 else [f"stance_joint{k}" for k in range(1, nseg)]
    for k in range(nseg):
        com = joint.copy()
        com[k] = links[k].com
        com_rows[k] = add(f"com_{k}", com)
        joint = joint.copy()
        joint[k] = links[k].length
        add("hip" if k == nseg - 1 else stance_joint_names[k], joint)
    hip = joint
    com = hip.copy()
    com[torso] = links[torso].com
    com_rows[torso] = add(f"com_{torso}", com)
    top = hip.copy()
    top[torso] = links[torso].length
    add("torso_top", top)
    # Swing leg, from the hip down: the COM is (length - com) from the upper joint.
    joint = hip
    swing_joint_names = ["swing_knee"] if nseg == 2 else [f"swing_joint{k}" for k in range(1, nseg)]
    for k in range(torso + 1, n):
        seg = links[k]
        com = joint.copy()
        com[k] = seg.length - seg.com
        com_rows[k] = add(f"com_{k}", com)
        joint = joint.copy()
        joint[k] = seg.length
        add("swing_foot" if k == n - 1 else swing_joint_names[k - torso - 1], joint)

    masses = np.array([s.mass for s in links])
    inertias = np.array([s.inertia for s in links])
    lengths = np.array([s.length for s in links])
    A_com_links = np.array([rows[i] for i in com_rows])
    mu = masses @ A_com_links
    add("com", mu / masses.sum())
    A = np.array(rows)
    M = (A_com_links.T * masses) @ A_com_links + np.diag(inertias)

    R, E = layout._joint_maps(model, frames)
    o = layout.offsets(n, E.shape[1])
    packed = np.zeros(o["size"])
    packed[:layout.HEADER] = (n, model.gravity, masses.sum(), E.shape[1])
    packed[o["sx"] : o["sx"] + n] = frames[:, 0]
    packed[o["sy"] : o["sy"] + n] = frames[:, 1]
    packed[o["M"] : o["M"] + n * n] = M.ravel()
    packed[o["mu"] : o["mu"] + n] = mu
    packed[o["foot"] : o["foot"] + n] = A[names.index("swing_foot")]
    packed[o["hip"] : o["hip"] + n] = A[names.index("hip")]
    packed[o["E"] : o["R"]] = E.ravel()
    packed[o["R"] : o["mon"]] = R.ravel()
    watched = [
        i
        for i, nm in enumerate(names)
        if nm not in ("stance_foot", "swing_foot") and not nm.startswith("com")
    ]
    packed[o["mon"]] = len(watched)
    for k, i in enumerate(watched[:layout.MAX_MONITORED]):
        packed[o["mon"] + 1 + k * n : o["mon"] + 1 + (k + 1) * n] = A[i]
    for arr in (frames, A, com_rows, masses, inertias, lengths, M, mu, E, R, packed):
        arr.setflags(write=False)
    return Layout(n, frames, tuple(names), A, com_rows, masses, inertias, lengths, M, mu, E, R, packed)



def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Bitwise equal: dtype, shape and bytes (NaN-safe, -0.0 distinct)."""
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def assert_bitwise(new: Layout, ref: Layout) -> None:
    assert new.n == ref.n
    assert new.point_names == ref.point_names
    for f in FIELDS:
        a, b = getattr(new, f), getattr(ref, f)
        assert _same(a, b), f"{f}: {a!r} != {b!r}"
        assert not a.flags.writeable, f"{f} is writeable"


def _random_plants(name: str, count: int, seed: int):
    """Perturbations of every parameter kind, including lengths and COM distances."""
    rng = np.random.default_rng(seed)
    base = models.get(name)
    yield base
    for k in range(count):
        levels = rng.uniform(0.0, 2.0, size=4)
        pattern = PATTERNS[k % len(PATTERNS)]
        yield perturb(base, *levels, pattern=pattern, seed=int(rng.integers(2**31)))
    # independent factors per segment and parameter, through BipedModel.perturbed
    segs = {f"leg{i}.{s.name}" for i, leg in enumerate(base.legs) for s in leg} | {"torso"}
    for _ in range(count):
        kw = {w: {s: float(rng.uniform(0.3, 3.0)) for s in segs} for w in ("mass", "inertia", "length")}
        kw["com"] = {s: kw["length"][s] * float(rng.uniform(0.0, 1.0)) for s in segs}  # on the link
        yield base.perturbed(**kw)


@pytest.mark.parametrize("name", models.names())
def test_build_is_bitwise_the_one_pass_derivation(name):
    for plant in _random_plants(name, 40, seed=models.names().index(name)):
        for stance in (0, 1):
            assert_bitwise(layout.build(plant, stance), reference_build(plant, stance))


@pytest.mark.parametrize("name", models.names())
def test_perturbed_engine_is_bitwise_a_fresh_derivation(name):
    """A perturbed plant's engine (its structure kept from the nominal's) holds what a
    derivation from scratch gives, and computes the same dynamics bit for bit."""
    rng = np.random.default_rng(5)
    assert models.get(name).engine.layouts  # the structure is kept from here on
    for plant in _random_plants(name, 8, seed=11):
        eng = Engine(plant)
        for stance in (0, 1):
            assert_bitwise(eng.layout(stance), reference_build(plant, stance))
        np.testing.assert_array_equal(eng._S, np.linalg.inv(reference_build(plant, 0).R))
        th, dth = rng.normal(size=(2, eng.n)) * 0.3
        tau = rng.normal(size=eng.n_inputs)
        ref = {"packed": [reference_build(plant, s).packed for s in (0, 1)]}
        for stance in (0, 1):
            D = np.empty((eng.n, eng.n))
            eng.K.mass_matrix_into(ref["packed"][stance], np.sin(th), np.cos(th), D)
            assert _same(eng.mass_matrix(th, stance), D)
            out = np.empty(eng.n)
            eng.K.forward_dynamics_into(
                ref["packed"][stance], th, dth, tau, out, np.empty(eng.n), np.empty(eng.n), D
            )
            assert _same(eng.forward_dynamics(th, dth, tau, stance), out)


def test_structures_are_shared_and_read_only():
    base = models.get("tzafestas-small")
    plant = perturb(base, 0.3, pattern="random", seed=3)
    a, b = base.engine.layout(1), Engine(plant).layout(1)
    assert a.R is b.R and a.E is b.E and a.frames is b.frames  # one structure
    assert not np.shares_memory(a.packed, b.packed) and not np.shares_memory(a.A, b.A)
    with pytest.raises(ValueError):
        b.packed[0] = 1.0


def test_a_bad_structure_is_still_refused_every_time():
    m = models.get("tzafestas-small")
    j = list(m.joints)
    j[1] = type(j[1])(j[1].name, j[0].inner, j[0].outer, j[0].sign, j[1].actuated)  # a duplicate
    import dataclasses

    bad = dataclasses.replace(m, name="bad", joints=tuple(j))
    for _ in range(2):
        with pytest.raises(ValueError, match="independent coordinates"):
            layout.build(bad, 0)
    with pytest.raises(ValueError, match="stance"):
        layout.build(m, 2)
