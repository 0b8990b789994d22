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
    """Derive the coefficient arrays of ``model`` with physical leg ``stance`` in support."""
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

    R, E = _joint_maps(model, frames)
    o = offsets(n, E.shape[1])
    packed = np.zeros(o["size"])
    packed[:HEADER] = (n, model.gravity, masses.sum(), E.shape[1])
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
    for k, i in enumerate(watched[:MAX_MONITORED]):
        packed[o["mon"] + 1 + k * n : o["mon"] + 1 + (k + 1) * n] = A[i]
    for arr in (frames, A, com_rows, masses, inertias, lengths, M, mu, E, R, packed):
        arr.setflags(write=False)
    return Layout(n, frames, tuple(names), A, com_rows, masses, inertias, lengths, M, mu, E, R, packed)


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
