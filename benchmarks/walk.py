"""Benchmark W1 of "The hybrid walking simulator": a closed loop timed in bipedlab, MuJoCo and Pinocchio.

Run from the repository root::

    python benchmarks/walk.py              # full run: 15 interleaved repeats
    python benchmarks/walk.py --quick      # smoke test: 3 repeats (numbers indicative only)
    python benchmarks/walk.py --json results.json
    python benchmarks/walk.py --clock wall  # wall time instead of this process's CPU time

What W1 is
----------
W1 is ``tzafestas-small`` walking 10 steps on flat ground under computed-torque control
(lambda = 150, so K_D = 2 lambda and K_P = lambda^2, Tzafestas eq. (26)), sampled every 2 ms
(zero-order hold) and integrated by classical RK4 in 0.5 ms substeps. The gait is the single
function :func:`gait`: by default (``--gait tzafestas``) the Tzafestas walking gait of
``bipedlab walk`` with its tracked outputs (the torso kept vertical, Tzafestas eq. (59)) and
blend; ``--gait posture`` runs the earlier W1 gait, bipedlab's posture gait with the torso
kept vertical and each step's initial errors faded out over 0.15 s. Swap in another gait there.

How each loop is built
----------------------
1. **bipedlab**: the real W1, ``simulate(model, ComputedTorque(...), steps=10, mu=0.66,
   contact="stop")``: single support, the touchdown guard and its location, the impact map,
   the exchange of legs, the friction-cone, lift-off, penetration and fall monitors at every
   substep, the log, all in compiled code. The timed call is the public ``simulate`` (input
   validation and building the ``Result`` included).
2. **MuJoCo** and 3. **Pinocchio** have no impact-map walker, so they run the part of W1 that
   they can run fairly: the **same closed loop in single support** (same reference, same
   computed-torque law with the same outputs and blend, in numpy; same 2 ms sampling and four
   0.5 ms RK4 substeps per sample) for the same simulated time as the bipedlab walk (rounded
   up to whole samples), with the stance foot pinned. No ground, no impact, no monitors: they
   do strictly less work per simulated second than bipedlab. Their step-0 reference is held
   at its end value once the step is over (the robot keeps tracking the final posture, and
   tips about its pinned foot). Until bipedlab's first touchdown the three loops integrate
   the same ODE, which is checked (below).

   * MuJoCo: an MJCF written here from ``model.links(0)``: the robot in the x-z plane (z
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
   * Pinocchio: a revolute-Z chain in the XY plane (gravity -y), each body's +y along its
     link, joint angles q_pin = T theta + q_off (the construction of ``tests/oracle.py``).
     Plant: classical RK4 at 0.5 ms written in numpy around ``pin.aba``; controller every
     2 ms with ``pin.crba`` and ``pin.nonLinearEffects``, the same law.

The computed-torque law of the two Python loops is bipedlab's ``_laws.computed_torque``
rewritten in numpy in the engine's own coordinates x = T theta + x0 (M and b are the engine's
mass matrix and bias in x). The outputs are z = R_out theta = A x + c (R_out from
``torso_vertical_outputs``); their errors e = z_r - z_d, de for the tracked rows r, with the
step's first errors e0, de0 faded out by the quintic blend (h0, h1 of the compiled law);
u = ddz_d - K_D de - K_P e; with W_z = T R_out^-1 (x_ddot = W_z z_ddot) and W_q = T R^-1 (the
joint coordinates), z_ddot = (zdd0, u) with zdd0 chosen so that w0^T f = 0, w0 = W_q[:, 0]
(S0^T T_theta = 0, eq. (60a)); f = M W_z z_ddot + b; tau = W_q[:, 1:]^T f (= S_r^T T_theta);
the plant receives T^-T E tau. Both loops evaluate the reference with bipedlab's compiled
evaluator on the pre-packed table (``reference_eval``), which returns exactly what the
reference returns (checked).

Before anything is timed: MuJoCo's and Pinocchio's joint and COM positions (1e-12 m), mass
matrices and biases (1e-9 relative) are compared with bipedlab's at 20 random states
(asserted); the bipedlab walk must complete its 10 steps with every impact admissible; the
three closed loops are run once and their theta and tau compared at every sample before
bipedlab's first touchdown (asserted to 1e-7 rad); every timed run is checked to reproduce
the checked trajectory bit for bit.

How to read the output
----------------------
Every run is timed around one whole closed-loop run, by default in CPU time of this process
(``time.process_time``; ``--clock wall``: ``time.perf_counter``, which a shared machine's other
jobs inflate, row by row unevenly: D52), with the garbage collector off and one thread (the
thread variables of numba, OpenMP, OpenBLAS and MKL are set to 1 before anything is imported),
after warm-up (bipedlab's JIT compile or cache load, then the equivalence runs of all three).
Rounds are interleaved (each round times every row once) so that a slow phase of a shared
machine hits all rows alike. ``median`` is the median time per run over the repeats (min and
max beside it; a ``!`` marks a spread (max - min) / median above 20 %). ``real time`` is
simulated seconds per second of the clock (each loop's own simulated time: the walk's, and the
peers' rounded up to whole 2 ms samples). ``bipedlab speed-up`` is the ratio of the real-time
factors, bipedlab's over the loop's: how many times more simulated time per second. Targets:
bipedlab >= 1000x real time, >= 30x the MuJoCo loop, >= 60x the Pinocchio loop. The "plant
only" rows are information, not targets: the peers' loops with the controller replaced by
replaying the torques the closed loop computed (the same trajectory), i.e. what their physics
alone costs from Python; "bipedlab plant only" replays the Pinocchio loop's torques through
numba's copy of bipedlab's compiled substep (the simulator's RK4 arithmetic, no law, guard,
monitors, log or Python; checked against Pinocchio's replay to the first touchdown): the row
issue 19's plant-only target was set against. When the C core is built, "bipedlab plant only
(C)" replays the same torques through the C loop's own substep (``bl_plant_replay``), whose
derivative leaves out the biped's zero couplings (D41): the like-for-like ceiling of the C
loop, faster than numba's plant, so W1's ratio to it is the lower one; both ratios are printed.
Their rates over the peers' loops, printed as the "ceiling", are the most that any bipedlab
loop around these plants can reach against them. The line under the table gives bipedlab's
fixed cost per ``simulate`` call (a one-sample run) and its cost per right-hand-side evaluation
(4 per RK4 substep, 8000 per simulated second, plus the event location's) once that is
subtracted. The equivalence block prints max |delta| between the three trajectories before
bipedlab's first touchdown (integrators and laws are the same, so only rounding separates
them). """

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
from numba import njit

from _common import cpu_name, pinocchio_chain
from bipedlab import Flat, _ccore, models, simulate
from bipedlab.control import ComputedTorque
from bipedlab.control.computed_torque import torso_vertical_outputs
from bipedlab.dynamics import kernels as K
from bipedlab.gaits import PiecewisePolynomial, posture_gait
from bipedlab.gaits.reference import StepReference, reference_eval
from bipedlab.gaits.tzafestas import walking_gait
from bipedlab.scenario import TZAFESTAS_WALK
from bipedlab.sim import _core

MODEL = "tzafestas-small"
LAMBDA = 150.0
KP, KD = LAMBDA**2, 2.0 * LAMBDA
DT = 0.002  # control period, s
H = 0.0005  # RK4 substep, s
SUB = round(DT / H)  # substeps per control period
STEPS = 10
MU = 0.66  # friction coefficient of bipedlab's contact monitors (Chevallereau §VI)
THETA_MODEL_CHECK = np.array([0.05, 0.05, 0.0, 0.3, -0.2])  # centre of the random model checks
CHECK_TOL = 1e-7  # rad, on theta before the first touchdown
MODEL_TOL = 1e-9  # relative, on D and h + G
TARGET_RTF = 1000.0
TARGET_VS_MUJOCO = 30.0
TARGET_VS_PINOCCHIO = 60.0
NOISY = 0.2
ENGINES = ("bipedlab", "mujoco", "pinocchio")
PLANTS = ("mujoco_plant", "pinocchio_plant", "bipedlab_plant")
#: bipedlab's plant on the C core's own substep (bl_plant_replay), when the C core is built (D52).
CPLANT = ("bipedlab_plant_c",)
WARM = ("bipedlab_warm",)
#: W1 on the numba core (BIPEDLAB_CORE=numba) in the same rounds, when the C core is built
#: (then the rows above run on C): the two cores' speeds, same run (D38).
CORES = ("bipedlab_numba",)
MJ_BODIES = ("stance_shank", "stance_thigh", "torso", "swing_thigh", "swing_shank")
LABELS = {
    "bipedlab": "bipedlab simulate()",
    "bipedlab_warm": "bipedlab, warm",
    "mujoco": "MuJoCo loop",
    "pinocchio": "Pinocchio loop",
    "mujoco_plant": "MuJoCo plant only",
    "pinocchio_plant": "Pinocchio plant only",
    "bipedlab_plant": "bipedlab plant only",
    "bipedlab_plant_c": "bipedlab plant only (C)",
    "bipedlab_numba": "bipedlab, numba core",
}


def require(ok, what="check failed") -> None:
    """An assertion that ``python -O`` does not remove: a wrong result must never be timed."""
    if not ok:
        raise AssertionError(what)


def rel_err(a, b) -> float:
    """max |a - b| / max |b| (b's largest entry sets the scale)."""
    return float(np.max(np.abs(a - b)) / max(1e-300, np.max(np.abs(b))))


# -- the gait ----------------------------------------------------------------------------


GAITS = ("tzafestas", "posture")


def gait(model, name="tzafestas"):
    """W1's gait: (reference, theta0, dtheta0, ComputedTorque keywords). Swap gaits here.

    ``"tzafestas"`` (the default, W1 since 2026-12-15): the Tzafestas walking gait of
    ``bipedlab walk``, built as the Scenario layer builds it for computed torque
    (``bipedlab.scenario.TZAFESTAS_WALK`` settings, the impact-consistent start: the step
    starts with the post-impact rates of its own periodic touchdown), with the plan's tracked
    outputs (torso vertical, Tzafestas eq. (59)) and blend. ``"posture"``: the earlier W1 gait,
    bipedlab's posture gait (``bipedlab.gaits.posture_gait``) with the torso kept vertical and
    each step's first errors blended out over 0.15 s.
    """
    if name == "posture":
        g = posture_gait()
        return g.reference, g.theta0, g.dtheta0, dict(outputs=torso_vertical_outputs(model), blend=0.15)
    if name != "tzafestas":
        raise ValueError(f"gait must be one of {GAITS}, got {name!r}")
    plan = walking_gait(model, **TZAFESTAS_WALK[model.name], post_impact_rates=True)
    return plan.reference, plan.theta0, plan.dtheta0, dict(outputs=plan.outputs, blend=plan.blend)


class PackedReference:
    """The reference of step 0 by bipedlab's compiled evaluator on the packed table."""

    def __init__(self, ref):
        table = StepReference((ref,)) if isinstance(ref, PiecewisePolynomial) else ref
        self.rp = table.packed()
        self.out = np.empty((3, table.n_joints))
        if isinstance(ref, PiecewisePolynomial):
            for t in (0.0, 0.0123, 0.1234, 0.2, 0.29):
                require(np.array_equal(np.array(ref(t)), self(t)), "packed reference differs from ref(t)")

    def __call__(self, t):
        o = self.out
        reference_eval(self.rp, t, 0, o[0], o[1], o[2])
        return o


# -- the computed-torque law in an engine's coordinates ------------------------------------


class NumpyComputedTorque:
    """Tzafestas eq. (22)-(26), (59), (60a)-(60b) for an engine with coordinates x = T theta + x0.

    bipedlab's compiled law (``_laws.computed_torque``) rewritten in numpy. M, b are the
    engine's mass matrix and bias (Coriolis + gravity) in x. The outputs z = R_out theta =
    A x + c; the tracked ones are rows 1.. (the actuated joints' rows). u = ddz_d - K_D de -
    K_P e with e, de the errors less the blend correction (the step's first errors e0, de0
    times the quintic h0, h1 over ``blend`` seconds); with W_z = T R_out^-1 (x_ddot = W_z
    z_ddot), f = M W_z z_ddot + b = P z_ddot + b, and z_ddot_0 makes w0^T f = S0^T T_theta = 0
    (eq. (60a)), w0 = (T R^-1)[:, 0]; tau = (T R^-1)[:, 1:]^T f = S_r^T T_theta. The returned
    tau are bipedlab's joint torques; the engine gets the generalized force ``F @ tau``
    (F = T^-T E). Call :meth:`start_step` at the step's first sample.
    """

    def __init__(self, model, T, x0, R_out, blend):
        R = model.engine.layouts[0].R
        Tinv = np.linalg.inv(T)
        A = R_out @ Tinv  # z = A x + c
        c = -A @ x0
        self.Ar, self.cr = np.ascontiguousarray(A[1:]), c[1:]
        Wq = T @ np.linalg.inv(R)
        self.Wz = np.ascontiguousarray(T @ np.linalg.inv(R_out))
        self.w0 = np.ascontiguousarray(Wq[:, 0])
        self.WrT = np.ascontiguousarray(Wq[:, 1:].T)
        self.F = np.ascontiguousarray(Tinv.T @ model.input_matrix)
        self.tb = float(blend)
        self.qdd = np.empty(R.shape[0])
        self.e0 = self.de0 = None

    def start_step(self):
        """The next call captures the errors to blend out (the step's first sample)."""
        self.e0 = self.de0 = None

    def __call__(self, M, b, x, xd, ref, t_step):
        """tau at state (x, x_dot), ``ref`` = [z_d, dz_d, ddz_d] (shape (3, n_inputs))."""
        e = self.Ar @ x + self.cr - ref[0]
        de = self.Ar @ xd - ref[1]
        dd = ref[2]
        if self.tb > 0.0:
            if self.e0 is None:
                self.e0, self.de0 = e.copy(), de.copy()
            if t_step < self.tb:
                tb = self.tb
                s = t_step / tb
                s2 = s * s
                s3 = s2 * s
                h0 = 1.0 - 10.0 * s3 + 15.0 * s3 * s - 6.0 * s3 * s2
                h0d = (-30.0 * s2 + 60.0 * s3 - 30.0 * s3 * s) / tb
                h0dd = (-60.0 * s + 180.0 * s2 - 120.0 * s3) / (tb * tb)
                h1 = tb * (s - 6.0 * s3 + 8.0 * s3 * s - 3.0 * s3 * s2)
                h1d = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s3 * s
                h1dd = (-36.0 * s + 96.0 * s2 - 60.0 * s3) / tb
                e = e - (self.e0 * h0 + self.de0 * h1)
                de = de - (self.e0 * h0d + self.de0 * h1d)
                dd = dd + (self.e0 * h0dd + self.de0 * h1dd)
        u = dd - KD * de - KP * e
        P = M @ self.Wz
        r = self.w0 @ P  # r[0] = w0^T M W_z[:, 0] != 0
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
    return THETA_MODEL_CHECK + rng.uniform(-1.0, 1.0, (count, n)), rng.normal(0.0, 2.0, (count, n))


def check_points(model, theta, joints, coms, who):
    """Engine joint and COM positions (x, y) against bipedlab's at ``theta``; the max error."""
    pts = model.engine.points(theta)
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

    def __init__(self, model, R_out, blend):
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
        self.law = NumpyComputedTorque(model, self.T, self.x0, R_out, blend)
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

    def run(self, n_samples, ref, theta0, dtheta0):
        """The closed loop; (theta at every sample, tau of every sample)."""
        m, d, M, law = self.m, self.d, self.M, self.law
        F = law.F
        X = np.empty((n_samples + 1, m.nq))
        TAU = np.empty((n_samples, law.WrT.shape[0]))
        mujoco.mj_resetData(m, d)
        d.qpos[:] = self.T @ theta0 + self.x0
        d.qvel[:] = self.T @ dtheta0
        law.start_step()
        forward, full_m, step = mujoco.mj_forward, mujoco.mj_fullM, mujoco.mj_step
        qpos, qvel, bias, applied = d.qpos, d.qvel, d.qfrc_bias, d.qfrc_applied
        for k in range(n_samples):
            X[k] = qpos
            forward(m, d)  # M and bias at the sampled state
            full_m(m, d, M)
            t = k * DT
            tau = law(M, bias, qpos, qvel, ref(t), t)
            TAU[k] = tau
            applied[:] = F @ tau
            step(m, d, SUB)  # four RK4 substeps with qfrc_applied held
        X[n_samples] = qpos
        return self.theta(X), TAU

    def run_plant(self, taus, theta0, dtheta0):
        """The plant alone: the torques ``taus`` (one row per sample) replayed, no controller."""
        m, d, F = self.m, self.d, self.law.F
        n_samples = taus.shape[0]
        X = np.empty((n_samples + 1, m.nq))
        mujoco.mj_resetData(m, d)
        d.qpos[:] = self.T @ theta0 + self.x0
        d.qvel[:] = self.T @ dtheta0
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

    def __init__(self, model, R_out, blend):
        self.bip = model
        pm, ids, T, x0 = pinocchio_chain(model)
        self.pm, self.pd, self.ids = pm, pm.createData(), ids
        self.T, self.x0 = T, x0
        self.Tinv = np.linalg.inv(self.T)
        self.law = NumpyComputedTorque(model, self.T, self.x0, R_out, blend)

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

    def run(self, n_samples, ref, theta0, dtheta0):
        """The closed loop; (theta at every sample, tau of every sample)."""
        pm, pd, law, substeps = self.pm, self.pd, self.law, self.substeps
        F = law.F
        crba, nle = pin.crba, pin.nonLinearEffects
        X = np.empty((n_samples + 1, pm.nq))
        TAU = np.empty((n_samples, law.WrT.shape[0]))
        q = self.T @ theta0 + self.x0
        v = self.T @ dtheta0
        law.start_step()
        for k in range(n_samples):
            X[k] = q
            M = crba(pm, pd, q)
            b = nle(pm, pd, q, v)
            t = k * DT
            tau = law(M, b, q, v, ref(t), t)
            TAU[k] = tau
            q, v = substeps(q, v, F @ tau)
        X[n_samples] = q
        return self.theta(X), TAU

    def run_plant(self, taus, theta0, dtheta0):
        """The plant alone: the torques ``taus`` (one row per sample) replayed, no controller."""
        F, substeps = self.law.F, self.substeps
        n_samples = taus.shape[0]
        X = np.empty((n_samples + 1, self.pm.nq))
        q = self.T @ theta0 + self.x0
        v = self.T @ dtheta0
        for k in range(n_samples):
            X[k] = q
            q, v = substeps(q, v, F @ taus[k])
        X[n_samples] = q
        return self.theta(X)


# -- bipedlab --------------------------------------------------------------------------------


def on_core(name, fn):
    """fn() with BIPEDLAB_CORE = name (the compiled core that runs), the variable restored after."""
    old = os.environ.get("BIPEDLAB_CORE")
    os.environ["BIPEDLAB_CORE"] = name
    try:
        return fn()
    finally:
        if old is None:
            del os.environ["BIPEDLAB_CORE"]
        else:
            os.environ["BIPEDLAB_CORE"] = old


def run_bipedlab(model, controller, theta0, dtheta0, duration=None):
    """W1 itself (10 steps); with ``duration``, a run cut short there (the fixed cost)."""
    r = simulate(
        model, controller, initial=(theta0, dtheta0), steps=STEPS, duration=duration, terrain=Flat(),
        control_period=DT, substep=H, method="rk4", mu=MU, contact="stop",
    )  # fmt: skip
    want = "COMPLETED_STEPS" if duration is None else "COMPLETED_DURATION"
    require(r.status.name == want, f"bipedlab run ended {r.status.name}: {r.message}")
    return r


# Not cached: numba's cache notices a change of this file only, and bipedlab's own check
# (``bipedlab._numba_cache``) covers the package's caches, not this one: a cached copy would
# keep an edited kernel's old code.
@njit(nogil=True)
def _bipedlab_plant(P, taus, x0, h, sub, X):
    """bipedlab's plant alone, 5 links: the torques ``taus`` (one row per sample) replayed with
    the simulator's own substep arithmetic (``sim._core.advance`` under RK4: the force rows once
    per sample, libm sines and cosines at the sample's start, chained by angle addition over its
    substeps, ``_core._rk4``), the stance foot pinned; no law, guard, monitors or log. X gets
    the state at each sample. The workspaces are on the stack, as in ``_core.advance``'s
    5-link copy (``_core._local_workspace5``): in heap arrays LLVM reloads the parameters
    after every store (it cannot prove them distinct), and this loop ran slower than the
    whole ``simulate`` (measured 2026-12-19), which made it no ceiling."""
    n = 5
    W = K._stack_array(6, 10)
    F = W[5]  # as in advance: free under RK4 (the stages use W[0:5])
    s, c = K._stack_array(1, 5)[0], K._stack_array(1, 5)[0]
    s0, c0 = K._stack_array(1, 5)[0], K._stack_array(1, 5)[0]
    acc, dl = K._stack_array(1, 5)[0], K._stack_array(1, 5)[0]
    D = K._stack_array(5, 5)
    x, xo = K._stack_array(1, 10)[0], K._stack_array(1, 10)[0]
    x[:] = x0
    for k in range(taus.shape[0]):
        X[k] = x
        K._force_rows(P, taus[k], F, 5, 4)
        K._trig(x, s0, c0, n)
        for _ in range(sub):
            _core._rk4(P, x, F, h, 5, xo, W, s, c, D, acc, s0, c0)
            for i in range(n):
                dl[i] = xo[i] - x[i]
            K._shift_trig(s0, c0, xo, dl, 1.0, s, c, n)
            s0[:] = s
            c0[:] = c
            x[:] = xo
    X[taus.shape[0]] = x
    return X


def run_bipedlab_plant_c(model, taus, theta0, dtheta0):
    """The same replay through the C core's own substep (``bl_plant_replay``, 5 links / 4 inputs)."""
    import ctypes

    lib = _ccore.load()
    d = ctypes.POINTER(ctypes.c_double)
    f = lib.bl_plant_replay
    f.restype, f.argtypes = ctypes.c_int, [d, d, ctypes.c_int, d, ctypes.c_double, ctypes.c_int, d]
    P = np.ascontiguousarray(model.engine.packed(0))
    taus = np.ascontiguousarray(taus, dtype=float)
    X = np.empty((taus.shape[0] + 1, 2 * model.n_links))
    x0 = np.concatenate([theta0, dtheta0]).astype(float)
    ok = f(P.ctypes.data_as(d), taus.ctypes.data_as(d), taus.shape[0], x0.ctypes.data_as(d), H, SUB,
           X.ctypes.data_as(d))  # fmt: skip
    require(ok == 1, "bl_plant_replay: not a 5-link / 4-input model")
    return X[:, : model.n_links]


def run_bipedlab_plant(model, taus, theta0, dtheta0):
    """:func:`_bipedlab_plant` for ``model`` (stance leg 0), the angles at each sample."""
    X = np.empty((taus.shape[0] + 1, 2 * model.n_links))
    x0 = np.concatenate([theta0, dtheta0]).astype(float)
    _bipedlab_plant(model.engine.packed(0), np.ascontiguousarray(taus, dtype=float), x0, H, SUB, X)
    return X[:, : model.n_links]


# -- the benchmark ---------------------------------------------------------------------------


def diagnose(traj, equivalence, k_check) -> str:
    """'' when the three trajectories agree on samples 0..k_check; else what disagrees, and where."""
    bad = [key for key, e in equivalence.items() if e["theta_to_check"] >= CHECK_TOL]
    if not bad:
        return ""
    lines = [f"the closed loops disagree before the first touchdown (samples 0..{k_check}):"]
    for key in bad:
        a, b = key.split("-")
        (tha, taua), (thb, taub) = traj[a], traj[b]
        dth = np.max(np.abs(tha[: k_check + 1] - thb[: k_check + 1]), axis=1)
        dtau = np.max(np.abs(taua[: k_check + 1] - taub[: k_check + 1]), axis=1)
        k_tau = int(np.argmax(dtau > 1e-6 * max(1.0, np.max(np.abs(taub[: k_check + 1])))))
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


def run(quick: bool, repeats: int | None = None, gait_name: str = "tzafestas", clock: str = "cpu") -> dict:
    repeats = repeats or (3 if quick else 15)
    now = time.process_time if clock == "cpu" else time.perf_counter
    model = models.get(MODEL)
    ref, theta0, dtheta0, ct_kw = gait(model, gait_name)
    packed = PackedReference(ref)
    ct = ComputedTorque(model, ref, bandwidth=LAMBDA, **ct_kw)
    R_out = ct_kw.get("outputs")
    R_out = model.engine.layouts[0].R if R_out is None else np.asarray(R_out, dtype=float)
    blend = ct_kw.get("blend", 0.0)
    mjb = MujocoBiped(model, R_out, blend)
    pnb = PinocchioBiped(model, R_out, blend)

    # Model checks at random states.
    states = random_states(model, 20)
    model_errs = {"mujoco": mjb.check(states), "pinocchio": pnb.check(states)}

    # Warm-up (JIT compile or cache load), the walk, and the equivalence check.
    t0 = time.perf_counter()
    run_bipedlab(model, ct, theta0, dtheta0, 0.01)
    jit_s = time.perf_counter() - t0
    r = run_bipedlab(model, ct, theta0, dtheta0)
    require(r.n_steps == STEPS and r.all_impacts_admissible(), "the W1 walk is not 10 admissible steps")
    sim_walk = float(r.t[-1])
    n_samples = int(np.ceil(sim_walk / DT - 1e-9))  # the peers: the same simulated time, whole samples
    sim_peers = n_samples * DT
    t_first = r.impacts[0].time
    k_check = int(np.count_nonzero(r.t < t_first - 1e-12)) - 1  # last sample before the first touchdown
    t_grid = np.arange(k_check + 1) * DT
    on_grid = np.allclose(r.t[: k_check + 1], t_grid, rtol=0.0, atol=1e-9)
    require(on_grid, "bipedlab's samples are not k * 2 ms")
    traj = {"bipedlab": (r.theta[: k_check + 1], r.tau[: k_check + 1])}
    traj["mujoco"] = mjb.run(n_samples, packed, theta0, dtheta0)
    traj["pinocchio"] = pnb.run(n_samples, packed, theta0, dtheta0)
    pairs = [("bipedlab", "mujoco"), ("bipedlab", "pinocchio"), ("mujoco", "pinocchio")]
    equivalence = {}
    for a, b in pairs:
        (tha, taua), (thb, taub) = traj[a], traj[b]
        equivalence[f"{a}-{b}"] = dict(
            theta_to_check=float(np.max(np.abs(tha[: k_check + 1] - thb[: k_check + 1]))),
            tau_to_check=float(np.max(np.abs(taua[: k_check + 1] - taub[: k_check + 1]))),
        )
    require(not (bad := diagnose(traj, equivalence, k_check)), bad)

    # Timing: interleaved rounds, GC off, each run checked to reproduce the checked run.
    # The plants alone, replaying the closed loops' torques (information: what the peers'
    # physics costs without a Python controller).
    plant = {
        "mujoco_plant": mjb.run_plant(traj["mujoco"][1], theta0, dtheta0),
        "pinocchio_plant": pnb.run_plant(traj["pinocchio"][1], theta0, dtheta0),
    }
    for key, th in plant.items():
        err = float(np.max(np.abs(th - traj[key.split("_")[0]][0])))
        require(err < 1e-9, f"{key}: the replay misses the closed-loop trajectory by {err:.3g} rad")
    # bipedlab's plant alone on the Pinocchio loop's torques: the same ODE as that replay (checked
    # to the first touchdown, as the loops are), so that its time bounds what any bipedlab loop
    # around this plant can reach against the peers' loops: the ratio targets' ceiling here.
    plant["bipedlab_plant"] = run_bipedlab_plant(model, traj["pinocchio"][1], theta0, dtheta0)
    b, p = plant["bipedlab_plant"][: k_check + 1], plant["pinocchio_plant"][: k_check + 1]
    err = float(np.max(np.abs(b - p)))
    require(err < CHECK_TOL, f"bipedlab_plant: off Pinocchio's replay before the touchdown by {err:.3g} rad")
    c_core = _ccore.choice() == "c"
    if c_core:
        plant["bipedlab_plant_c"] = run_bipedlab_plant_c(model, traj["pinocchio"][1], theta0, dtheta0)
        err = float(np.max(np.abs(plant["bipedlab_plant_c"][: k_check + 1] - p)))
        require(err < CHECK_TOL, f"bipedlab_plant_c: off Pinocchio's replay by {err:.3g} rad")

    # Each round: bipedlab first (its caches cold after the previous round's peers), then
    # bipedlab again at once (warm: what the runs of a sweep see), its fixed cost (warm), the peers.
    runners = {
        "bipedlab": lambda: run_bipedlab(model, ct, theta0, dtheta0).theta,
        "bipedlab_warm": lambda: run_bipedlab(model, ct, theta0, dtheta0).theta,
        "bipedlab_fixed": lambda: run_bipedlab(model, ct, theta0, dtheta0, DT).theta,  # one sample
        "mujoco": lambda: mjb.run(n_samples, packed, theta0, dtheta0)[0],
        "pinocchio": lambda: pnb.run(n_samples, packed, theta0, dtheta0)[0],
        "mujoco_plant": lambda: mjb.run_plant(traj["mujoco"][1], theta0, dtheta0),
        "pinocchio_plant": lambda: pnb.run_plant(traj["pinocchio"][1], theta0, dtheta0),
        "bipedlab_plant": lambda: run_bipedlab_plant(model, traj["pinocchio"][1], theta0, dtheta0),
    }
    expected = {"bipedlab": r.theta, "bipedlab_warm": r.theta}
    if c_core:
        taus_pin = traj["pinocchio"][1]
        runners["bipedlab_plant_c"] = lambda: run_bipedlab_plant_c(model, taus_pin, theta0, dtheta0)
        on_core("numba", lambda: run_bipedlab(model, ct, theta0, dtheta0, 0.01))  # compile or load numba's
        r_nb = on_core("numba", lambda: run_bipedlab(model, ct, theta0, dtheta0))
        runners["bipedlab_numba"] = lambda: on_core(
            "numba", lambda: run_bipedlab(model, ct, theta0, dtheta0).theta
        )
        expected["bipedlab_numba"] = r_nb.theta
        cores_dtheta = float(np.max(np.abs(r_nb.theta - r.theta)))
    expected |= {"mujoco": traj["mujoco"][0], "pinocchio": traj["pinocchio"][0]} | plant
    samples = {k: [] for k in runners}
    gc_was = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            for key, runner in runners.items():
                t0 = now()
                th = runner()
                samples[key].append(now() - t0)
                if key in expected:
                    require(np.array_equal(th, expected[key]), f"{key}: a timed run differs from the checked")
    finally:
        if gc_was:
            gc.enable()

    med = {k: statistics.median(v) for k, v in samples.items()}
    timed = ENGINES + PLANTS + WARM + (CORES + CPLANT if c_core else ())
    simulated = {k: sim_walk if k.startswith("bipedlab") else sim_peers for k in timed}
    rtf = {k: simulated[k] / med[k] for k in timed}
    speedup = {k: rtf["bipedlab"] / rtf[k] for k in timed}
    vs_mj, vs_pin = speedup["mujoco"], speedup["pinocchio"]
    targets = {
        f"bipedlab >= {TARGET_RTF:g}x real time": (rtf["bipedlab"], TARGET_RTF),
        f"bipedlab >= {TARGET_VS_MUJOCO:g}x the MuJoCo loop": (vs_mj, TARGET_VS_MUJOCO),
        f"bipedlab >= {TARGET_VS_PINOCCHIO:g}x the Pinocchio loop": (vs_pin, TARGET_VS_PINOCCHIO),
    }
    return dict(
        gait=gait_name, quick=quick, clock=clock, load=os.getloadavg(),
        sim_walk=sim_walk, sim_peers=sim_peers, repeats=repeats, jit_s=jit_s,
        samples=samples,
        median=med, rtf=rtf, speedup=speedup, targets=targets, equivalence=equivalence,
        model_errors=model_errs,
        tracking=float(np.nanmax(np.abs(r.error))), k_check=k_check, t_first=t_first,
        overhead=med["bipedlab_fixed"], nfev=r.n_function_evaluations, n_samples=n_samples,
        n_rows=r.t.size, hinge_sign=mjb.hinge_sign, events=len(r.events),
        step_lengths=[i.step_length for i in r.impacts], core=_ccore.choice(),
        cores_dtheta=cores_dtheta if c_core else None,
    )  # fmt: skip


def report(res: dict) -> None:
    print(
        f"W1: {MODEL!r}, {STEPS} steps on flat ground, {res['gait']} gait, computed torque lambda = "
        f"{LAMBDA:g} (torso vertical, blend), control {DT * 1e3:g} ms, RK4 {H * 1e3:g} ms, 1 thread"
    )
    print(
        f"  bipedlab: the hybrid walk, {res['sim_walk']:.3f} s simulated ({res['n_rows']} log rows); "
        f"MuJoCo, Pinocchio: the same closed loop in single support, {res['n_samples']} samples = "
        f"{res['sim_peers']:.3f} s"
    )
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, "
        f"mujoco {mujoco.__version__}, pinocchio {pin.__version__}; {cpu_name()}, {os.cpu_count()} CPUs"
    )
    mode = "QUICK (smoke test; numbers indicative only)" if res["quick"] else "full"
    clock = "CPU time of this process" if res["clock"] == "cpu" else "wall time"
    print(
        f"mode: {mode}; {res['repeats']} interleaved repeats, {clock}; bipedlab warm-up "
        f"{res['jit_s']:.2f} s; load average at the end {res['load'][0]:.2f}"
    )
    print()
    print(f"model checks at 20 random states (max error; MuJoCo hinge sign probed: {res['hinge_sign']:+d}):")
    for key, e in res["model_errors"].items():
        print(
            f"  {key:<10} positions {e['positions']:.1e} m, mass matrix {e['mass_matrix']:.1e}, "
            f"bias {e['bias']:.1e} (relative)"
        )
    lengths = ", ".join(f"{v:.3f}" for v in res["step_lengths"])
    print(
        f"bipedlab walk: step lengths [{lengths}] m, max |e| {res['tracking']:.2e} rad, "
        f"{res['events']} events"
    )
    print()
    k = res["k_check"]
    print(
        f"equivalence before the first touchdown (samples 0..{k}, t < {res['t_first']:.4f} s), max |delta|:"
    )
    print(f"  {'pair':<22} {'theta (rad)':>14} {'tau (N m)':>14}")
    for key, e in res["equivalence"].items():
        print(f"  {key:<22} {e['theta_to_check']:14.2e} {e['tau_to_check']:14.2e}")
    print(f"  (asserted: theta within {CHECK_TOL:g} rad)")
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
    for key in PLANTS + (CPLANT if "bipedlab_plant_c" in res["rtf"] else ()):
        row(key)
    print("information: bipedlab run again right after its first run in each round (warm caches;")
    print("its speed-up column: the interleaved bipedlab over the warm one)")
    for key in WARM:
        row(key)
    if res["cores_dtheta"] is not None:
        print("information: W1 on the numba core in the same rounds (the rows above run on the C core)")
        for key in CORES:
            row(key)
        c, nb = res["median"]["bipedlab"], res["median"]["bipedlab_numba"]
        print(
            f"  C core / numba core: {nb / c:.3f}x the speed (median {c * 1e3:.2f} against "
            f"{nb * 1e3:.2f} ms); max |theta_C - theta_numba| {res['cores_dtheta']:.2g} rad"
        )
    else:
        print(f"(core: {res['core']}; the C core is not built, so no C/numba comparison)")
    w = res["rtf"]["bipedlab_warm"]
    mj, pn = w / res["rtf"]["mujoco"], w / res["rtf"]["pinocchio"]
    print(f"  warm bipedlab: {mj:.1f}x the MuJoCo loop, {pn:.1f}x the Pinocchio loop")
    b = res["rtf"]["bipedlab_plant"]
    print(
        f"  ceiling: bipedlab's plant alone is {b / res['rtf']['mujoco']:.1f}x the MuJoCo loop and "
        f"{b / res['rtf']['pinocchio']:.1f}x the Pinocchio loop (what W1 would reach with its law, "
        f"guard, monitors, log and Python free; targets {TARGET_VS_MUJOCO:g}x, {TARGET_VS_PINOCCHIO:g}x)"
    )
    rtf = res["rtf"]
    ratios = [f"{rtf['bipedlab'] / rtf['bipedlab_plant']:.3f} of numba's plant (issue 19's row)"]
    if "bipedlab_plant_c" in rtf:
        ratios.append(f"{rtf['bipedlab'] / rtf['bipedlab_plant_c']:.3f} of the C plant (like for like)")
    print(f"  bipedlab simulate() runs at {' and '.join(ratios)} (the speed, simulated s per second)")
    print("-" * len(head))
    per_fev = (res["median"]["bipedlab_warm"] - res["overhead"]) / res["nfev"]
    print(
        f"bipedlab (warm): simulate() with duration = {DT * 1e3:g} ms costs {res['overhead'] * 1e3:.2f} ms "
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
        "workload": "W1: 10-step walk (bipedlab); the same closed loop in single support (peers)",
        "model": MODEL,
        "gait": res["gait"],
        "lambda": LAMBDA,
        "control_period_s": DT,
        "substep_s": H,
        "simulated_s": {"bipedlab": res["sim_walk"], "peers": res["sim_peers"]},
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
        "clock": res["clock"],
        "load_average": res["load"],
        "seconds": {k: {"median": v, "samples": res["samples"][k]} for k, v in res["median"].items()},
        "real_time_factor": res["rtf"],
        "bipedlab_speedup": res["speedup"],
        "bipedlab_fixed_cost_s": res["overhead"],
        "bipedlab_rhs_evaluations": res["nfev"],
        "equivalence": res["equivalence"],
        "model_errors": res["model_errors"],
        "tracking_error_rad": res["tracking"],
        "targets": {
            name: {"value": value, "target": target, "pass": bool(value >= target)}
            for name, (value, target) in res["targets"].items()
        },
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 repeats (smoke test)")
    parser.add_argument("--repeats", type=int, metavar="R", help="timed runs per loop (default 15, quick 3)")
    parser.add_argument("--json", metavar="PATH", help="also write the numbers to PATH as JSON")
    parser.add_argument("--gait", choices=GAITS, default="tzafestas", help="W1's gait (default tzafestas)")
    parser.add_argument(
        "--clock", choices=("cpu", "wall"), default="cpu",
        help="time each run in this process's CPU time (default) or wall time",
    )  # fmt: skip
    args = parser.parse_args(argv)
    if args.repeats is not None and args.repeats < 1:
        parser.error("--repeats must be >= 1")
    res = run(args.quick, args.repeats, args.gait, args.clock)
    report(res)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(to_json(res), f, indent=2)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
