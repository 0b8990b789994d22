"""Benchmark W1 of "The hybrid walking simulator": a closed loop timed in bipedlab, MuJoCo and Pinocchio.

Run from the repository root::

    python benchmarks/walk.py              # full run: 4 s simulated per run, 9 repeats
    python benchmarks/walk.py --quick      # smoke test: 1 s runs, 3 repeats (numbers indicative only)
    python benchmarks/walk.py --json results.json

What W1 is
----------
W1 is ``tzafestas-small`` walking under computed-torque control (lambda = 150, so K_D = 2 lambda
and K_P = lambda^2, Tzafestas eq. (26)), sampled every 2 ms (zero-order hold) and integrated
by classical RK4 in 0.5 ms substeps. The Tzafestas gait does not exist yet, so until it does
W1 is this documented **stand-in**: a 4 s single-support tracking loop of the same model with
the same controller, period and integrator. The stance foot is pinned to the origin, the four
actuated relative joints (q = R theta, q0 = theta1 the unactuated contact angle) track

    q_d(t) = q(0) + 0.1 sin(2 pi t / 0.8)   (rad, every actuated joint),

and q0's acceleration is chosen so that its generalized torque is zero (Tzafestas eq.
(60a)-(60b)). There is no ground contact, no support exchange and no fall detection: the
robot tips over (and keeps rotating about) its point foot during the 4 s, identically in the
three engines, since none of them models a ground collision. The reference is a quintic
Hermite ``PiecewisePolynomial`` with 10 ms knots sampled exactly from the sinusoid (it
reproduces it to ~1e-12); the same table drives all three loops.

How each loop is built
----------------------
1. **bipedlab**: ``simulate(model, ComputedTorque(model, ref, bandwidth=150), exchange=None,
   control_period=0.002, substep=0.0005, contact="record", ...)``: the whole loop (control
   law, RK4, logging, contact monitors) runs in compiled code. The timed call is the public
   ``simulate`` (input validation and building the ``Result`` included).
2. **MuJoCo**: an MJCF written here from ``model.links(0)``: the robot in the x-z plane (z
   up, gravity -z), hinges about +y, a hinge fixing the stance foot to the world at the
   origin, bodies stance shank -> stance thigh -> {torso, swing thigh -> swing shank}, each
   with its mass, COM and diaginertia (I, I, I), geoms that never collide, no damping or
   armature, ``integrator="RK4"``, ``timestep=0.0005``. The stance links and the torso point
   along the body's +z, the swing links along its -z; the body angles are phi = +theta
   (stance links, torso) and phi = -theta (swing links), and qpos = T theta with T the
   constant parent-relative difference of the phi (the hinge sign is probed numerically, and
   the joint and COM positions, mass matrix and bias are checked against bipedlab). The
   controller is numpy code run every 2 ms from Python: ``mj_forward`` (cheaper from Python
   than ``mj_fwdPosition`` + ``mj_fwdVelocity``), then ``mj_fullM`` and ``qfrc_bias`` at
   the current state (the controller's model is the plant, as in bipedlab), the
   computed-torque law written directly in MuJoCo coordinates (below), and the generalized
   force ``qfrc_applied = T^-T E tau`` held while one ``mj_step(m, d, 4)`` call takes the
   four RK4 substeps (MuJoCo's RK4 holds qfrc_applied over a step, so this is the same ODE).
3. **Pinocchio**: a revolute-Z chain in the XY plane (gravity -y), each body's +y along its
   link, joint angles q_pin = T theta + q_off (the construction of ``tests/oracle.py``,
   written again here). Plant: classical RK4 at 0.5 ms written in numpy around ``pin.aba``;
   controller every 2 ms with ``pin.crba`` and ``pin.nonLinearEffects``, the same law.

The computed-torque law of the two Python loops is written directly in the engine's own
coordinates x = T theta + x0 (bipedlab's ``_laws.computed_torque``, only rewritten, in
numpy; M and b are the engine's mass matrix and bias in x): q = R T^-1 (x - x0); u_j = ddq_dj
- 2 lambda (dq_j - dq_dj) - lambda^2 (q_j - q_dj) for j = 1..4; with W = T R^-1 (so x_ddot =
W q_ddot), q_ddot = (qdd0, u) with qdd0 = -W0^T (M W_r u + b) / (W0^T M W0) (that is S0^T
T_theta = 0, eq. (60a)); f = M W q_ddot + b; tau = W_r^T f (= S_r^T T_theta); the plant
receives T^-T E tau. Both loops evaluate the reference with bipedlab's compiled evaluator on
the pre-packed table (``reference_eval``), which returns exactly what ``ref(t)`` returns
(checked) without repacking the whole table at every call as ``ref(t)`` does (~13 us a call).

Before anything is timed: MuJoCo's and Pinocchio's joint and COM positions (1e-12 m), mass
matrices and biases (1e-9 relative) are compared with bipedlab's at 20 random states
(asserted); the three closed loops are run once and their theta compared on [0, 0.5] s
(asserted to 1e-7 rad; tau at 0.5 s and theta at the end are printed); every timed run is
checked to reproduce the checked trajectory bit for bit.

How to read the output
----------------------
Every run is timed with ``time.perf_counter`` around one whole closed-loop run (garbage
collector off, one thread: the thread variables of numba, OpenMP, OpenBLAS and MKL are set
to 1 before anything is imported), after warm-up (bipedlab's JIT compile or cache load, then
the equivalence runs of all three). Rounds are interleaved (each round times every row once)
so that a slow phase of a shared machine hits all rows alike.
``median`` is the median wall time per run over the repeats (min and max beside it; a ``!``
marks a spread (max - min) / median above 20 %). ``real time`` is simulated seconds per wall
second. ``bipedlab speed-up`` is t_loop / t_bipedlab: how many times faster bipedlab runs the
same closed loop. Targets: bipedlab >= 1000x real time, >= 30x the MuJoCo loop, >= 60x the
Pinocchio loop. The "plant only" rows are information, not targets: the peers' loops with
the controller replaced by replaying the torques the closed loop computed (the same
trajectory), i.e. what their physics alone costs from Python. The line under the table gives
bipedlab's fixed cost per ``simulate`` call (a one-sample run) and its cost per right-hand-side
evaluation (4 per RK4 substep, 8000 per simulated second) once that is subtracted. The
equivalence block prints max |delta| between the three trajectories (integrators and laws
are the same, so only rounding separates them); the end-of-run column shows how far the
tumbling robot has amplified that rounding. The tracking error printed for bipedlab is
dominated by the start, where the robot is at rest but dq_d(0) = 0.1 * 2 pi / 0.8 rad/s.
"""

from __future__ import annotations

import os

# One thread everywhere, before numba, numpy, mujoco or pinocchio is imported.
os.environ["NUMBA_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"
os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"

import argparse
import gc
import json
import platform
import statistics
import sys
import time

import mujoco
import numba
import numpy as np
import pinocchio as pin

from _common import cpu_name, pinocchio_chain
from bipedlab import models, simulate
from bipedlab.control import ComputedTorque
from bipedlab.gaits import PiecewisePolynomial
from bipedlab.gaits.reference import StepReference, reference_eval

MODEL = "tzafestas-small"
LAMBDA = 150.0
KP, KD = LAMBDA**2, 2.0 * LAMBDA
DT = 0.002  # control period, s
H = 0.0005  # RK4 substep, s
SUB = round(DT / H)  # substeps per control period
AMPLITUDE = 0.1  # rad
PERIOD = 0.8  # s
KNOT = 0.01  # reference knot spacing, s
THETA0 = np.array([0.05, 0.05, 0.0, 0.3, -0.2])  # Tzafestas absolute angles theta1..theta5
T_CHECK = 0.5  # s, where the trajectories are compared
CHECK_TOL = 1e-7  # rad, on theta at T_CHECK
MODEL_TOL = 1e-9  # relative, on D and h + G
TARGET_RTF = 1000.0
TARGET_VS_MUJOCO = 30.0
TARGET_VS_PINOCCHIO = 60.0
NOISY = 0.2
ENGINES = ("bipedlab", "mujoco", "pinocchio")
PLANTS = ("mujoco_plant", "pinocchio_plant")
MJ_BODIES = ("stance_shank", "stance_thigh", "torso", "swing_thigh", "swing_shank")
LABELS = {
    "bipedlab": "bipedlab simulate()",
    "mujoco": "MuJoCo loop",
    "pinocchio": "Pinocchio loop",
    "mujoco_plant": "MuJoCo plant only",
    "pinocchio_plant": "Pinocchio plant only",
}


def require(ok, what="check failed") -> None:
    """An assertion that ``python -O`` does not remove: a wrong result must never be timed."""
    if not ok:
        raise AssertionError(what)


def rel_err(a, b) -> float:
    """max |a - b| / max |b| (b's largest entry sets the scale)."""
    return float(np.max(np.abs(a - b)) / max(1e-300, np.max(np.abs(b))))


# -- the reference -----------------------------------------------------------------------


def make_reference(model, duration):
    """The quintic Hermite table of q_d(t) = q(0) + A sin(2 pi t / P), knots every 10 ms."""
    q0 = model._engine.to_relative(THETA0)
    w = 2.0 * np.pi / PERIOD
    knots = np.linspace(0.0, duration, round(duration / KNOT) + 1)
    ones = np.ones(model.n_inputs)
    values = q0[1:] + AMPLITUDE * np.sin(w * knots)[:, None] * ones
    rates = AMPLITUDE * w * np.cos(w * knots)[:, None] * ones
    accelerations = -AMPLITUDE * w * w * np.sin(w * knots)[:, None] * ones
    ref = PiecewisePolynomial.hermite(knots, values, rates, accelerations)
    tt = np.linspace(0.0, duration, 997)
    exact = q0[1:] + AMPLITUDE * np.sin(w * tt)[:, None] * ones
    fit = float(np.max(np.abs(np.array([ref(t)[0] for t in tt]) - exact)))
    require(fit < 1e-9, f"the Hermite table misses the sinusoid by {fit:.3g} rad")
    return ref, fit


class PackedReference:
    """``ref(t)`` without repacking: bipedlab's compiled evaluator on the packed table."""

    def __init__(self, ref):
        self.rp = StepReference((ref,)).packed()
        self.out = np.empty((3, ref.n_joints))
        for t in (0.0, 0.1234, T_CHECK, 0.7777):
            require(np.array_equal(np.array(ref(t)), self(t)), "packed reference differs from ref(t)")

    def __call__(self, t):
        o = self.out
        reference_eval(self.rp, t, 0, o[0], o[1], o[2])
        return o


# -- the computed-torque law in an engine's coordinates ------------------------------------


class NumpyComputedTorque:
    """Tzafestas eq. (22)-(26), (60a)-(60b) for an engine whose coordinates are x = T theta + x0.

    M, b are the engine's mass matrix and bias (Coriolis + gravity) in x. With q = R theta =
    A x + c and W = T R^-1 (x_ddot = W q_ddot): the tracked joints' u = ddq_d - K_D (dq - dq_d)
    - K_P (q - q_d) = K_P q_d + K_D dq_d + ddq_d - K_P (A_r x + c_r) - K_D A_r x_dot; the
    generalized force is f = M W q_ddot + b = P q_ddot + b (P = M W), and q_ddot_0 makes
    w0^T f = S0^T T_theta = 0 (eq. (60a)); tau = W_r^T f = S_r^T T_theta. The returned tau are
    bipedlab's joint torques; the engine gets the generalized force ``F @ tau`` (F = T^-T E).
    """

    def __init__(self, model, T, x0):
        R = model._engine.layouts[0].R
        S = np.linalg.inv(R)
        Tinv = np.linalg.inv(T)
        A = R @ Tinv  # q = A x + c
        c = -A @ x0
        self.A, self.c = A, c
        self.g = np.array([KP, KD, 1.0])  # g @ [q_d, dq_d, ddq_d]
        self.Gx = np.ascontiguousarray(KP * A[1:])
        self.Gv = np.ascontiguousarray(KD * A[1:])
        self.u0 = -KP * c[1:]
        self.W = np.ascontiguousarray(T @ S)  # x_ddot = W q_ddot
        self.w0 = np.ascontiguousarray(self.W[:, 0])
        self.WrT = np.ascontiguousarray(self.W[:, 1:].T)
        self.F = np.ascontiguousarray(Tinv.T @ model.input_matrix)
        self.qdd = np.empty(R.shape[0])

    def __call__(self, M, b, x, xd, ref):
        """tau at state (x, x_dot) for ``ref`` = [q_d, dq_d, ddq_d] (shape (3, n_inputs))."""
        u = self.g @ ref + self.u0 - self.Gx @ x - self.Gv @ xd
        P = M @ self.W
        r = self.w0 @ P  # r[0] = w0^T M w0 > 0
        qdd = self.qdd
        qdd[0] = -(r[1:] @ u + self.w0 @ b) / r[0]
        qdd[1:] = u
        return self.WrT @ (P @ qdd + b)


def parent_map(model):
    """Parents of the links: stance chain from the foot, torso and swing thigh on the hip."""
    n, torso = model.n_links, len(model.legs[0])
    parent = [-1] + [i - 1 for i in range(1, torso + 1)] + [torso - 1]
    return parent + [i - 1 for i in range(torso + 2, n)]


def relative_map(parent, slope, offset):
    """x_i = phi_i - phi_parent with phi = slope * theta + offset: (T, x0) of x = T theta + x0."""
    n = len(parent)
    T, x0 = np.zeros((n, n)), np.zeros(n)
    for i, p in enumerate(parent):
        T[i, i], x0[i] = slope[i], offset[i]
        if p >= 0:
            T[i, p] -= slope[p]
            x0[i] -= offset[p]
    return T, x0


def random_states(model, count, seed=0):
    rng = np.random.default_rng(seed)
    n = model.n_links
    return THETA0 + rng.uniform(-1.0, 1.0, (count, n)), rng.normal(0.0, 2.0, (count, n))


def check_points(model, theta, joints, coms, who):
    """Engine joint and COM positions (x, y) against bipedlab's at ``theta``; the max error."""
    pts = model._engine.points(theta)
    ours = np.array([pts[k] for k in ("stance_foot", "stance_knee", "hip", "hip", "swing_knee")])
    ours_com = np.array([pts[f"com_{k}"] for k in range(model.n_links)])
    err = max(np.max(np.abs(joints - ours)), np.max(np.abs(coms - ours_com)))
    require(err < 1e-12, f"{who}: positions differ from bipedlab's by {err:.3g} m")
    return float(err)


# -- MuJoCo ----------------------------------------------------------------------------------


def mjcf(model) -> str:
    """The pinned planar biped as MJCF: x-z plane, z up, hinges about +y, no contacts."""
    links = model.links(0)
    n, torso = model.n_links, len(model.legs[0])
    names = MJ_BODIES
    joints = ["ground", "stance_knee", "stance_hip", "swing_hip", "swing_knee"]
    require(n == 5 and torso == 2, "the MJCF writer knows the 5-link Tzafestas layout only")

    def body(i, pos, children, indent):
        seg = links[i]
        down = i > torso  # swing links hang along the body's -z from their proximal joint
        sgn = -1.0 if down else 1.0
        com = (seg.length - seg.com) if down else seg.com
        pad = " " * indent
        inner = "\n".join(children)
        return (
            f'{pad}<body name="{names[i]}" pos="{pos}">\n'
            f'{pad}  <joint name="{joints[i]}" type="hinge" axis="0 1 0" pos="0 0 0"/>\n'
            f'{pad}  <inertial pos="0 0 {sgn * com!r}" mass="{seg.mass!r}" '
            f'diaginertia="{seg.inertia!r} {seg.inertia!r} {seg.inertia!r}"/>\n'
            f'{pad}  <geom type="capsule" fromto="0 0 0 0 0 {sgn * seg.length!r}" size="0.02" '
            f'contype="0" conaffinity="0"/>\n'
            + (inner + "\n" if inner else "")
            + f"{pad}</body>"
        )  # fmt: skip

    L = [seg.length for seg in links]
    swing_shank = body(4, f"0 0 {-L[3]!r}", [], 10)
    swing_thigh = body(3, f"0 0 {L[1]!r}", [swing_shank], 8)
    torso_b = body(2, f"0 0 {L[1]!r}", [], 8)
    thigh = body(1, f"0 0 {L[0]!r}", [torso_b, swing_thigh], 6)
    shank = body(0, "0 0 0", [thigh], 4)
    return f"""<mujoco model="{model.name}">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{H!r}" integrator="RK4" gravity="0 0 {-model.gravity!r}">
    <flag contact="disable"/>
  </option>
  <default>
    <joint damping="0" armature="0" frictionloss="0" limited="false"/>
  </default>
  <worldbody>
{shank}
  </worldbody>
</mujoco>
"""


class MujocoBiped:
    """The MJCF model, its coordinate map qpos = T theta, checks and the closed loop."""

    def __init__(self, model):
        self.bip = model
        n, torso = model.n_links, len(model.legs[0])
        self.xml = mjcf(model)
        self.m = mujoco.MjModel.from_xml_string(self.xml)
        self.d = mujoco.MjData(self.m)
        require(self.m.nq == n and self.m.nv == n, "unexpected MuJoCo model size")
        self.bodies = [self.m.body(name).id for name in MJ_BODIES]
        # Probe the hinge convention: does a positive ground-hinge angle tilt the shank's +z
        # (and the knee) toward +x, the sense of a positive theta1?
        self.d.qpos[:] = 0.0
        self.d.qpos[0] = 0.1
        mujoco.mj_kinematics(self.m, self.d)
        self.hinge_sign = 1 if self.d.xpos[self.bodies[1]][0] > 0 else -1
        # phi_k, the body's rotation about +y: with +z along the stance links and the torso,
        # phi = hinge_sign * theta; with -z along the swing links (direction (sin theta,
        # -cos theta)), phi = -hinge_sign * theta. qpos_k = phi_k - phi_parent.
        slope = np.where(np.arange(n) <= torso, 1.0, -1.0) * self.hinge_sign
        self.T, self.x0 = relative_map(parent_map(model), slope, np.zeros(n))
        self.Tinv = np.linalg.inv(self.T)
        self.law = NumpyComputedTorque(model, self.T, self.x0)
        self.M = np.zeros((n, n))

    def theta(self, qpos):
        return (np.asarray(qpos) - self.x0) @ self.Tinv.T

    def check(self, states):
        """Positions, D = T^T M T and h + G = T^T qfrc_bias against bipedlab at random states."""
        m, d, bip = self.m, self.d, self.bip
        errs = dict(positions=0.0, mass_matrix=0.0, bias=0.0)
        for th, dth in zip(*states, strict=True):
            d.qpos[:] = self.T @ th + self.x0
            d.qvel[:] = self.T @ dth
            d.qfrc_applied[:] = 0.0
            mujoco.mj_forward(m, d)
            xz = [0, 2]
            joints = d.xpos[self.bodies][:, xz]
            coms = d.xipos[self.bodies][:, xz]
            errs["positions"] = max(errs["positions"], check_points(bip, th, joints, coms, "MuJoCo"))
            mujoco.mj_fullM(m, d, self.M)
            e_d = rel_err(self.T.T @ self.M @ self.T, bip.mass_matrix(th))
            e_b = rel_err(self.T.T @ d.qfrc_bias, bip.bias(th, dth))
            require(e_d < MODEL_TOL, f"MuJoCo mass matrix differs from bipedlab's by {e_d:.3g} (relative)")
            require(e_b < MODEL_TOL, f"MuJoCo bias differs from bipedlab's by {e_b:.3g} (relative)")
            errs["mass_matrix"] = max(errs["mass_matrix"], e_d)
            errs["bias"] = max(errs["bias"], e_b)
        return errs

    def run(self, duration, ref):
        """The closed loop; (theta at every sample, tau of every sample)."""
        m, d, M, law = self.m, self.d, self.M, self.law
        F = law.F
        n_samples = round(duration / DT)
        X = np.empty((n_samples + 1, m.nq))
        TAU = np.empty((n_samples, law.WrT.shape[0]))
        mujoco.mj_resetData(m, d)
        d.qpos[:] = self.T @ THETA0 + self.x0
        d.qvel[:] = 0.0
        forward, full_m, step = mujoco.mj_forward, mujoco.mj_fullM, mujoco.mj_step
        qpos, qvel, bias, applied = d.qpos, d.qvel, d.qfrc_bias, d.qfrc_applied
        for k in range(n_samples):
            X[k] = qpos
            forward(m, d)  # M and bias at the sampled state
            full_m(m, d, M)
            tau = law(M, bias, qpos, qvel, ref(k * DT))
            TAU[k] = tau
            applied[:] = F @ tau
            step(m, d, SUB)  # four RK4 substeps with qfrc_applied held
        X[n_samples] = qpos
        return self.theta(X), TAU

    def run_plant(self, duration, taus):
        """The plant alone: the torques ``taus`` (one row per sample) replayed, no controller."""
        m, d, F = self.m, self.d, self.law.F
        n_samples = round(duration / DT)
        X = np.empty((n_samples + 1, m.nq))
        mujoco.mj_resetData(m, d)
        d.qpos[:] = self.T @ THETA0 + self.x0
        d.qvel[:] = 0.0
        step, qpos, applied = mujoco.mj_step, d.qpos, d.qfrc_applied
        for k in range(n_samples):
            X[k] = qpos
            applied[:] = F @ taus[k]
            step(m, d, SUB)
        X[n_samples] = qpos
        return self.theta(X)


# -- Pinocchio ---------------------------------------------------------------------------------


class PinocchioBiped:
    """Revolute-Z chain in the XY plane (gravity -y), q_pin = T theta + x0 (see tests/oracle.py)."""

    def __init__(self, model):
        self.bip = model
        pm, ids, T, x0 = pinocchio_chain(model)
        self.pm, self.pd, self.ids = pm, pm.createData(), ids
        self.T, self.x0 = T, x0
        self.Tinv = np.linalg.inv(self.T)
        self.law = NumpyComputedTorque(model, self.T, self.x0)

    def theta(self, q):
        return (np.asarray(q) - self.x0) @ self.Tinv.T

    def check(self, states):
        pm, pd, bip = self.pm, self.pd, self.bip
        errs = dict(positions=0.0, mass_matrix=0.0, bias=0.0)
        for th, dth in zip(*states, strict=True):
            q, v = self.T @ th + self.x0, self.T @ dth
            pin.forwardKinematics(pm, pd, q)
            joints = np.array([pd.oMi[j].translation[:2] for j in self.ids])
            coms = np.array([pd.oMi[j].act(pm.inertias[j].lever)[:2] for j in self.ids])
            errs["positions"] = max(errs["positions"], check_points(bip, th, joints, coms, "Pinocchio"))
            M = pin.crba(pm, pd, q)  # exactly as the loop uses it
            e_d = rel_err(self.T.T @ M @ self.T, bip.mass_matrix(th))
            e_b = rel_err(self.T.T @ pin.nonLinearEffects(pm, pd, q, v), bip.bias(th, dth))
            require(e_d < MODEL_TOL, f"Pinocchio mass matrix differs from bipedlab's by {e_d:.3g} (relative)")
            require(e_b < MODEL_TOL, f"Pinocchio bias differs from bipedlab's by {e_b:.3g} (relative)")
            errs["mass_matrix"] = max(errs["mass_matrix"], e_d)
            errs["bias"] = max(errs["bias"], e_b)
        # The RK4 stages keep aba's results: it must return a fresh array, not data.ddq.
        a1 = pin.aba(pm, pd, q, v, v)
        a2 = pin.aba(pm, pd, q, 2.0 * v, v)
        require(not np.shares_memory(a1, a2), "pin.aba returns a shared buffer; copy its results")
        return errs

    def substeps(self, q, v, tp):
        """SUB classical RK4 steps of H with the generalized force tp held; the new (q, v)."""
        pm, pd, aba = self.pm, self.pd, pin.aba
        h, hh, h6 = H, 0.5 * H, H / 6.0
        for _ in range(SUB):
            a1 = aba(pm, pd, q, v, tp)
            v2 = v + hh * a1
            a2 = aba(pm, pd, q + hh * v, v2, tp)
            v3 = v + hh * a2
            a3 = aba(pm, pd, q + hh * v2, v3, tp)
            v4 = v + h * a3
            a4 = aba(pm, pd, q + h * v3, v4, tp)
            q = q + h6 * (v + 2.0 * (v2 + v3) + v4)
            v = v + h6 * (a1 + 2.0 * (a2 + a3) + a4)
        return q, v

    def run(self, duration, ref):
        """The closed loop; (theta at every sample, tau of every sample)."""
        pm, pd, law, substeps = self.pm, self.pd, self.law, self.substeps
        F = law.F
        crba, nle = pin.crba, pin.nonLinearEffects
        n_samples = round(duration / DT)
        X = np.empty((n_samples + 1, pm.nq))
        TAU = np.empty((n_samples, law.WrT.shape[0]))
        q = self.T @ THETA0 + self.x0
        v = np.zeros(pm.nv)
        for k in range(n_samples):
            X[k] = q
            M = crba(pm, pd, q)
            b = nle(pm, pd, q, v)
            tau = law(M, b, q, v, ref(k * DT))
            TAU[k] = tau
            q, v = substeps(q, v, F @ tau)
        X[n_samples] = q
        return self.theta(X), TAU

    def run_plant(self, duration, taus):
        """The plant alone: the torques ``taus`` (one row per sample) replayed, no controller."""
        F, substeps = self.law.F, self.substeps
        n_samples = round(duration / DT)
        X = np.empty((n_samples + 1, self.pm.nq))
        q = self.T @ THETA0 + self.x0
        v = np.zeros(self.pm.nv)
        for k in range(n_samples):
            X[k] = q
            q, v = substeps(q, v, F @ taus[k])
        X[n_samples] = q
        return self.theta(X)


# -- bipedlab --------------------------------------------------------------------------------


def run_bipedlab(model, controller, duration):
    r = simulate(
        model, controller, initial=(THETA0, np.zeros(model.n_links)), duration=duration, exchange=None,
        control_period=DT, substep=H, contact="record", fall_torso_angle=1e9, fall_hip_height=-1e9,
    )  # fmt: skip
    require(r.status.name == "COMPLETED_DURATION", f"bipedlab run ended {r.status.name}")
    return r


# -- the benchmark ---------------------------------------------------------------------------


def sample_at(t_grid, t):
    k = int(np.argmin(np.abs(t_grid - t)))
    require(abs(t_grid[k] - t) < 1e-9, f"no sample at t = {t}")
    return k


def diagnose(traj, equivalence, k_check) -> str:
    """'' when the three trajectories agree on [0, T_CHECK]; else what disagrees, and where."""
    bad = [key for key, e in equivalence.items() if e["theta_to_check"] >= CHECK_TOL]
    if not bad:
        return ""
    lines = [f"the closed loops disagree before t = {T_CHECK:g} s:"]
    for key in bad:
        a, b = key.split("-")
        (tha, taua), (thb, taub) = traj[a], traj[b]
        dth = np.max(np.abs(tha[: k_check + 1] - thb[: k_check + 1]), axis=1)
        dtau = np.max(np.abs(taua[: k_check + 1] - taub[: k_check + 1]), axis=1)
        k_tau = int(np.argmax(dtau > 1e-6 * max(1.0, np.max(np.abs(taub)))))
        lines.append(
            f"  {key}: max |delta theta| {dth.max():.3g} rad; torques first differ at sample {k_tau} "
            f"(t = {k_tau * DT:g} s): {a} {np.round(taua[k_tau], 6).tolist()}, "
            f"{b} {np.round(taub[k_tau], 6).tolist()}"
        )
    if set(bad) == {"bipedlab-mujoco", "bipedlab-pinocchio"}:
        lines.append(
            "  bipedlab disagrees with both peers, which agree with each other: suspect bipedlab. "
            "A stale numba cache can do this (a cached compiled function embeds the callees it was "
            "compiled with, from other files, and numba only checks the caller's own file): rerun with "
            "NUMBA_CACHE_DIR set to an empty directory to tell."
        )
    return "\n".join(lines)


def run(quick: bool, repeats: int | None = None) -> dict:
    duration = 1.0 if quick else 4.0
    repeats = repeats or (3 if quick else 9)
    model = models.get(MODEL)
    ref, fit = make_reference(model, duration)
    packed = PackedReference(ref)
    ct = ComputedTorque(model, ref, bandwidth=LAMBDA)
    mjb = MujocoBiped(model)
    pnb = PinocchioBiped(model)

    # Model checks at random states.
    states = random_states(model, 20)
    model_errs = {"mujoco": mjb.check(states), "pinocchio": pnb.check(states)}

    # Warm-up (JIT compile or cache load) and the equivalence check.
    t0 = time.perf_counter()
    run_bipedlab(model, ct, 0.01)
    jit_s = time.perf_counter() - t0
    r = run_bipedlab(model, ct, duration)
    n_samples = round(duration / DT)
    require(r.theta.shape[0] == n_samples + 1, f"bipedlab logged {r.theta.shape[0]} samples")
    traj = {"bipedlab": (r.theta, r.tau[:n_samples])}
    traj["mujoco"] = mjb.run(duration, packed)
    traj["pinocchio"] = pnb.run(duration, packed)
    t_grid = np.arange(n_samples + 1) * DT
    require(np.allclose(r.t, t_grid, rtol=0.0, atol=1e-9), "bipedlab's sample times are not k * 2 ms")
    k_check = sample_at(t_grid, T_CHECK)
    pairs = [("bipedlab", "mujoco"), ("bipedlab", "pinocchio"), ("mujoco", "pinocchio")]
    equivalence = {}
    for a, b in pairs:
        (tha, taua), (thb, taub) = traj[a], traj[b]
        equivalence[f"{a}-{b}"] = dict(
            theta_at_check=float(np.max(np.abs(tha[k_check] - thb[k_check]))),
            theta_to_check=float(np.max(np.abs(tha[: k_check + 1] - thb[: k_check + 1]))),
            tau_at_check=float(np.max(np.abs(taua[k_check] - taub[k_check]))),
            theta_at_end=float(np.max(np.abs(tha[-1] - thb[-1]))),
        )
    tracking = float(np.max(np.abs(r.error)))
    tracking_check = float(np.max(np.abs(r.error[: k_check + 1])))
    require(not (bad := diagnose(traj, equivalence, k_check)), bad)

    # Timing: interleaved rounds, GC off, each run checked to reproduce the checked run.
    # The plants alone, replaying the closed loops' torques (information: what the peers'
    # physics costs without a Python controller).
    plant = {
        "mujoco_plant": mjb.run_plant(duration, traj["mujoco"][1]),
        "pinocchio_plant": pnb.run_plant(duration, traj["pinocchio"][1]),
    }
    for key, th in plant.items():
        err = float(np.max(np.abs(th - traj[key.split("_")[0]][0])))
        require(err < 1e-9, f"{key}: the replay misses the closed-loop trajectory by {err:.3g} rad")

    runners = {
        "bipedlab": lambda: run_bipedlab(model, ct, duration).theta,
        "mujoco": lambda: mjb.run(duration, packed)[0],
        "pinocchio": lambda: pnb.run(duration, packed)[0],
        "mujoco_plant": lambda: mjb.run_plant(duration, traj["mujoco"][1]),
        "pinocchio_plant": lambda: pnb.run_plant(duration, traj["pinocchio"][1]),
        "bipedlab_fixed": lambda: run_bipedlab(model, ct, DT).theta,  # one sample: the fixed cost
    }
    expected = {k: traj[k][0] for k in ENGINES} | plant
    samples = {k: [] for k in runners}
    gc_was = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            for key, runner in runners.items():
                t0 = time.perf_counter()
                th = runner()
                samples[key].append(time.perf_counter() - t0)
                if key in expected:
                    require(np.array_equal(th, expected[key]), f"{key}: a timed run differs from the checked")
    finally:
        if gc_was:
            gc.enable()

    med = {k: statistics.median(v) for k, v in samples.items()}
    timed = ENGINES + PLANTS
    rtf = {k: duration / med[k] for k in timed}
    speedup = {k: med[k] / med["bipedlab"] for k in timed}
    vs_mj, vs_pin = speedup["mujoco"], speedup["pinocchio"]
    targets = {
        f"bipedlab >= {TARGET_RTF:g}x real time": (rtf["bipedlab"], TARGET_RTF),
        f"bipedlab >= {TARGET_VS_MUJOCO:g}x the MuJoCo loop": (vs_mj, TARGET_VS_MUJOCO),
        f"bipedlab >= {TARGET_VS_PINOCCHIO:g}x the Pinocchio loop": (vs_pin, TARGET_VS_PINOCCHIO),
    }
    return dict(
        quick=quick, duration=duration, repeats=repeats, jit_s=jit_s, samples=samples, median=med, rtf=rtf,
        speedup=speedup, targets=targets, equivalence=equivalence, model_errors=model_errs,
        reference_fit=fit, tracking=tracking, tracking_check=tracking_check, k_check=k_check,
        overhead=med["bipedlab_fixed"], nfev=r.n_function_evaluations, n_samples=n_samples,
        hinge_sign=mjb.hinge_sign, theta_end=traj["bipedlab"][0][-1].tolist(), events=len(r.events),
    )  # fmt: skip


def report(res: dict) -> None:
    d = res["duration"]
    print(
        f"W1 stand-in: {MODEL!r}, pinned stance foot, computed torque lambda = {LAMBDA:g}, "
        f"control {DT * 1e3:g} ms, RK4 {H * 1e3:g} ms, {d:g} s per run, 1 thread"
    )
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, "
        f"mujoco {mujoco.__version__}, pinocchio {pin.__version__}; {cpu_name()}, {os.cpu_count()} CPUs"
    )
    mode = "QUICK (smoke test; numbers indicative only)" if res["quick"] else "full"
    print(f"mode: {mode}; {res['repeats']} interleaved repeats; bipedlab warm-up {res['jit_s']:.2f} s")
    print()
    print(f"model checks at 20 random states (max error; MuJoCo hinge sign probed: {res['hinge_sign']:+d}):")
    for key, e in res["model_errors"].items():
        print(
            f"  {key:<10} positions {e['positions']:.1e} m, mass matrix {e['mass_matrix']:.1e}, "
            f"bias {e['bias']:.1e} (relative)"
        )
    fit = res["reference_fit"]
    print(f"reference: quintic Hermite, {KNOT * 1e3:g} ms knots, max |q_d - sinusoid| = {fit:.1e} rad")
    print(
        f"bipedlab tracking error max |q - q_d|: {res['tracking_check']:.2e} rad up to t = {T_CHECK:g} s, "
        f"{res['tracking']:.2e} rad over the run; theta(end) = "
        f"[{', '.join(f'{v:.3f}' for v in res['theta_end'])}] (the robot tumbles about its foot)"
    )
    print()
    print("equivalence (max |delta|, same reference, same law, same RK4):")
    cols = ("theta @ 0.5 s", "theta [0,0.5]", "tau @ 0.5 s", "theta @ end")
    print(f"  {'pair':<22} {cols[0]:>14} {cols[1]:>14} {cols[2]:>12} {cols[3]:>12}")
    for key, e in res["equivalence"].items():
        print(
            f"  {key:<22} {e['theta_at_check']:14.2e} {e['theta_to_check']:14.2e} "
            f"{e['tau_at_check']:12.2e} {e['theta_at_end']:12.2e}"
        )
    print(f"  (asserted: theta on [0, {T_CHECK:g}] s within {CHECK_TOL:g} rad; 'end' is information only)")
    print()
    head = (
        f"{'loop':<22} {'median':>10} {'min':>10} {'max':>10} {'spread':>7} {'real time':>10} "
        f"{'bipedlab speed-up':>18}"
    )
    print(head)
    print(f"{'':<22} {'ms/run':>10} {'ms/run':>10} {'ms/run':>10}")
    print("-" * len(head))

    def row(key):
        s = res["samples"][key]
        m = res["median"][key]
        spread = (max(s) - min(s)) / m
        print(
            f"{LABELS[key]:<22} {m * 1e3:10.2f} {min(s) * 1e3:10.2f} {max(s) * 1e3:10.2f} "
            f"{spread * 100:6.1f}%{'!' if spread > NOISY else ' '}{res['rtf'][key]:9.0f}x "
            f"{res['speedup'][key]:17.2f}x"
        )

    for key in ENGINES:
        row(key)
    print("-" * len(head))
    print("information: the peers' plants alone (the closed loops' torques replayed, no controller)")
    for key in PLANTS:
        row(key)
    print("-" * len(head))
    per_fev = (res["median"]["bipedlab"] - res["overhead"]) / res["nfev"]
    print(
        f"bipedlab: simulate() with duration = {DT * 1e3:g} ms costs {res['overhead'] * 1e3:.2f} ms "
        f"(fixed cost); {res['nfev']} right-hand-side evaluations per run, "
        f"{per_fev * 1e9:.0f} ns each after the fixed cost (loop, law, monitors, log included)"
    )
    print()
    print("targets:")
    for name, (value, target) in res["targets"].items():
        ok = value >= target
        print(f"  [{'PASS' if ok else 'FAIL'}] {name:<38} {value:9.1f}x (target >= {target:g}x)")
    n_ok = sum(v >= t for v, t in res["targets"].values())
    note = " (quick mode: rerun without --quick for a verdict)" if res["quick"] else ""
    verdict = "PASS" if n_ok == len(res["targets"]) else "FAIL"
    print(f"{verdict}: {n_ok}/{len(res['targets'])} targets met{note}")


def to_json(res: dict) -> dict:
    return {
        "workload": "W1 stand-in: single-support computed-torque tracking loop",
        "model": MODEL,
        "lambda": LAMBDA,
        "control_period_s": DT,
        "substep_s": H,
        "duration_s": res["duration"],
        "quick": res["quick"],
        "repeats": res["repeats"],
        "jit_warmup_s": res["jit_s"],
        "versions": {
            "python": platform.python_version(),
            "numpy": np.__version__,
            "numba": numba.__version__,
            "mujoco": mujoco.__version__,
            "pinocchio": pin.__version__,
        },
        "cpu": cpu_name(),
        "wall_s": {k: {"median": v, "samples": res["samples"][k]} for k, v in res["median"].items()},
        "real_time_factor": res["rtf"],
        "bipedlab_speedup": res["speedup"],
        "bipedlab_fixed_cost_s": res["overhead"],
        "bipedlab_rhs_evaluations": res["nfev"],
        "equivalence": res["equivalence"],
        "model_errors": res["model_errors"],
        "reference_fit_rad": res["reference_fit"],
        "tracking_error_rad": res["tracking"],
        "targets": {
            name: {"value": value, "target": target, "pass": bool(value >= target)}
            for name, (value, target) in res["targets"].items()
        },
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1 s runs, 3 repeats (smoke test)")
    parser.add_argument("--repeats", type=int, metavar="R", help="timed runs per loop (default 9, quick 3)")
    parser.add_argument("--json", metavar="PATH", help="also write the numbers to PATH as JSON")
    args = parser.parse_args(argv)
    if args.repeats is not None and args.repeats < 1:
        parser.error("--repeats must be >= 1")
    res = run(args.quick, args.repeats)
    report(res)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(to_json(res), f, indent=2)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
