"""From a model description to the coefficient arrays the compiled kernels read.

Derivation (written once here; see ``docs/derivations.md`` for the long form)
------------------------------------------------------------------------------
In absolute link angles every point of a planar tree rooted at the stance foot is a linear
combination of the link unit vectors::

    p_P = sum_j A[P, j] u_j(theta_j),      u_j = (sx_j sin theta_j, sy_j cos theta_j)

with constant, non-negative coefficients A (lengths and COM distances). With
``u_j' = du_j/dtheta_j = (sx_j cos theta_j, -sy_j sin theta_j)`` one finds

    u_i' . u_j' = px_ij cos(theta_i - r_ij theta_j),  px = sx_i sx_j, py = sy_i sy_j, r = px py

so the kinetic energy gives the inertia matrix of Tzafestas eq. (7) for any such tree::

    D_ij = M_ij px_ij cos(theta_i - r_ij theta_j),   M = sum_k m_k A_k A_k^T + diag(I)

The Christoffel symbols vanish except Gamma_ijj = dD_ij/dtheta_j, which gives eq. (8)::

    h_i = sum_j M_ij py_ij sin(theta_i - r_ij theta_j) dtheta_j^2

and the potential energy V = g sum_k m_k y_k gives eq. (9)::

    G_j = -g mu_j sy_j sin theta_j,      mu_j = sum_k m_k A[k, j]

The packed array
----------------
The kernels take one flat float64 array so that a call from Python unboxes a single argument.
Offsets are computed by :func:`offsets`; the layout is::

    [n, g, m_total, n_inputs, sx(n), sy(n), M(n*n), mu(n), A_swing_foot(n), A_hip(n), E(n*n_in),
     R(n*n), n_watched, watched-point rows (MAX_MONITORED * n)]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validation as check

HEADER = 4
#: Non-foot points watched for ground contact by the simulator (knees, hip, torso top).
MAX_MONITORED = 6


def offsets(n: int, n_in: int) -> dict:
    """Offsets of each block in the packed array for ``n`` links and ``n_in`` inputs."""
    o = {"sx": HEADER}
    o["sy"] = o["sx"] + n
    o["M"] = o["sy"] + n
    o["mu"] = o["M"] + n * n
    o["foot"] = o["mu"] + n
    o["hip"] = o["foot"] + n
    o["E"] = o["hip"] + n
    o["R"] = o["E"] + n * n_in
    o["mon"] = o["R"] + n * n
    o["size"] = o["mon"] + 1 + MAX_MONITORED * n
    return o


@dataclass(frozen=True)
class Layout:
    """Coefficients of one model with one physical leg in support.

    Attributes
    ----------
    n : int
        Number of links.
    frames : ndarray, shape (n, 2)
        ``(sx, sy)`` per link.
    point_names : tuple of str
        Names of the rows of ``A`` (joints, feet, link COMs, ``"com"`` for the total COM).
    A : ndarray, shape (n_points, n)
        Position coefficients, ``p = A @ u`` relative to the stance foot.
    com_rows : ndarray of int
        Row of ``A`` holding each link's COM.
    masses, inertias : ndarray, shape (n,)
    M : ndarray, shape (n, n)
        Constant inertia coefficients.
    mu : ndarray, shape (n,)
        First mass moments (Tzafestas p_i6 = p_i7 of eq. (15)).
    E : ndarray, shape (n, n_in)
        Input matrix, T_theta = E tau.
    R : ndarray, shape (n, n)
        Relative coordinates ``q = R theta`` (ground joint first; Tzafestas eq. (A7)).
    packed : ndarray
        The flat array read by the kernels.
    """

    n: int
    frames: np.ndarray
    point_names: tuple
    A: np.ndarray
    com_rows: np.ndarray
    masses: np.ndarray
    inertias: np.ndarray
    lengths: np.ndarray
    M: np.ndarray
    mu: np.ndarray
    E: np.ndarray
    R: np.ndarray
    packed: np.ndarray

    def row(self, name: str) -> np.ndarray:
        return self.A[self.point_names.index(name)]


def build(model, stance: int) -> Layout:
    """Derive the coefficient arrays of ``model`` with physical leg ``stance`` in support.

    The derivation is split in two (:class:`_Structure`): what depends only on the model's
    structure (the number of segments per leg, the swing frame, the joints; the points, which
    entry of ``A`` holds which length or COM distance, the joint maps R and E, the packed
    array's fixed entries) is derived once per structure and kept; the parameters (masses,
    inertias, lengths, COM distances, gravity) are filled in per call. A sweep's perturbed
    plants share their nominal model's structure, so each of their engines costs only the
    fill (~0.35 -> ~0.05 ms for the two stances). The arrays are bitwise those of the
    one-pass derivation this replaced (the same values, the same numpy expressions for the
    products; tests/test_layout_structure.py keeps that derivation as its reference).
    """
    return _structure(model, check.stance(stance)).fill(model)


#: Structures already derived, by (segments per leg, swing frame, joints, stance). A handful
#: per process (one per catalogue model family); never evicted.
_STRUCTURES: dict = {}


def _structure(model, stance: int) -> _Structure:
    key = (len(model.legs[0]), model.swing_frame, model.joints, stance)
    s = _STRUCTURES.get(key)
    if s is None:
        s = _STRUCTURES[key] = _Structure.derive(model, stance)
    return s


#: What an entry of ``A`` holds, as an index block into ``concat(com, length, length - com)``.
_COM, _LENGTH, _LOWER_COM = 0, 1, 2


@dataclass(frozen=True)
class _Structure:
    """What :func:`build` derives from a model's structure alone (see :func:`build`).

    Attributes
    ----------
    n, n_in : int
    stance : int
    frames, point_names, com_rows, E, R
        As :class:`Layout` (shared, read-only, by every layout of the structure).
    a_rows, a_cols, a_src : ndarray of int
        ``A[a_rows, a_cols] = concat(com, length, length - com)[a_src]`` over the links in
        the stance labelling; every other entry of ``A`` is zero except the ``"com"`` row
        (the last), ``mu / m_total``.
    foot_row, hip_row : int
        Rows of ``A`` packed as the swing foot and the hip.
    watched : ndarray of int
        Rows of ``A`` packed as the watched points (at most ``MAX_MONITORED``).
    offsets : dict
    packed : ndarray
        The packed array with its structural entries (n, n_in, frames, E, R, the number of
        watched points) and zeros elsewhere: copied and filled per model.
    """

    n: int
    n_in: int
    stance: int
    frames: np.ndarray
    point_names: tuple
    com_rows: np.ndarray
    E: np.ndarray
    R: np.ndarray
    a_rows: np.ndarray
    a_cols: np.ndarray
    a_src: np.ndarray
    foot_row: int
    hip_row: int
    watched: np.ndarray
    offsets: dict
    packed: np.ndarray

    @classmethod
    def derive(cls, model, stance: int) -> _Structure:
        """The points of ``model``'s tree and what each coefficient holds (symbolically)."""
        n = model.n_links
        nseg = len(model.legs[0])
        torso = nseg
        frames = np.ones((n, 2), dtype=np.int64)
        frames[torso + 1 :] = model.swing_frame

        # A row as {link: what it holds} (_COM, _LENGTH, _LOWER_COM of that link).
        names, rows, com_rows = [], [], np.zeros(n, dtype=np.int64)

        def add(name, row):
            names.append(name)
            rows.append(dict(row))
            return len(rows) - 1

        # Stance leg, from the foot up: joints at cumulative lengths, COM d_k along link k.
        add("stance_foot", {})
        joint: dict = {}
        stance_joint_names = ["stance_knee"] if nseg == 2 else [f"stance_joint{k}" for k in range(1, nseg)]
        for k in range(nseg):
            com_rows[k] = add(f"com_{k}", {**joint, k: _COM})
            joint = {**joint, k: _LENGTH}
            add("hip" if k == nseg - 1 else stance_joint_names[k], joint)
        hip = joint
        com_rows[torso] = add(f"com_{torso}", {**hip, torso: _COM})
        add("torso_top", {**hip, torso: _LENGTH})
        # Swing leg, from the hip down: the COM is (length - com) from the upper joint.
        joint = hip
        swing_joint_names = ["swing_knee"] if nseg == 2 else [f"swing_joint{k}" for k in range(1, nseg)]
        for k in range(torso + 1, n):
            com_rows[k] = add(f"com_{k}", {**joint, k: _LOWER_COM})
            joint = {**joint, k: _LENGTH}
            add("swing_foot" if k == n - 1 else swing_joint_names[k - torso - 1], joint)
        names.append("com")  # mu / m_total, filled per model

        entries = [(r, c, what * n + c) for r, row in enumerate(rows) for c, what in row.items()]
        a_rows, a_cols, a_src = (np.array(v, dtype=np.int64) for v in zip(*entries, strict=True))
        R, E = _joint_maps(model, frames)
        o = offsets(n, E.shape[1])
        packed = np.zeros(o["size"])
        packed[0], packed[3] = n, E.shape[1]
        packed[o["sx"] : o["sx"] + n] = frames[:, 0]
        packed[o["sy"] : o["sy"] + n] = frames[:, 1]
        packed[o["E"] : o["R"]] = E.ravel()
        packed[o["R"] : o["mon"]] = R.ravel()
        watched = [
            i
            for i, nm in enumerate(names)
            if nm not in ("stance_foot", "swing_foot") and not nm.startswith("com")
        ]
        packed[o["mon"]] = len(watched)
        for arr in (frames, com_rows, E, R, packed):
            arr.setflags(write=False)
        return cls(
            n, E.shape[1], stance, frames, tuple(names), com_rows, E, R, a_rows, a_cols, a_src,
            names.index("swing_foot"), names.index("hip"),
            np.array(watched[:MAX_MONITORED], dtype=np.int64), o, packed,
        )  # fmt: skip

    def fill(self, model) -> Layout:
        """The :class:`Layout` of ``model`` (of this structure): its parameters filled in."""
        n, o = self.n, self.offsets
        links = model.links(self.stance)
        masses = np.array([s.mass for s in links])
        inertias = np.array([s.inertia for s in links])
        lengths = np.array([s.length for s in links])
        coms = np.array([s.com for s in links])
        # The same float64 values as the one-pass derivation's rows (length - com rounded
        # once, as Python's float subtraction rounds it).
        values = np.concatenate([coms, lengths, lengths - coms])
        A = np.zeros((len(self.point_names), n))
        A[self.a_rows, self.a_cols] = values[self.a_src]
        # The products exactly as the one-pass derivation wrote them (a C-contiguous (n, n)
        # block of the COM rows; the transposed product then BLAS): the same bits.
        A_com_links = A[self.com_rows]
        mu = masses @ A_com_links
        m_total = masses.sum()
        A[-1] = mu / m_total
        M = (A_com_links.T * masses) @ A_com_links + np.diag(inertias)

        packed = self.packed.copy()
        packed[1], packed[2] = model.gravity, m_total
        packed[o["M"] : o["M"] + n * n] = M.ravel()
        packed[o["mu"] : o["mu"] + n] = mu
        packed[o["foot"] : o["foot"] + n] = A[self.foot_row]
        packed[o["hip"] : o["hip"] + n] = A[self.hip_row]
        packed[o["mon"] + 1 : o["mon"] + 1 + self.watched.size * n] = A[self.watched].ravel()
        for arr in (A, masses, inertias, lengths, M, mu, packed):
            arr.setflags(write=False)
        return Layout(
            n, self.frames, self.point_names, A, self.com_rows, masses, inertias, lengths, M, mu,
            self.E, self.R, packed,
        )  # fmt: skip


def _joint_maps(model, frames):
    """Relative coordinates q = R theta and the input matrix E = (dq_act/dtheta)^T.

    A joint's relative angle is ``sign * (psi_inner - psi_outer)`` up to a multiple of pi,
    chosen so that a straight joint reads zero (a swing thigh hanging below an upright torso
    has psi differing by pi): the map is then linear, q = R theta, as Tzafestas eq. (A7).
    The ground joint reads ``sign * psi_outer`` (Tzafestas q0 = theta1). The generalized
    forces are T_theta_i = sum_j tau_j dq_j/dtheta_i (eq. (10)), i.e. E = R[actuated]^T.
    """
    n = len(frames)
    slope = frames[:, 0] * frames[:, 1]  # dpsi/dtheta for u = (sx sin, sy cos)
    R = np.zeros((n, n))
    for j, joint in enumerate(model.joints):
        if joint.inner is None:
            R[j, joint.outer] = joint.sign * slope[joint.outer]
        else:
            R[j, joint.inner] += joint.sign * slope[joint.inner]
            R[j, joint.outer] -= joint.sign * slope[joint.outer]
    if abs(np.linalg.det(R)) < 0.5:
        raise ValueError(f"model {model.name!r}: the joints do not define independent coordinates")
    act = [j for j, joint in enumerate(model.joints) if joint.actuated]
    E = np.ascontiguousarray(R[act].T)
    return R, E
