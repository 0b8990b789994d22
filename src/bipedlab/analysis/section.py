"""The Poincaré section of a walk and its step-to-step map, evaluated by the simulator.

The section is the state just after each support exchange (McGeer 1990; Grizzle, Abba & Plestan
2001, §III), in the stance labelling, without the horizontal position of the stance foot (the
terrains the map accepts are invariant under a shift: flat ground and a uniform ramp under any
shift along them, a uniform flight of stairs of rise h and tread d under the shift (d, h)). Its
coordinates are

    x = [theta (n), dtheta (n), c (m)]            (flat ground, a ramp)
    x = [theta (n), dtheta (n), c (m), u]         (a uniform flight of stairs)

the link angles and rates of the robot, the ``m`` entries of the controller's state that
persist from one step to the next (:func:`controller_state`) and, on stairs, the stance foot's
place on its tread, ``u`` (m from the tread's back edge: the nose of that stair going up, the
foot of its riser going down): stairs are invariant only under whole-stair shifts, so where the
foot stands on the tread is a state. The angles satisfy the section's constraint: the trailing
foot, which has just left the ground, is on the terrain (on stairs, on the tread below or above).
So the section has dimension 2n + m - 1 (+ 1 on stairs), and :class:`ReturnMap` works in
coordinates of its tangent plane.

On stairs ``u`` is *carried*: u' = u + L(x) - d, L the step's length. A gait whose reference runs
on time (the in-motion stair designs of Tzafestas §4.3, :mod:`bipedlab.gaits.stair_designs`, and
the step planner's walks, planned before the walk; no built-in controller reads the terrain
ahead) touches down on a tread of uniform height wherever the foot stands on it, so the
rest of the state does not depend on u: DP is block triangular, u's multiplier is exactly 1 and
the foot drifts along the treads by L* - d per stair. The analysis finds the cycle of the rest of
the state (``u`` held, :attr:`ReturnMap.carried`) and reports the drift and the window of
offsets from which a step climbs (:func:`bipedlab.analysis.poincare.tread_offset`). A reference
with landing-point feedback (:class:`~bipedlab.gaits.reference.LandingFeedback`,
:mod:`bipedlab.gaits.landing`) reads u at every step: then u is a coordinate of the chart like the
others, the fixed point includes it and ``tread_offset`` reports its row's multiplier (1 - gain).

Each evaluation of P is one run of the simulator's compiled loop (:func:`bipedlab.sim.simulate.prepare`
and ``advance``, i.e. ``simulate(initial=x, steps=1)`` with the controller's state restored);
many evaluations of a built-in controller advance together in one compiled call
(:func:`bipedlab.sim.batch.advance_batch`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..control import _laws as L
from ..control.base import AbstractController, Measurement
from ..sim import _core as C
from ..sim import options as sim_options
from ..sim.batch import advance_batch
from ..sim.simulate import InitialState, TimedExchange, prepare
from ..terrain import Flat, HeightFunction, Slope, Staircase, Stairs

__all__ = ["ControllerState", "controller_state", "ReturnMap", "STEP_INDEX", "Flight"]

#: The step index the evaluations of P run as: past any distinct starting step of a reference
#: (StepReference's tables), so P is the map of the steady gait.
STEP_INDEX = 100
#: The tread an evaluation of P starts on, on stairs (k = 1 is the first above the ground before
#: the flight): the trailing foot then leaves tread 1, with a riser behind it as on any stair.
START_TREAD = 2
#: Stairs of the map's flight: more than any walk of the analysis climbs (a flight of stairs
#: that ended would not be the shift-invariant terrain the section assumes).
FLIGHT_STAIRS = 100_000


def refuse_mixed(rises) -> None:
    """A ValueError naming the rises if they differ: a mixed staircase is invariant under no
    shift, so it has no step-to-step map (the section's premise)."""
    rises = sorted(set(rises))
    if len(rises) > 1:
        raise ValueError(
            f"terrain: a mixed staircase (rises {', '.join(f'{r:g}' for r in rises)} m) is invariant "
            "under no shift, so no step-to-step map repeats along it; the return map needs a uniform "
            "flight (Stairs, or a Staircase of equal rises)"
        )  # fmt: skip


@dataclass(frozen=True)
class Flight:
    """A uniform flight of stairs: rise ``rise`` (m, up positive), tread ``tread``, the first
    riser at ``start``; tread k (k >= 1) spans [start + (k-1) tread, start + k tread) at height
    k rise, tread 0 is the ground before the flight."""

    rise: float
    tread: float
    start: float

    @classmethod
    def of(cls, terrain) -> Flight:
        """The flight of a Stairs, or of a Staircase whose rises are equal (else a ValueError)."""
        if isinstance(terrain, Stairs):
            sign = 1.0 if terrain.direction == "up" else -1.0
            return cls(sign * terrain.rise, terrain.tread, terrain.start)
        rises = sorted(set(terrain.rises))
        refuse_mixed(rises)
        return cls(rises[0], terrain.tread, terrain.start)

    def terrain(self) -> Stairs:
        """The flight, continued for :data:`FLIGHT_STAIRS` stairs."""
        return Stairs(rise=abs(self.rise), tread=self.tread, start=self.start, count=FLIGHT_STAIRS,
                      direction="up" if self.rise > 0 else "down")  # fmt: skip

    def index(self, x: float) -> int:
        """The tread under x (0 before the flight)."""
        return max(0, int(math.floor((x - self.start) / self.tread)) + 1)

    def back(self, k: int) -> float:
        """x of tread k's back edge (its riser)."""
        return self.start + (k - 1) * self.tread


@dataclass
class ControllerState:
    """How a controller's state enters the section.

    Attributes
    ----------
    names : tuple of str
        The persisting entries (the section's last ``m`` coordinates).
    note : str
        What resets at the impact, what is included, what is frozen.
    get, set : callable
        ``get(run) -> array`` after a run, ``set(run, values)`` after :func:`prepare`.
    """

    names: tuple
    note: str
    get: object = field(repr=False)
    set: object = field(repr=False)


def _none(note):
    return ControllerState((), note, lambda run: np.zeros(0), lambda run, v: None)


def controller_state(controller: AbstractController, *, adaptation: str = "frozen") -> ControllerState:
    """The part of ``controller``'s state that persists across an impact.

    Parameters
    ----------
    controller : AbstractController
    adaptation : {"frozen", "included"}
        For an adaptive law (Yang's estimates never reset): hold the estimates at their
        values at the start of the analysis (the map of the frozen controller), or include
        them in the section (their directions are then neutral: multipliers at 1).

    Notes
    -----
    * JointPD, ComputedTorque, Passive: no state persists. The blend of computed torque (the
      step-start errors e0, de0) is captured afresh at each step's first sample: it resets.
    * SlidingMode: the boundary layers Phi_i (Tzafestas eq. (45a-b)) are integrated across
      steps and are included, with k(x_d) and beta_d held over the sample in which the impact
      falls; the integral I_i is reset at each step's first sample (eq. (51)).
    * TimeScaling (Chevallereau et al. 2004): the path parameter s (after its reset s -> s - 1)
      and s_dot are included (s_dot is continuous across the impact by eq. (22)).
    * AdaptiveInverseDynamics, SlotineLi (Yang): see ``adaptation``.
    * A user's controller: its ``section_state()`` and ``set_section_state(values)`` methods
      if it defines them (with ``section_names``); otherwise it is taken to reset at impact.
    """
    from ..control.adaptive import AdaptiveInverseDynamics, SlotineLi
    from ..control.sliding_mode import SlidingMode
    from ..control.time_scaling import TimeScaling

    if adaptation not in ("frozen", "included"):
        raise ValueError(f"adaptation must be 'frozen' or 'included', got {adaptation!r}")
    if isinstance(controller, SlidingMode):
        names, slots = [], []
        for w in ("boundary_layer", "k_desired", "beta_desired"):
            for j in range(controller.n_inputs):
                names.append(f"{w}{j + 1}")
                slots.append(controller.internal_names.index(f"{w}{j + 1}"))
        slots = np.array(slots)
        t_slot = controller.internal_names.index("last_sample_time")

        def set_smc(run, v):
            run.cs[slots] = v
            run.cs[t_slot] = 0.0  # the evaluation's clock starts at the section

        return ControllerState(
            tuple(names),
            "sliding mode: boundary layers Phi_i (45a-b) and the k(x_d), beta_d they are integrated with "
            "persist (included); the integral I_i resets at each step (51); the partial sample before "
            "the impact is not integrated (the control clock restarts at the section)",
            lambda run: run.cs[slots].copy(), set_smc,
        )  # fmt: skip
    if isinstance(controller, TimeScaling):

        def set_ts(run, v):
            ctl = run.controller
            ctl.s, ctl.sdot, ctl.sddot = float(v[0]), float(v[1]), 0.0
            ctl._t_last = 0.0

        return ControllerState(
            ("s", "sdot"),
            "time scaling: the path parameter s (after s -> s - 1 at the impact) and s_dot persist "
            "(included; s_dot is continuous by Chevallereau eq. (22))",
            lambda run: np.array([run.controller.s, run.controller.sdot]), set_ts,
        )  # fmt: skip
    if isinstance(controller, AdaptiveInverseDynamics | SlotineLi):
        if adaptation == "frozen":
            p0 = {"p": None}

            def set_frozen(run, v):
                if p0["p"] is None:
                    p0["p"] = run.controller.est.p.copy()
                run.controller.est.p[:] = p0["p"]
                run.controller.adapt = False

            return ControllerState(
                (), "adaptive: the parameter estimates persist across steps and are frozen at their "
                "initial values (adaptation off; give adaptation='included' to include them)",
                lambda run: np.zeros(0), set_frozen,
            )  # fmt: skip
        m = controller.est.p.size

        def set_adapt(run, v):
            run.controller.est.p[:] = np.asarray(v).reshape(run.controller.est.p.shape)

        return ControllerState(
            tuple(f"p{s}_{k}" for s in ("r", "l") for k in range(m // 2)),
            "adaptive: the parameter estimates persist (included: expect multipliers near 1 in the "
            "directions of parameters the gait does not excite)",
            lambda run: run.controller.est.p.ravel().copy(), set_adapt,
        )  # fmt: skip
    if hasattr(controller, "section_state") and hasattr(controller, "set_section_state"):
        names = tuple(getattr(controller, "section_names", ()))
        k = len(np.atleast_1d(controller.section_state()))
        names = names if len(names) == k else tuple(f"c{i}" for i in range(k))
        return ControllerState(
            names, "user controller: the state its section_state() reports (included)",
            lambda run: np.asarray(run.controller.section_state(), dtype=float).copy(),
            lambda run, v: run.controller.set_section_state(np.asarray(v, dtype=float)),
        )  # fmt: skip
    kind = type(controller).__name__
    return _none(f"{kind}: no state persists across the impact (the law restarts at each step)")


class ReturnMap:
    """The step-to-step map P of a walk, evaluated by the simulator.

    Parameters
    ----------
    plant : BipedModel
        The simulated robot.
    controller : AbstractController
    terrain : Flat, Slope, HeightFunction, Stairs or Staircase, optional
        Shift-invariant ground: flat, a ramp (Slope, or a uniform slope as a HeightFunction),
        or a uniform flight of stairs (Stairs, a Staircase of equal rises), continued for
        :data:`FLIGHT_STAIRS` stairs; the stance foot's place on its tread then joins the section
        (``tread_offset``, carried). A mixed staircase is refused (no shift maps it to itself).
    period : int
        Steps per map: 1, or 2 for a robot whose legs differ (a perturbed plant), whose
        step-to-step map alternates between the legs. Default: 2 if the plant's two stance
        labellings differ, else 1.
    adaptation : see :func:`controller_state`.
    **options
        Keywords of :func:`bipedlab.simulate` (control_period, substep, mu, contact, ...).

    Attributes
    ----------
    evaluations : int
        One-step simulations run so far.
    flight : Flight or None
        The stairs' geometry (None off stairs).
    carried : tuple of int
        Coordinates that P carries without feedback (the tread offset on stairs): held during
        Newton and left out of the Jacobian and the residual; :func:`~.poincare.tread_offset`
        measures them.
    """

    def __init__(self, plant, controller, *, terrain=None, period=None, adaptation="frozen", **options):
        self._args = (plant, controller, terrain, period, adaptation, options)
        if not isinstance(controller, AbstractController):
            raise ValueError(f"controller must be an AbstractController, got {type(controller).__name__}")
        terrain = Flat() if terrain is None else terrain
        #: The uniform flight of stairs the map climbs (None off stairs).
        self.flight = None
        if isinstance(terrain, Stairs | Staircase):
            self.flight = Flight.of(terrain)
            terrain = self.flight.terrain()
        elif not isinstance(terrain, Flat | Slope | HeightFunction):
            raise ValueError(
                f"terrain must be Flat, Slope, HeightFunction, Stairs or Staircase, got {terrain!r}"
            )
        for bad in ("initial", "steps", "duration", "seed"):
            if bad in options:
                raise ValueError(f"{bad} is set by the return map, not an option")
        sim_options.check_names(options.keys() - {"options"}, "ReturnMap")
        grouped = options.get("options")
        exchange = options.get("exchange", getattr(grouped, "exchange", sim_options.DEFAULTS["exchange"]))
        if exchange is None or exchange == "none":
            raise ValueError("exchange: the return map needs exchanges ('touchdown' or a TimedExchange)")
        #: A timed exchange (Yang §III) puts no constraint on the post-exchange state: the
        #: swing foot is wherever it is, so the section is the whole state.
        self.constrained = not isinstance(exchange, TimedExchange)
        self.plant, self.controller, self.terrain = plant, controller, terrain
        self.options = options
        self.n = plant.n_links
        self.eng = plant.engine
        symmetric = np.array_equal(self.eng.packed(0), self.eng.packed(1))
        if period is None:
            period = 1 if symmetric else 2
        if period not in (1, 2):
            raise ValueError(f"period must be 1 or 2, got {period!r}")
        self.period = period
        self.state = controller_state(controller, adaptation=adaptation)
        self.m = len(self.state.names)
        self.dim = 2 * self.n + self.m + (self.flight is not None)
        #: The tread offset (the last coordinate on stairs): carried, see the class notes, unless
        #: the reference reads it (landing feedback, :class:`~bipedlab.gaits.reference.LandingFeedback`):
        #: then u is a coordinate of the chart like any other, with its own multiplier.
        ref = getattr(controller, "reference_signal", None)
        self.landing_feedback = getattr(ref, "landing", None) is not None
        self.carried = (self.dim - 1,) if self.flight is not None and not self.landing_feedback else ()
        #: Coordinates left out of the section (held at their values): the angle and rate of a
        #: torso whose centre of mass is at the hip (a compass gait's hip mass, models/compass.py),
        #: a free rotor decoupled from the legs, whose directions would be neutral (multipliers 1).
        k = self.n // 2
        self.frozen = (k, self.n + k) if plant.torso.com == 0.0 else ()
        self.evaluations = 0
        self.compiled = controller.compiled() is not None
        #: (step time, step length) of each row's last step, after :meth:`many`.
        self.indicators = np.zeros((0, 2))

    # -- names and the constraint ------------------------------------------------------------
    @property
    def names(self) -> tuple:
        """Names of the full coordinates x."""
        n = self.n
        return (
            tuple(f"theta{i + 1}" for i in range(n))
            + tuple(f"dtheta{i + 1}" for i in range(n))
            + tuple(self.state.names)
            + (("tread_offset",) if self.flight is not None else ())
        )

    @property
    def held(self) -> tuple:
        """Coordinates outside the chart of the section's tangent plane: frozen and carried."""
        return tuple(self.frozen) + tuple(self.carried)

    def offset(self, x) -> float:
        """The tread offset of section point ``x`` (0 off stairs)."""
        return float(x[self.dim - 1]) if self.flight is not None else 0.0

    def _foot(self, offset: float = 0.0) -> tuple:
        """World (x, y) of the stance foot at a section point: at x = 0 off stairs, on tread
        :data:`START_TREAD` at ``offset`` from its back edge on stairs."""
        fx = 0.0 if self.flight is None else self.flight.back(START_TREAD) + float(offset)
        return fx, float(self.terrain.height(fx))

    #: How to rebuild the map in another process: ``(scenario dict, adaptation, options)`` when
    #: it was built from a Scenario (:func:`bipedlab.analysis.poincare.return_map`).
    recipe = None

    def __getstate__(self):
        """A map crosses to a pool's or Dask's worker as its recipe (a scenario is plain data);
        one built from objects goes as those objects, the plant without its cached engine."""
        if self.recipe is not None:
            return {"recipe": self.recipe, "evaluations": self.evaluations}
        plant, controller, terrain, period, adaptation, options = self._args
        return {"args": (dataclasses.replace(plant), controller, terrain, period, adaptation, options),
                "evaluations": self.evaluations}  # fmt: skip

    def __setstate__(self, state):
        if "recipe" in state:
            from ..scenario import Scenario
            from .poincare import return_map

            data, adaptation, options = state["recipe"]
            other = return_map(Scenario.from_mapping(data), adaptation=adaptation, **options)[0]
        else:
            plant, controller, terrain, period, adaptation, options = state["args"]
            other = ReturnMap(plant, controller, terrain=terrain, period=period, adaptation=adaptation,
                              **options)  # fmt: skip
        self.__dict__.update(other.__dict__)
        self.evaluations = state["evaluations"]

    def with_terrain(self, terrain) -> ReturnMap:
        """The same map on another terrain (a disturbed step: its terrain need not be
        shift-invariant, as it serves one step)."""
        plant, controller, own, period, adaptation, options = self._args
        # On stairs the same section (the tread offset, the flight's geometry) on the other
        # terrain: it must keep the flight's treads where a step starts (robustness's step down).
        other = ReturnMap(plant, controller, terrain=own if self.flight is not None else None, period=period,
                          adaptation=adaptation, **options)  # fmt: skip
        other.terrain = terrain
        return other

    def constraint(self, theta, stance: int = 0, offset: float = 0.0) -> float:
        """Height of the trailing (swing) foot above the terrain, the stance foot on the terrain
        at x = 0 (on stairs: ``offset`` along its tread): zero on the section (always zero under
        a timed exchange: no constraint)."""
        if not self.constrained:
            return 0.0
        p = self.eng.swing_foot(theta, stance)
        fx, fy = self._foot(offset)
        return float(fy + p[1] - self.terrain.height(fx + float(p[0])))

    def constraint_gradient(self, theta, stance: int = 0, offset: float = 0.0) -> np.ndarray:
        g = np.empty(self.n)
        for i in range(self.n):
            d = np.zeros(self.n)
            d[i] = 1e-7
            up, down = self.constraint(theta + d, stance, offset), self.constraint(theta - d, stance, offset)
            g[i] = (up - down) / 2e-7
        return g

    def project(self, x, direction=None, stance: int = 0) -> np.ndarray:
        """``x`` moved along ``direction`` (default the constraint's gradient) in the angles so
        that its trailing foot is on the terrain (a few Newton steps)."""
        x = np.array(x, dtype=float)
        if not self.constrained:
            return x
        th = x[: self.n]
        u = self.offset(x)
        nu = self.constraint_gradient(th, stance, u) if direction is None else np.asarray(direction, float)
        for _ in range(20):
            c = self.constraint(th, stance, u)
            if abs(c) < 1e-13:
                break
            slope = self.constraint_gradient(th, stance, u) @ nu
            th = th - nu * (c / slope)
        x[: self.n] = th
        return x

    # -- evaluations -------------------------------------------------------------------------
    def _prepare(self, x, stance, first_step, steps=None):
        x = np.asarray(x, dtype=float)
        n = self.n
        steps = self.period if steps is None else int(steps)
        if first_step:
            foot = (0.0, None)  # the walk's own start
        else:
            u = self.offset(x)
            if self.flight is not None and not 0.0 <= u < self.flight.tread:
                raise ValueError(f"tread_offset {u!r} m is off its tread (0 to {self.flight.tread} m)")
            foot = self._foot(u)
        init = InitialState(x[:n].copy(), x[n : 2 * n].copy(), stance, foot)
        run = prepare(self.plant, self.controller, initial=init, terrain=self.terrain, steps=steps,
                      **self.options)  # fmt: skip
        # The tread the step must end on: one stair per step (PreparedRun takes attributes).
        run.section_tread = None if self.flight is None else self.flight.index(foot[0]) + steps
        if not first_step:
            run.X[C.X_STEP] = STEP_INDEX
            run.O[C.O_STEPS] = STEP_INDEX + steps
            self.state.set(run, x[2 * n : 2 * n + self.m])
        return run

    def _read(self, run) -> np.ndarray:
        n = self.n
        X = run.X
        out = np.full(self.dim, np.nan)
        if int(X[C.X_STATUS]) != C.DONE_STEPS:
            return out, np.full(2, np.nan)
        if self.flight is not None:
            k = self.flight.index(float(X[C.X_FX]))
            if k != run.section_tread:
                # Not one stair a step (a tread skipped, or none climbed): off this section.
                return out, np.full(2, np.nan)
            out[-1] = float(X[C.X_FX]) - self.flight.back(k)
        imp = run.Im[int(X[C.X_NIMP]) - 1]
        gait = np.array([imp[7], imp[5]])  # the last step's duration and length (_core's impact row)
        out[: 2 * n] = X[C.X_STATE : C.X_STATE + 2 * n]
        if run.kind == L.EXTERNAL:
            # The run ended at the impact, before the next sample would tell a Python
            # controller of it: tell it now.
            X[C.X_HADIMPACT] = 0.0
            run.controller.on_impact(_post_impact_measurement(run))
        out[2 * n : 2 * n + self.m] = self.state.get(run)
        return out, gait

    def __call__(self, x, stance: int = 0) -> np.ndarray:
        """P(x): one evaluation (NaN where the step did not complete)."""
        return self.many(np.atleast_2d(x), stance)[0]

    def many(self, xs, stance: int = 0) -> np.ndarray:
        """P at each row of ``xs`` (a built-in controller's runs advance in one compiled call)."""
        xs = np.atleast_2d(np.asarray(xs, dtype=float))
        out = np.full_like(xs, np.nan)
        gait = self.indicators = np.full((xs.shape[0], 2), np.nan)
        self.evaluations += xs.shape[0] * self.period
        if self.compiled:
            runs, rows = [], []
            for i, x in enumerate(xs):
                if not np.isfinite(x).all():
                    continue
                try:
                    runs.append(self._prepare(x, stance, False))
                    rows.append(i)
                except ValueError:
                    continue  # an impossible start (a point below the terrain): no image
            advance_batch(runs)
            for i, run in zip(rows, runs, strict=True):
                out[i], gait[i] = self._read(run)
            return out
        for i, x in enumerate(xs):
            if not np.isfinite(x).all():
                continue
            try:
                run = self._prepare(x, stance, False)
            except ValueError:
                continue
            run.advance()
            out[i], gait[i] = self._read(run)
        return out

    def first_step(self, theta0, dtheta0, stance: int = 0, steps: int | None = None) -> np.ndarray:
        """The section point after the walk's first ``steps`` steps (default one period) from its
        own start (the scenario's initial state, the controller fresh from reset, the
        reference's own per-step tables from the starting step on)."""
        steps = self.period if steps is None else int(steps)
        self.evaluations += steps
        run = self._prepare(np.concatenate([theta0, dtheta0, np.zeros(self.dim - 2 * self.n)]), stance, True,
                            steps)  # fmt: skip
        run.advance()
        return self._read(run)[0]

    def reference_steps(self) -> int:
        """How many distinct per-step tables the controller's reference has (1 without one):
        P runs the last (:data:`STEP_INDEX`), which serves every later step."""
        ref = getattr(self.controller, "reference_signal", None)
        landing = getattr(ref, "landing", None)
        if landing is not None:  # the grid tables serve every step from landing.first on
            return landing.first + 1
        return len(getattr(ref, "tables", ())) or 1

    def walk(self, x, steps: int, stance: int = 0):
        """One continuous simulated walk of ``steps`` steps from the section point ``x`` (the
        controller's state restored, the steady gait's step index): its Result. Unlike P, the
        control clock runs on through the impacts."""
        run = self._prepare(x, stance, False, steps)
        run.advance()
        return run.finish()

    def orbit(self, x, steps: int, stance: int = 0) -> np.ndarray:
        """x, P(x), P^2(x), ... (``steps`` + 1 rows; NaN after a failed step)."""
        out = [np.asarray(x, dtype=float)]
        for _ in range(steps):
            out.append(self(out[-1], stance))
        return np.array(out)


def _post_impact_measurement(run) -> Measurement:
    X = run.X
    n = run.n
    th = X[C.X_STATE : C.X_STATE + n].copy()
    dth = X[C.X_STATE + n : C.X_STATE + 2 * n].copy()
    R = run.eng.layouts[0].R
    return Measurement(
        t=float(X[C.X_T]), t_step=0.0, step=int(X[C.X_STEP]), stance=int(X[C.X_STANCE]), theta=th, dtheta=dth,
        q=R @ th, dq=R @ dth, ddtheta=np.full(n, math.nan), terrain_ahead=0.0,
        foot=np.array([X[C.X_FX], X[C.X_FY]]),
    )  # fmt: skip
