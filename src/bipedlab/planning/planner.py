"""The step planner: each step of a 5-link biped designed from the model, the state the impact
leaves and the terrain ahead (Tzafestas et al. 1996 §4.1, §4.3; Chevallereau et al. 2004
§III.A, §V.C, §VI).

A step is the paper's held-posture step generalised (Tzafestas §4.1 (iii)): the tracked
outputs z = [q1, theta3, q3, q4] (stance knee, torso, swing hip, swing knee; eq. (59)) go from
the post-impact state to a touchdown posture and are held there, so the biped rotates about
the stance foot until the swing foot meets the foothold. The posture fixes where the foot lands
whatever the timing; with every output at rest before the impact, the pre-impact rates are
omega R^-1 e_1 and Chevallereau's impact conditions (20), (23) are linear in omega: their
signs depend on the posture alone, so a touchdown admissible at the design speed is
admissible at any speed the uncertainty produces. The free parameters are

    p = (lean phi, stance-knee bend k, swing time, stance-knee time, swing-knee lift,
         lift instant, swing-hip raise),

plus the torso angle tau (0: vertical, §4.3 (ii), preferred). The planner maximises the
smallest normalised margin of the constraints (docs/planner.md):

* touchdown on the foothold: the posture's swing foot at (distance, rise) (inverse kinematics);
* clearance: the swing foot >= ``clearance`` from the terrain profile (risers, noses, a ramp),
  except near the lift-off and landing points, and never below it;
* admissible impact: Chevallereau eq. (20) in the local ground frame, impulse inside the
  cone at mu with a margin, the trailing foot leaving the ground (eq. (23)), the foot arriving
  downward;
* single support: reaction normal >= ``normal_fraction`` M g and |tangential| <=
  ``friction_fraction`` mu normal throughout (Chevallereau eq. (13)), the margin left for the
  controller's uncertainty;
* knees never hyperextended (q1, q4 >= 0), torques within ``torque_limit`` when given;
* the end state: on uniform terrain the fixed point omega = g(omega) of the step-to-step map
  (Chevallereau eq. (22)); elsewhere a state from which the next step is planned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .. import _validation as check
from ..gaits.reference import StepReference
from ..gaits.tzafestas import _Chain, _Launch, _Ramp, _static_reaction_accels, _table, _unactuated_row
from . import _zero as Z

__all__ = ["StepPlanner", "PlanRefused", "Margins", "Foothold", "Design", "planner_for"]


class PlanRefused(ValueError):
    """No admissible step exists for the terrain asked; the message names the limit."""


@dataclass(frozen=True)
class Margins:
    """The margins every designed step keeps (docs/planner.md, the constraints' table).

    Attributes
    ----------
    clearance : float
        Swing foot to terrain profile, as a fraction of the leg length (0.015: 9.5 mm on the
        small biped, 14 mm on the human-sized one).
    normal_fraction : float
        Least normal reaction in single support, fraction of M g.
    friction_fraction : float
        Largest |tangential| / (mu normal) in single support.
    impulse : float
        Least cone margin of the impact impulse, per unit omega, in M L (N s per rad/s).
    liftoff : float
        Least normal velocity of the trailing foot after the impact, per unit omega, in L.
    descent : float
        Least downward normal velocity of the landing foot, per unit omega, in L.
    """

    clearance: float = 0.015
    normal_fraction: float = 0.3
    friction_fraction: float = 0.8
    impulse: float = 0.01
    liftoff: float = 0.01
    descent: float = 0.02


@dataclass(frozen=True)
class Foothold:
    """The terrain ahead of the stance foot, as a sensor reports it.

    Attributes
    ----------
    rise, distance : float
        Next foothold's height and horizontal distance from the stance foot (m).
    profile : ndarray (m, 2)
        The ground from behind the stance foot to past the foothold, a polyline relative to
        the stance foot (risers as near-vertical segments): what the swing foot must clear.
    slope_stance, slope_landing : float
        dH/dx under the stance foot and at the foothold (the ground normals of the contact).
    """

    rise: float
    distance: float
    profile: np.ndarray
    slope_stance: float = 0.0
    slope_landing: float = 0.0

    def __post_init__(self):
        # The fields are checked, not converted: a foothold the planner builds is kept as built.
        check.finite("Foothold rise", self.rise)
        check.positive("Foothold distance", self.distance)
        check.finite("Foothold slope_stance", self.slope_stance)
        check.finite("Foothold slope_landing", self.slope_landing)
        try:
            prof = np.asarray(self.profile, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"Foothold profile must be an (m, 2) array of numbers, "
                             f"got {self.profile!r}") from None
        if prof.ndim != 2 or prof.shape[1] != 2 or prof.shape[0] < 2:
            raise ValueError(f"Foothold profile must be an (m, 2) array with m >= 2 (x, height) rows, "
                             f"got shape {prof.shape}")  # fmt: skip
        if not np.isfinite(prof).all():
            row = int(np.argwhere(~np.isfinite(prof))[0][0])
            raise ValueError(f"Foothold profile must be finite; row {row} holds {prof[row].tolist()} "
                             "(a terrain that returns NaN or inf there?)")  # fmt: skip

    @classmethod
    def from_terrain(cls, terrain, x, distance, *, resolution=2e-3, behind=0.3):
        """What a sensor on the stance foot at world x reads of ``terrain`` up to ``distance``."""
        x = check.finite("x", x)
        distance = check.positive("distance", distance)
        resolution = check.positive("resolution", resolution)
        behind = check.nonnegative("behind", behind)
        y0 = float(terrain.height(x))
        xs = np.arange(x - behind, x + distance + behind + resolution, resolution)
        ys = np.asarray(terrain.height(xs), dtype=float) - y0
        rise = float(terrain.height(x + distance)) - y0
        if not (np.isfinite(ys).all() and math.isfinite(rise)):  # the sensor's reading, before the planner's
            bad = xs[~np.isfinite(ys)]
            at = bad[0] if bad.size else x + distance
            raise ValueError(f"terrain.height must be finite where the sensor reads it (x = "
                             f"{x - behind:.4g} to {x + distance + behind:.4g} m), got a non-finite "
                             f"height at x = {at:.6g} m")  # fmt: skip
        return cls(rise, float(distance), np.column_stack([xs - x, ys]),
                   float(terrain.gradient(x)), float(terrain.gradient(x + distance)))  # fmt: skip

    def key(self):
        return (round(self.rise, 9), round(self.distance, 9), round(self.slope_stance, 9),
                round(self.slope_landing, 9), hash(np.round(self.profile, 6).tobytes()))  # fmt: skip


#: Parameter vector order and its bounds (rad, s, fractions).
PARAMS = ("lean", "stance_knee", "swing_time", "knee_time", "knee_lift", "lift_fraction", "hip_raise")
_LO = np.array([-0.35, 0.0, 0.18, 0.12, 0.05, 0.2, 0.0])
_HI = np.array([0.9, 0.9, 0.9, 0.9, 1.8, 0.8, 0.6])


@dataclass(frozen=True)
class Design:
    """One designed step and its margins on the nominal model.

    ``params`` follow :data:`PARAMS`; ``omega`` is the stance-leg rate at touchdown (the fixed
    point on uniform terrain); ``margins`` the normalised margin of each constraint (>= 0 met;
    their minimum ``score``); ``torso`` the touchdown torso angle (0 = vertical).
    """

    params: np.ndarray
    torso: float
    omega: float
    step_time: float
    margins: dict
    theta_minus: np.ndarray
    theta_plus: np.ndarray
    dtheta_plus: np.ndarray
    table: object = field(repr=False, default=None)
    start_omega: float = 0.0

    @property
    def score(self) -> float:
        return min(self.margins.values())

    @property
    def binding(self) -> str:
        return min(self.margins, key=self.margins.get)

    @property
    def feasible(self) -> bool:
        return self.score >= 0.0


class StepPlanner:
    """Plans the steps of a 5-link biped (``tzafestas-small``, ``tzafestas-human``).

    Any 5-link biped of that structure (point feet, knees, a torso) is taken: a model file's own
    dynamics, or ``rabbit`` (Chevallereau et al. 2004), whose steps the search seeds from the
    Tzafestas gait family scaled by the leg (measured in docs/decisions.md D124: rabbit's level step of
    0.40 m found, torso vertical, margin 0.008, and walked 10 steps from its fixed point, every impact
    admissible; 0.30 m and its default stride 0.457 m refused, the latter after ~110 s of search). The
    planned walks (:func:`~bipedlab.planning.plan_walk` and the ramp and terrain walks) are for the
    two Tzafestas bipeds and the models walking as them only: their settings are measured for those.
    A biped of another number of links is refused here, naming what walks it instead.

    Parameters
    ----------
    model : BipedModel
        The controller's nominal model.
    mu : float or None
        Friction coefficient the steps must respect (None: infinite).
    margins : Margins
    torque_limit : float, optional
        |tau| bound of every joint (N m) along the designed motion.
    h : float
        Step of the zero-dynamics integration (s).
    """

    def __init__(self, model, *, mu=0.66, margins=None, torque_limit=None, h=1e-3):
        from ..control.computed_torque import torso_vertical_outputs

        check.model("model", model)
        if model.n_links != 5:  # its outputs (stance knee, torso, swing hip and knee) need knees and a torso
            raise ValueError(
                f"the step planner is for 5-link bipeds with knees and a torso (point feet, a shank and a "
                f"thigh a leg, as Tzafestas et al. 1996's: its outputs, eq. (59), are the stance knee, the "
                f"torso and the swing hip and knee); {model.name!r} has {model.n_links} links. "
                f"{check.walks_instead(model)}"
            )
        self.model = model
        self.mu = None if mu is None else check.positive("mu", mu)
        self.margins = Margins() if margins is None else margins
        self.torque_limit = None if torque_limit is None else check.positive("torque_limit", torque_limit)
        self.h = check.positive("h", h)
        (sh, th), (shb, thb) = model.legs
        self.l1, self.l2, self.l4, self.l5 = sh.length, th.length, thb.length, shb.length
        self.L = self.l1 + self.l2
        self.R = torso_vertical_outputs(model)
        self.Rinv = np.linalg.inv(self.R)
        self.w = _unactuated_row(model)
        self.P = model.engine.packed(0)
        self.Mg = model.total_mass * model.gravity
        self._rec = np.empty((int(4.0 / self.h) + 4, Z.REC_WIDTH))
        self._designs: dict = {}
        self._steps: dict = {}

    # -- geometry ----------------------------------------------------------------------------
    def posture(self, lean, stance_knee, torso, rise, distance):
        """theta at touchdown: stance leg at ``lean`` with its knee bent by ``stance_knee``, the
        torso at ``torso``, the swing foot at (distance, rise) by the swing leg's inverse
        kinematics (knee forward). None where the foot is out of reach."""
        t1, t2 = lean, lean - stance_knee
        hx = self.l1 * math.sin(t1) + self.l2 * math.sin(t2)
        hy = self.l1 * math.cos(t1) + self.l2 * math.cos(t2)
        dx, dy = distance - hx, hy - rise
        r = math.hypot(dx, dy)
        l4, l5 = self.l4, self.l5
        if dy <= 0.0 or not abs(l4 - l5) + 1e-9 < r < l4 + l5 - 1e-9:
            return None
        alpha = math.atan2(dx, dy)
        beta = math.acos(max(-1.0, min(1.0, (l4 * l4 + r * r - l5 * l5) / (2.0 * l4 * r))))
        t4 = alpha + beta
        t5 = alpha - math.asin(max(-1.0, min(1.0, l4 * math.sin(beta) / l5)))
        return np.array([t1, t2, torso, t4, t5])

    def impact_margins(self, theta, slope_stance=0.0, slope_landing=0.0):
        """Chevallereau eq. (20), (23) per unit omega at a held touchdown posture, in the local
        ground frames: (cone margin / (M L), trailing-foot lift-off / L, foot descent / L),
        and the post-impact state per unit omega (relabelled)."""
        u_minus = self.Rinv[:, 0]
        imp = self.model.impact(theta, u_minus)
        ix, iy = _local(slope_landing, *imp.impulse)
        _, vt = _local(slope_stance, *imp.stance_foot_velocity)
        _, vf = _local(slope_landing, *imp.swing_foot_velocity)
        ML = self.model.total_mass * self.L
        cone = iy if self.mu is None else min(ix + self.mu * iy, -ix + self.mu * iy)
        th_p, u_p = self.model.relabel(theta, imp.dtheta)
        return (cone / ML, vt / self.L, -vf / self.L), np.asarray(th_p), np.asarray(u_p)

    # -- one step's motion ---------------------------------------------------------------------
    def _table(self, z0, dz0, a0, z_td, p):
        _, _, tsw, tkn, lift, lf, raise_ = p
        tm = lf * tsw
        q1 = _Launch(z0[0], z_td[0], 0.0, tkn, dz0[0], a0[0])
        torso = _Launch(z0[1], z_td[1], 0.0, tsw, dz0[1], a0[1])
        # The swing hip: to its touchdown angle over the swing, raised by ``raise_`` at mid-swing.
        q3 = _Chain(z0[2], _Launch(z0[2], z_td[2], 0.0, tsw, dz0[2], a0[2]),
                    _Ramp(0.0, raise_, 0.0, tm), _Ramp(raise_, 0.0, tm, tsw))  # fmt: skip
        q4 = _Chain(z0[3], _Launch(z0[3], lift, 0.0, tm, dz0[3], a0[3]), _Launch(lift, z_td[3], tm, tsw))
        return _table([q1, torso, q3, q4])

    def _fall(self, table, x0, dx0, x_td, t_hold):
        rp = StepReference((table,)).packed()
        out, t, dx, k = Z.zero_dynamics(self.P, rp, self.Rinv, self.w, float(x0), float(dx0), float(x_td),
                                        float(t_hold), 3.0, self.h, self._rec)  # fmt: skip
        return out, t, dx, self._rec[:k].copy()

    def _run(self, p, torso, foothold, start, static=True):
        """The exactly tracked step from ``start`` = (theta+, dtheta+) or ('upright', knee, w0)
        to the held touchdown of params ``p``: (outcome, t, omega_out, record, table, theta_td)."""
        th_td = self.posture(p[0], p[1], torso, foothold.rise, foothold.distance)
        if th_td is None:
            return None
        z_td = (self.R @ th_td)[1:]
        th_p, dth_p = start
        z0 = (self.R @ th_p)[1:]
        dz0 = (self.R @ dth_p)[1:]
        # After an impact, the start accelerations that keep the reaction static (the post-impact
        # rates alone would ask a negative normal force); the upright start is at rest (Fig. 8).
        a0 = _static_reaction_accels(self.model, self.R, th_p, dth_p) if static else np.zeros(4)
        table = self._table(z0, dz0, a0, z_td, p)
        x0, dx0 = (self.R @ th_p)[0], (self.R @ dth_p)[0]
        out, t, dx, rec = self._fall(table, x0, dx0, th_td[0], max(p[2], p[3]))
        return out, t, dx, rec, table, th_td

    def _check(self, p, torso, foothold, rec, table, th_td, t_td, imp):
        """Normalised margins (>= 0 met) of every constraint on the recorded motion."""
        m = self.margins
        out = {}
        cone, lift, desc = imp
        out["impact cone (Chevallereau eq. (20))"] = cone / m.impulse - 1.0
        out["trailing foot lift-off (eq. (23))"] = lift / m.liftoff - 1.0
        out["foot arriving downward"] = desc / m.descent - 1.0
        # Single support: the reaction in the stance foot's ground frame.
        ft, fn = _local(foothold.slope_stance, rec[:, Z.REC_R], rec[:, Z.REC_R + 1])
        out["no lift-off in single support"] = float(np.min(fn)) / (m.normal_fraction * self.Mg) - 1.0
        if self.mu is not None:
            slack = m.friction_fraction * self.mu * fn - np.abs(ft)
            out["reaction in the friction cone"] = float(np.min(slack)) / (0.1 * self.Mg)
        # Clearance: foot to the profile polyline, relaxed near lift-off and landing.
        foot = rec[1:, Z.REC_FOOT : Z.REC_FOOT + 2]
        c = m.clearance * self.L
        prof = foothold.profile
        d = _polyline_distance(foot[::2], prof)
        below = foot[::2, 1] - np.interp(foot[::2, 0], prof[:, 0], prof[:, 1])
        land = np.array([foothold.distance, foothold.rise])
        start_foot = rec[0, Z.REC_FOOT : Z.REC_FOOT + 2]
        ends = np.minimum(np.hypot(*(foot[::2] - land).T), np.hypot(*(foot[::2] - start_foot).T))
        need = np.minimum(c, 0.2 * ends)  # the held approach descends at ~the lean (0.2-0.4 rad)
        out["swing-foot clearance"] = float(np.min(d - need)) / c if d.size else 0.0
        # At the lift-off point both d and need are 0: the margin there is 0 up to rounding
        # (+-1e-14, its sign set by the last bits of the foothold's rise), not a violation.
        if abs(out["swing-foot clearance"]) < 1e-9:
            out["swing-foot clearance"] = 0.0
        if d.size and np.min(below) < -1e-6:
            out["swing-foot clearance"] = min(out["swing-foot clearance"], float(np.min(below)) / c - 1.0)
        # Knees: no hyperextension (q1, q4 >= 0) along the reference, the touchdown bend bounded.
        ts = np.linspace(0.0, table.duration, 60)
        z = np.array([table(t)[0] for t in ts])
        out["no knee hyperextension"] = 1.0 + float(min(z[:, 0].min(), z[:, 3].min())) / 0.005
        out["step time"] = (1.5 - t_td) / 0.5
        if self.torque_limit is not None:
            out["torque limit"] = 1.0 - self._peak_torque(rec) / self.torque_limit
        return out

    def _peak_torque(self, rec):
        th = rec[:, Z.REC_TH : Z.REC_TH + 5]
        dth = rec[:, Z.REC_DTH : Z.REC_DTH + 5]
        t = rec[:, Z.REC_T]
        if t.size < 3:
            return 0.0
        ddth = np.gradient(dth, t, axis=0)
        E = self.model.input_matrix
        peak = 0.0
        for i in range(0, t.size, 5):
            f = self.model.mass_matrix(th[i]) @ ddth[i] + self.model.bias(th[i], dth[i])
            tau = np.linalg.lstsq(E, f, rcond=None)[0]
            peak = max(peak, float(np.max(np.abs(tau))))
        return peak

    # -- the periodic step (uniform terrain) -----------------------------------------------------
    def _cycle(self, p, torso, foothold, omega0):
        """Fixed point omega = g(omega) of the step-to-step map at params ``p`` (secant)."""
        th_td = self.posture(p[0], p[1], torso, foothold.rise, foothold.distance)
        if th_td is None:
            return None, "no touchdown posture reaches the foothold", -6.0
        imp, th_p, u_p = self.impact_margins(th_td, foothold.slope_stance, foothold.slope_landing)

        def g(om):
            return self._run(p, torso, foothold, (th_p, om * u_p))

        # Bracket omega = g(omega) from the warm guess outward (touchdowns only: too slow a
        # start stops the stance leg, too fast reaches the touchdown angle before the hold).
        grid = omega0 * np.array([1.0, 1.15, 0.87, 1.32, 0.76, 1.52, 0.66, 1.75, 0.57, 2.0, 0.5, 2.4, 0.4,
                                  3.0])  # fmt: skip
        seen = []
        worst = None
        a = ra = b = rb = None
        for om in grid:
            r = g(om)
            if r is None:
                return None, _OUTCOMES[None], -5.0
            if r[0] != Z.TOUCHDOWN:
                prog = _progress(r, th_td[0], max(p[2], p[3]))
                worst = prog if worst is None else max(worst, prog)
                continue
            seen.append((om, r))
            above = [(o, q) for o, q in seen if q[2] - o > 0.0]
            below = [(o, q) for o, q in seen if q[2] - o <= 0.0]
            if above and below:
                (a, ra) = min(above, key=lambda v: abs(v[0] - om))
                (b, rb) = min(below, key=lambda v: abs(v[0] - om))
                break
        if a is None:
            if not seen:
                return None, "no touchdown at any stance-leg rate", -5.0 + (0.0 if worst is None else worst)
            # Touchdowns but no fixed point in range: grade by how close g comes to omega.
            gap = min(abs(q[2] / o - 1.0) for o, q in seen)
            return None, "no periodic step in the rates tried", -2.0 - min(gap, 2.0)
        for _ in range(40):
            fa, fb = ra[2] - a, rb[2] - b
            if abs(fb) < 1e-9:
                break
            nxt = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
            rn = g(nxt)
            if rn is None or rn[0] != Z.TOUCHDOWN:
                nxt = 0.5 * (a + b)
                rn = g(nxt)
                if rn is None or rn[0] != Z.TOUCHDOWN:
                    return None, "the periodic step is at the edge of the touchdowns", -2.0
            # Keep a bracket (regula falsi with bisection fallback).
            if (rn[2] - nxt > 0.0) == (fa > 0.0):
                a, ra = nxt, rn
            else:
                b, rb = nxt, rn
            if abs(rn[2] - nxt) < 1e-9:
                b, rb = nxt, rn
                break
        else:
            return None, "no periodic step", -2.0
        _, t, dx, rec, table, _ = rb
        margins = self._check(p, torso, foothold, rec, table, th_td, t, imp)
        return Design(np.array(p), torso, float(b), float(t), margins, th_td, th_p, b * u_p, table), "", 0.0

    def _score(self, p, torso, foothold, omega0):
        p = np.clip(p, _LO, _HI)
        d, why, pen = self._cycle(p, torso, foothold, omega0)
        if d is None:
            return pen, None, why
        return d.score, d, ""

    def design(self, rise, distance, *, slope=0.0, warm=None, torso=None, maxiter=80):
        """The periodic step on uniform terrain: stairs of ``rise`` and tread ``distance``
        (stride = tread), or a ramp of ``slope`` (rise = slope x stride).

        Cached by (rise, distance, slope, torso). Torso vertical first (Tzafestas §4.3 (ii));
        only where no vertical-torso step is feasible, the least lean that is (reported as
        ``Design.torso``). Raises :class:`PlanRefused` naming the binding constraint, and
        ValueError / TypeError naming the argument for a non-finite ``rise`` or ``slope``, a
        ``distance`` not positive, a ``torso`` not finite, a ``warm`` start that is not
        :data:`PARAMS`' finite numbers, or a ``maxiter`` that is not an integer >= 0.
        """
        rise, distance = check.finite("rise", rise), check.positive("distance", distance)
        slope = check.finite("slope", slope)
        if torso is not None:
            torso = check.finite("torso", torso)
        if warm is not None:
            warm = check.vector("warm", warm, len(PARAMS))
        maxiter = check.count("maxiter", maxiter, minimum=0)
        key = (round(float(rise), 6), round(float(distance), 6), round(float(slope), 6), torso)
        if key in self._designs:
            d = self._designs[key]
            if isinstance(d, Exception):
                raise d
            return d
        fh = _uniform_foothold(rise, distance, slope)
        if not slope:
            try:
                self.refuse_outside(rise, distance)
            except PlanRefused as err:
                self._designs[key] = err
                raise
        leans = (0.0,) if torso is not None and torso == 0.0 else (0.0, 0.15, 0.3, 0.45)
        if torso is not None:
            leans = (float(torso),)
        best = None
        for tau in leans:
            d = self._optimise(fh, tau, warm, maxiter)
            if d is not None and (best is None or d.score > best.score):
                best = d
            if d is not None and d.feasible:
                best = d
                break
        if best is None or not best.feasible:
            what = ("no step reaches a touchdown" if best is None
                    else f"binding: {best.binding}, margin {best.score:.2f}")  # fmt: skip
            err = PlanRefused(
                f"no admissible step for {self._terrain_words(rise, distance, slope)} on {self.model.name} "
                f"at mu = {self._mu_words()} ({what})"
            )
            self._designs[key] = err
            raise err
        self._designs[key] = best
        return best

    def _objective(self, p, torso, fh, omega):
        """-score at ``p``; ``omega`` (a one-element list) carries the last fixed point forward
        as the next evaluation's guess (Nelder-Mead moves little between evaluations)."""
        s, d, _ = self._score(p, torso, fh, omega[0])
        if d is not None:
            omega[0] = d.omega
        return -s

    def walking_lean(self, q_k, rise, distance, torso=0.0):
        """The stance lean phi of Tzafestas eq. (60)-(61) generalised (stance knee straight,
        swing knee at q_k) whose stride is ``distance`` with the foot ``rise`` up: the swing hip
        q_h by bisection (the stride grows with it). None where out of reach."""
        from ..gaits.tzafestas import touchdown_posture

        def stride(qh):
            try:
                return touchdown_posture(self.model, qh, q_k, rise)[1]
            except ValueError:
                return None

        lo, hi = q_k * 0.5, 1.4
        if stride(lo) is None or stride(hi) is None or not stride(lo) < distance < stride(hi):
            lo = q_k
            if stride(lo) is None or stride(hi) is None or not stride(lo) < distance < stride(hi):
                return None
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            s = stride(mid)
            if s is None:
                return None
            lo, hi = (mid, hi) if s < distance else (lo, mid)
        th, _ = touchdown_posture(self.model, 0.5 * (lo + hi), q_k, rise)
        return float(th[0])

    def _scan(self, fh, torso):
        """Starting points of the search: the walking-gait family (Tzafestas eq. (60)-(61),
        §4.1 (iii)) at the foothold's stride and rise over the swing knee's bend and the
        timing; the best few by score."""
        found = []
        omega = [1.2 * math.sqrt(self.L / 0.634)]
        up = max(fh.rise, 0.0) / self.L
        for q_k in (0.2, 0.3, 0.45, 0.6, 0.8):
            lean = self.walking_lean(q_k, fh.rise, fh.distance, torso)
            if lean is None:
                continue
            for tsw, tkn in ((0.24, 0.24), (0.2, 0.3), (0.3, 0.3), (0.3, 0.45)):
                for lift in (q_k + 0.4 + 3 * up, q_k + 0.8 + 3 * up):
                    p = np.array([lean, 0.0, tsw, tkn, lift, 0.5, 1.5 * up])
                    sc = -self._objective(p, torso, fh, omega)
                    found.append((sc, p))
        found.sort(key=lambda v: -v[0])
        return found

    def _optimise(self, fh, torso, warm, maxiter):
        from scipy.optimize import minimize

        starts = [(None, np.asarray(warm, dtype=float))] if warm is not None else []
        scanned = self._scan(fh, torso)
        starts += scanned[:2]
        if not scanned and warm is None:
            starts = [(None, self._geometric_start(fh, torso))]
        best = None
        for _, x0 in starts:
            omega = [1.2 * math.sqrt(self.L / 0.634)]
            s0, d0, _ = self._score(x0, torso, fh, omega[0])
            if d0 is not None:
                omega[0] = d0.omega
                if best is None or d0.score > best.score:
                    best = d0
            if maxiter > 0:
                res = minimize(self._objective, x0, args=(torso, fh, omega), method="Nelder-Mead",
                               options=dict(maxiter=maxiter, xatol=1e-3, fatol=1e-3,
                                            initial_simplex=_simplex(x0)))  # fmt: skip
                s, d, _ = self._score(res.x, torso, fh, omega[0])
                if d is not None and (best is None or s > best.score):
                    best = d
            if best is not None and best.score > 0.2:
                break
        return best

    def _geometric_start(self, fh, torso):
        """A start for the search: the (lean, stance knee) whose held touchdown has the largest
        impact margins (a scan, no dynamics), the timing by the rise."""
        best, arg = -np.inf, (0.3, 0.15)
        m = self.margins
        for lean in np.arange(-0.3, 0.9, 0.04):
            for knee in np.arange(0.0, 0.8, 0.05):
                th = self.posture(lean, knee, torso, fh.rise, fh.distance)
                if th is None or th[3] - th[4] < 0.05:
                    continue
                (cone, lift, desc), _, _ = self.impact_margins(th, fh.slope_stance, fh.slope_landing)
                v = min(cone / m.impulse, lift / m.liftoff, desc / m.descent)
                if v > best:
                    best, arg = v, (lean, knee)
        x = _default_start(fh, self.L)
        x[0], x[1] = arg
        return x

    def touchdown_margin(self, rise, distance, *, slope=0.0, torso=0.0, step=0.02):
        """The best held touchdown at (distance, rise): the largest smallest normalised margin
        of Chevallereau eq. (20), (23) and the foot's descent over the posture (lean, stance
        knee) on a ``step``-rad grid, and its posture. A necessary condition of every step the
        planner designs: the margins are linear in omega (all outputs at rest before the
        impact), so this is geometry only (no dynamics; ~0.1 s)."""
        m = self.margins
        best, arg = -np.inf, None
        for lean in np.arange(-0.4, 0.9 + 1e-9, step):
            for knee in np.arange(0.0, 0.9 + 1e-9, 2 * step):
                th = self.posture(lean, knee, torso, rise, distance)
                if th is None or th[3] - th[4] < 0.0:
                    continue
                (cone, lift, desc), _, _ = self.impact_margins(th, slope, slope)
                v = min(cone / m.impulse, lift / m.liftoff, desc / m.descent) - 1.0
                if v > best:
                    best, arg = v, (float(lean), float(knee))
        return float(best), arg

    def rise_limits(self, distance, *, torso=0.0, tol=2e-3):
        """(largest descent < 0, largest rise > 0) at tread ``distance`` with an admissible held
        touchdown (:meth:`touchdown_margin` >= 0): the first boundary met going out from level
        ground (2 cm marches, then bisection); cached."""
        key = ("limits", round(float(distance), 6), torso)
        if key in self._designs:
            return self._designs[key]

        def ok(r):
            return self.touchdown_margin(r, distance, torso=torso, step=0.04)[0] >= 0.0

        out = []
        for sign in (-1.0, 1.0):
            if not ok(0.0):
                out.append(0.0)
                continue
            # March out from level ground (the region need not be convex: at mu = inf the
            # geometry admits some tall rises again), then bisect the first boundary.
            lo, hi, stride = 0.0, None, 0.02 * self.L / 0.634
            while hi is None and lo < 0.8 * self.L:
                if ok(sign * (lo + stride)):
                    lo += stride
                else:
                    hi = lo + stride
            if hi is None:
                out.append(sign * lo)
                continue
            while hi - lo > tol:
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if ok(sign * mid) else (lo, mid)
            out.append(sign * lo)
        self._designs[key] = tuple(out)
        return self._designs[key]

    def refuse_outside(self, rise, distance, *, torso=0.0):
        """Raise :class:`PlanRefused` where no held touchdown at (distance, rise) is admissible,
        naming the limit at this tread and mu."""
        if self.touchdown_margin(rise, distance, torso=torso, step=0.04)[0] >= 0.0:
            return
        down, up = self.rise_limits(distance, torso=torso)
        lim = up if rise > 0 else down
        kind = "rise" if rise > 0 else "descent"
        raise PlanRefused(
            f"{kind} {abs(rise):.3f} m is beyond {self.model.name} at mu = {self._mu_words()} "
            f"(max ~ {abs(lim):.3f} m at tread {distance:.3f} m: no admissible touchdown beyond it, "
            f"Chevallereau eq. (20), (23), with the margins {self.margins})"
        )

    def _mu_words(self):
        return "inf" if self.mu is None else f"{self.mu:g}"

    @staticmethod
    def _terrain_words(rise, distance, slope):
        if slope:
            return f"slope {slope:+.3f} (stride {distance:.3f} m)"
        kind = "rise" if rise >= 0 else "descent"
        return f"{kind} {abs(rise):.3f} m at tread {distance:.3f} m"

    # -- a step between designs (mixed terrain) ------------------------------------------------
    def transition(self, state, foothold, target: Design):
        """The step from the post-impact ``state`` (theta+, dtheta+) onto ``foothold``, ending in
        ``target``'s touchdown posture (the periodic design of the foothold's rise): ``target``'s
        parameters, then its timing adjusted (a few Nelder-Mead iterations on the swing and
        knee times, the lift and the hip raise) if a constraint fails. Returns a Design whose
        ``omega`` is the touchdown rate this step produces."""
        from scipy.optimize import minimize

        th_p, dth_p = (np.asarray(v, dtype=float) for v in state)
        key = (np.round(th_p, 9).tobytes(), np.round(dth_p, 9).tobytes(), foothold.key(),
               target.params.tobytes())  # fmt: skip
        if key in self._steps:
            return self._steps[key]
        th_td = target.theta_minus
        imp, th_next, u_next = self.impact_margins(th_td, foothold.slope_stance, foothold.slope_landing)

        def evaluate(q):
            p = np.clip(np.concatenate([target.params[:2], q]), _LO, _HI)
            r = self._run(p, target.torso, foothold, (th_p, dth_p))
            if r is None or r[0] != Z.TOUCHDOWN:
                return None
            _, t, dx, rec, table, _ = r
            marg = self._check(p, target.torso, foothold, rec, table, th_td, t, imp)
            # The next step must start within reach of the designs: omega near the target's.
            marg["next step reachable"] = 1.0 - abs(dx / target.omega - 1.0) / 0.35
            return Design(p, target.torso, float(dx), float(t), marg, th_td, th_next, dx * u_next, table)

        q0 = target.params[2:].copy()
        d = evaluate(q0)
        if d is None or not d.feasible:
            def f(q):
                dd = evaluate(q)
                return 5.0 if dd is None else -dd.score

            res = minimize(f, q0, method="Nelder-Mead", options=dict(maxiter=80, xatol=1e-3, fatol=1e-3))
            d2 = evaluate(res.x)
            if d2 is not None and (d is None or d2.score > d.score):
                d = d2
        self._steps[key] = d
        return d

    # -- the starting step (Fig. 8) --------------------------------------------------------------
    def start(self, foothold, target: Design, start_knee=0.25):
        """From every link vertical but the swing shank (bent by ``start_knee``), the stance leg
        pushed forward at the rate whose step lands in ``target``'s touchdown at its omega.

        The start's outputs move for at least 0.3 s from rest; where no push then reaches the
        target's rate (the stance leg reaches the touchdown angle before the posture is held),
        shorter floors are tried (0.26 s, 0.22 s, the target's own times), and where none
        reaches it, the push whose rate comes closest (the transitions converge from there)."""
        k0 = float(start_knee)
        th0 = np.array([0.0, 0.0, 0.0, 0.0, -k0])
        rates = 0.75 * math.sqrt(self.L / 0.634) * 1.1 ** np.arange(26)
        best = None
        for floor in (0.3, 0.26, 0.22, 0.0):
            p = target.params.copy()
            p[2] = max(p[2], floor)
            p[3] = max(p[3], floor)

            def end(w, p=p):
                r = self._run(p, target.torso, foothold, (th0, np.array([w, w, 0.0, 0.0, 0.0])), static=False)
                if r is None or r[0] != Z.TOUCHDOWN:
                    return None
                return r[2] - target.omega

            pts = []
            for w in rates:
                g = end(w)
                if g is not None:
                    pts.append((float(w), g))
                elif pts:
                    break  # past the touchdowns: the leg arrives before the posture is held
            if not pts:
                continue
            bracket = next(((a, fa, b, fb) for (a, fa), (b, fb) in zip(pts, pts[1:], strict=False)
                            if fa * fb <= 0.0), None)  # fmt: skip
            if bracket is None:
                w, g = min(pts, key=lambda v: abs(v[1]))
                if best is None or abs(g) < best[0]:
                    best = (abs(g), p, w)
                continue
            a, fa, b, fb = bracket
            w = b if abs(fb) < abs(fa) else a
            for _ in range(40):  # regula falsi, bisection where a trial has no touchdown
                c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
                fc = end(c)
                if fc is None:
                    c = 0.5 * (a + b)
                    fc = end(c)
                    if fc is None:
                        break
                w = c
                if abs(fc) < 1e-8:
                    break
                if fc * fa > 0.0:
                    a, fa = c, fc
                else:
                    b, fb = c, fc
            best = (0.0, p, w)
            break
        if best is None:
            raise PlanRefused(f"no starting step from the upright posture reaches the first foothold "
                              f"({self._terrain_words(foothold.rise, foothold.distance, 0.0)})")
        _, p, b = best
        r = self._run(p, target.torso, foothold, (th0, np.array([b, b, 0.0, 0.0, 0.0])), static=False)
        out, t, dx, rec, table, th_td = r
        imp, th_next, u_next = self.impact_margins(th_td, foothold.slope_stance, foothold.slope_landing)
        marg = self._check(p, target.torso, foothold, rec, table, th_td, t, imp)
        d = Design(p, target.torso, float(dx), float(t), marg, th_td, th_next, dx * u_next, table, float(b))
        return th0, np.array([b, b, 0.0, 0.0, 0.0]), d


_OUTCOMES = {
    Z.STOPPED: "the stance leg stops before the touchdown (too slow to climb)",
    Z.EARLY: "the stance leg reaches the touchdown angle before the posture is held",
    Z.NO_TOUCHDOWN: "no touchdown within 3 s",
    None: "no touchdown posture reaches the foothold",
}


def _progress(r, x_td, t_hold):
    """A failed step's progress in (0, 1): how far the stance leg got toward the touchdown
    angle (stopped), or how far into the swing it got there (early): graded failures."""
    out, t, rec = r[0], r[1], r[3]
    x0, x1 = rec[0, Z.REC_TH], rec[-1, Z.REC_TH]
    if out == Z.STOPPED:
        return max(0.0, min(1.0, (x1 - x0) / max(x_td - x0, 1e-9)))
    if out == Z.EARLY:
        return max(0.0, min(1.0, t / t_hold))
    return 0.0


def _local(slope, fx, fy):
    """(tangential, normal) parts of (fx, fy) on ground of slope dH/dx (as sim/_core.py)."""
    if not slope:
        return fx, fy
    k = 1.0 / math.sqrt(1.0 + slope * slope)
    return (fx + slope * fy) * k, (fy - slope * fx) * k


def _polyline_distance(pts, poly):
    """Distance of each point to a polyline (m,2).

    A terrain profile's x never decreases along it, so each point needs only the segments whose
    x-span meets [x - r, x + r], r the distance to the nearest vertex by x (a point of the polyline,
    so no nearer segment lies outside): the same per-segment distances, over ~50 segments instead of
    the ~450 of a step's profile (the planner's clearance check was most of a terrain step's plan).
    """
    if pts.size == 0:
        return np.zeros(0)
    xs = poly[:, 0]
    if np.any(np.diff(xs) < 0.0):
        return np.min(_segment_distance(pts, poly[:-1][None, :, :], poly[1:][None, :, :]), axis=1)
    i = np.clip(np.searchsorted(xs, pts[:, 0]), 1, len(xs) - 1)
    r = np.minimum(np.hypot(*(pts - poly[i - 1]).T), np.hypot(*(pts - poly[i]).T))
    r = r * (1.0 + 1e-9) + 1e-12  # rounding: the nearest segment's computed distance may exceed r by ulps
    lo = np.searchsorted(xs[1:], pts[:, 0] - r, side="left")
    hi = np.maximum(np.searchsorted(xs[:-1], pts[:, 0] + r, side="right"), lo + 1)
    idx = lo[:, None] + np.arange(int(np.max(hi - lo)))[None, :]
    outside = idx >= hi[:, None]
    idx = np.minimum(idx, len(xs) - 2)
    d = _segment_distance(pts, poly[idx], poly[idx + 1])
    return np.min(np.where(outside, np.inf, d), axis=1)


def _segment_distance(pts, a, b):
    """Distance of each point (n,2) to segments a-b ((n or 1, k, 2)): (n, k)."""
    p = pts[:, None, :]
    ab = b - a
    L2 = np.maximum(np.sum(ab * ab, axis=2), 1e-18)
    t = np.clip(np.sum((p - a) * ab, axis=2) / L2, 0.0, 1.0)
    q = a + t[..., None] * ab
    return np.hypot(*(p - q).transpose(2, 0, 1))


def _uniform_foothold(rise, distance, slope):
    """The foothold of a uniform flight (the stance foot mid-tread, risers mid-way) or ramp."""
    rise, d = float(rise), float(distance)
    if slope:
        s = float(slope)
        # From behind the trailing foot (one stride back) to past the foothold: a shorter profile
        # would be clamped under a long stride's trailing foot (the human-sized biped's 0.39 m),
        # putting a foot that stands on the ramp "below" it.
        xs = np.array([-d - 0.3, d + 0.3])
        return Foothold(s * d, d, np.column_stack([xs, s * xs]), s, s)
    # Stance foot mid-tread: risers at -d/2 (behind) and +d/2 (ahead), a small run-out past.
    eps = 1e-4
    xs = np.array([-d, -0.5 * d - eps, -0.5 * d + eps, 0.5 * d - eps, 0.5 * d + eps, 1.5 * d - eps,
                   1.5 * d + eps, 2.0 * d])  # fmt: skip
    ys = np.array([-rise, -rise, 0.0, 0.0, rise, rise, 2 * rise, 2 * rise])
    return Foothold(rise, d, np.column_stack([xs, ys]))


def _default_start(fh, L):
    """A starting point of the parameter search by the rise (warm starts do better)."""
    r = fh.rise / L
    lean = 0.25 + 0.4 * max(-r, 0.0) - 0.3 * max(r, 0.0)
    knee = 0.15 + 0.6 * max(r, 0.0)
    return np.array([lean, knee, 0.35, 0.3, 0.7 + 2.0 * max(r, 0.0), 0.45, 0.1 + 0.8 * max(r, 0.0)])


def _simplex(x0):
    steps = np.array([0.06, 0.06, 0.05, 0.05, 0.15, 0.08, 0.06])
    return np.vstack([x0] + [x0 + np.eye(7)[i] * steps[i] for i in range(7)])


_PLANNERS: dict = {}


def planner_for(model, mu=0.66, margins=None, torque_limit=None) -> StepPlanner:
    """A shared planner per (model parameters, mu, margins, torque limit): its design cache."""
    margins = Margins() if margins is None else margins
    key = (model.name, model.engine.packed(0).tobytes(), mu, margins, torque_limit)
    if key not in _PLANNERS:
        _PLANNERS[key] = StepPlanner(model, mu=mu, margins=margins, torque_limit=torque_limit)
    return _PLANNERS[key]


def _replace(d: Design, **kw) -> Design:
    return replace(d, **kw)
