"""Why a held touchdown does not climb a short tread: its impact and its step-to-step map, measured.

A held touchdown (Tzafestas et al. 1996, §4.1 (iii): the outputs held at the touchdown posture until
the foot lands) lands where it is designed, so its stride is the tread at any speed; the climbs'
in-motion family (:func:`~bipedlab.gaits.tzafestas.stair_gait`) lands where the foot meets the tread,
which the dynamics decide (docs/planner.md, "Why 0.30 m cannot shorten the stride"). The descents use
the held touchdown (:func:`~bipedlab.gaits.tzafestas.descent_gait`); this module asks the same of a
climb, one stair *up*, with the torso vertical (§4.3 (ii)), and measures the two conditions a periodic
held climb needs (docs/decisions.md D64 (tread30)):

* the impact admissible (Chevallereau et al. 2004, eq. (20), (23): the impulse upward and inside the
  friction cone, the trailing foot lifting off). With every output held the pre-impact velocity is
  the stance leg's rate times a fixed vector, so the margins are linear in that rate and depend on
  the posture alone (:func:`held_impact_margins`, per rad/s);
* a fixed point of the step-to-step map omega -> g(omega) of the exactly tracked zero dynamics
  (Chevallereau eq. (22); :func:`held_step_map`): the rate the stance leg arrives at the next
  touchdown from a step started on the post-impact state of a touchdown at rate omega.

At the small biped's own tread (0.362 m) both hold within 1 cm of level ground: there the low climbs
are held touchdowns (:func:`held_climb_gait`, docs/decisions.md D69 (lowsmall)).
"""

from __future__ import annotations

import numpy as np


def held_posture(model, rise, tread, swing_knee, stance_knee=0.0):
    """The held touchdown posture (theta, q_h, q_k) with the swing foot ``rise`` up, ``tread`` ahead.

    The same construction as the descents' (:func:`~bipedlab.gaits.tzafestas.descent_posture`: the
    hip where the two legs' spans meet, torso vertical), for a rise of either sign.
    """
    from .tzafestas import descent_posture

    return descent_posture(model, rise, tread, swing_knee, stance_knee)


def held_impact_margins(model, rise, tread, swing_knee, stance_knee=0.0, mu=0.66):
    """Chevallereau et al. 2004 eq. (20) margins of the held touchdown, per rad/s of stance-leg rate.

    Returns (cone margin 1, cone margin 2, trailing-foot lift-off velocity): the impulse's
    I_x + mu I_y and -I_x + mu I_y (N s) and the trailing foot's vertical velocity after the impact
    (m/s), each for a stance-leg rate of 1 rad/s (all three scale with it: the impact map is linear
    in the pre-impact velocity, which the held outputs fix up to that rate). Positive: admissible.
    """
    from ..control.computed_torque import torso_vertical_outputs

    theta, _, _ = held_posture(model, rise, tread, swing_knee, stance_knee)
    u = np.linalg.inv(torso_vertical_outputs(model))[:, 0]  # the pre-impact velocity per unit rate
    return np.asarray(model.impact(theta, u).margins(mu), float)


def held_step_map(model, rise, tread, swing_knee, stance_knee=0.0, *, step_time=0.45, swing_fraction=0.6,
                  knee_fraction=0.6, knee_lift=0.9, lift_fraction=0.5, rates=(1.6, 2.0, 2.5, 3.0)):
    """The held climb's step-to-step map: [(omega, g(omega) or None, arrival time or None)].

    For each pre-impact stance-leg rate omega: the held touchdown's impact (nominal model), the
    steady step of :func:`~bipedlab.gaits.tzafestas.walking_gait` at that rise (started at the
    post-impact outputs and rates, with the accelerations that make the reaction static) tracked
    exactly, and the stance leg's zero dynamics integrated to the next touchdown angle: g(omega) is
    its rate there (None where the stance leg stops first, or reaches the angle before the swing
    ends, which a held touchdown does not allow). A periodic step is a fixed point g(omega) = omega;
    g(omega) < omega at every rate means that each step arrives slower than the one before.
    """
    from ..control.computed_torque import torso_vertical_outputs
    from .tzafestas import _launched_step_table, _stance_fall, _static_reaction_accels

    theta_td, qh, qk = held_posture(model, rise, tread, swing_knee, stance_knee)
    R = torso_vertical_outputs(model)
    x_td = float((R @ theta_td)[0])
    u_minus = np.linalg.inv(R)[:, 0]
    th_plus, u_plus = model.relabel(theta_td, model.impact(theta_td, u_minus).dtheta)
    z_th, z_u = R @ th_plus, R @ u_plus  # the outputs after the impact, per unit rate for u
    z_plus = z_th[1:]
    start, touch = (z_plus[0], z_plus[2], z_plus[3]), (stance_knee, qh, qk)
    tsw, tkn = swing_fraction * step_time, knee_fraction * step_time
    out = []
    for w in rates:
        acc = _static_reaction_accels(model, R, th_plus, w * u_plus)
        rates_plus = w * z_u[1:]
        table = _launched_step_table(start, rates_plus, touch, tsw, tkn, knee_lift, lift_fraction, acc)
        try:
            t, g = _stance_fall(model, table, R, float(z_th[0]), w * float(z_u[0]), x_td,
                                max(tsw, tkn), 10.0 * step_time, strict=True, floor=0.0, compiled=True)
        except ValueError:  # the stance leg stops, or arrives before the hold, or the foot scuffs
            out.append((float(w), None, None))
            continue
        out.append((float(w), float(g), float(t)))
    return out


def held_climb_gait(model, rise, *, tread=0.362, swing_knee=0.4, step_time=0.45, swing_fraction=0.6,
                    knee_fraction=0.6, knee_lift=0.7, lift_fraction=0.5, start_knee=0.4, start_rate=None,
                    stance_knee=0.0, yield_fraction=0.0):
    """A low climb as a held touchdown: :func:`~bipedlab.gaits.tzafestas.descent_gait`'s gait one stair *up*.

    The held posture (:func:`held_posture`: the swing foot ``rise`` up and ``tread`` ahead, torso
    vertical, Tzafestas et al. 1996 §4.1 (iii), §4.3 (ii)) and the periodic step of
    :func:`~bipedlab.gaits.tzafestas.walking_gait` at that rise (the fixed point of the step-to-step
    map, Chevallereau et al. 2004 eq. (22)). At a short tread no such climb is periodic with an
    admissible impact (this module's measurements, docs/decisions.md D64); at tread 0.362 m and rises
    below ~1.2 cm it is, with the swing knee at 0.4 rad (docs/decisions.md D69 (lowsmall)): the stance
    knee, landing bent by ``swing_knee``, straightens through the step and lifts the body the rise.
    Options as :func:`~bipedlab.gaits.tzafestas.descent_gait` (``start_rate`` None: the push whose
    starting step lands on the cycle).

    Returns
    -------
    GaitPlan
    """
    from .. import _validation as check
    from .tzafestas import _descent_posture, walking_gait

    h = check.finite("rise", rise)
    if not h > 0.0:
        raise ValueError(f"held_climb_gait is for stairs up: rise must be positive, got {rise!r}")
    qh, qk = _descent_posture(model, h, tread, swing_knee, stance_knee)
    return walking_gait(
        model, q_h=qh, q_k=qk, rise=h, step_time=step_time, swing_fraction=swing_fraction,
        knee_fraction=knee_fraction, knee_lift=knee_lift, lift_fraction=lift_fraction, start_knee=start_knee,
        start_rate=start_rate, stance_knee=stance_knee, yield_fraction=yield_fraction,
    )  # fmt: skip
