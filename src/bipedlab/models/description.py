"""A planar biped as data: segments, how they connect, which joints are actuated.

The engine (``bipedlab.dynamics``) derives every equation from this description; nothing
here is a hand-typed matrix. The conventions are written in ``docs/conventions.md``:

* the robot stands on one foot (the *stance* foot) during single support; links are listed in
  the *stance labelling*: the stance leg from the foot up to the hip, the torso, then the swing
  leg from the hip down to the foot;
* each link k has an absolute angle theta_k from the vertical and a unit vector
  ``u_k = (sx_k sin theta_k, sy_k cos theta_k)`` pointing from its proximal joint (the one
  nearer the stance foot) to its distal joint. Stance-leg links and the torso use
  ``(sx, sy) = (+1, +1)``; the swing-leg links use the model's ``swing_frame`` (Tzafestas:
  ``(+1, -1)``, eq. (1)-(3) of Tzafestas, Raibert & Tzafestas 1996; Yang: ``(-1, -1)``, eq. (17)-(18) of
  Yang 1994);
* a segment's ``com`` is its centre of mass's distance from the segment's *lower* end (the
  foot side), whichever leg it belongs to, as Tzafestas defines d_i.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property

from .. import _validation as check

__all__ = ["Segment", "Joint", "BipedModel"]


@dataclass(frozen=True)
class Segment:
    """One rigid link of the biped.

    Parameters
    ----------
    name : str
        Name from the field (``"shank"``, ``"thigh"``, ``"torso"``, ``"leg"``).
    mass : float
        Mass in kg (> 0).
    length : float
        Length between its two joints in m (> 0). For a torso, the distance from the hip to
        its top (used for drawing and contact checks only).
    com : float
        Distance of the centre of mass from the segment's lower end in m, 0 <= com <= length
        (Tzafestas's d_i).
    inertia : float
        Moment of inertia about the centre of mass, perpendicular to the plane, kg m^2 (> 0).
    """

    name: str
    mass: float
    length: float
    com: float
    inertia: float

    def __post_init__(self):
        where = f"segment {self.name!r}"
        object.__setattr__(self, "mass", check.positive(f"{where}: mass", self.mass))
        object.__setattr__(self, "length", check.positive(f"{where}: length", self.length))
        object.__setattr__(self, "com", check.nonnegative(f"{where}: com", self.com))
        object.__setattr__(self, "inertia", check.positive(f"{where}: inertia", self.inertia))
        if self.com > self.length * (1.0 + 1e-12):
            raise ValueError(
                f"{where}: com must lie on the link (0 <= com <= length = {self.length}), "
                f"got com = {self.com}"
            )

    def scaled(self, *, mass=1.0, inertia=1.0, length=1.0, com=1.0) -> Segment:
        """Return a copy with each parameter multiplied by the given factor."""
        return Segment(
            self.name,
            self.mass * check.positive(f"{self.name}: mass factor", mass),
            self.length * check.positive(f"{self.name}: length factor", length),
            self.com * check.positive(f"{self.name}: com factor", com),
            self.inertia * check.positive(f"{self.name}: inertia factor", inertia),
        )


@dataclass(frozen=True)
class Joint:
    """A joint in the stance labelling and the sign of its relative coordinate.

    The relative angle is ``q = sign * (psi_inner - psi_outer) + const`` where ``psi`` is a
    link's clockwise orientation from the upward vertical and ``inner`` is the link nearer the
    stance foot (``None`` for the ground, the hypothetical joint 0 of Tzafestas §2.2).

    Parameters
    ----------
    name : str
        E.g. ``"stance_knee"``.
    inner, outer : int or None, int
        Link indices in the stance labelling.
    sign : int
        +1 or -1; chosen per model so that its relative coordinates are the paper's.
    actuated : bool
        Whether a motor drives it.
    """

    name: str
    inner: int | None
    outer: int
    sign: int = 1
    actuated: bool = True

    def __post_init__(self):
        if self.sign not in (1, -1):
            raise ValueError(f"joint {self.name!r}: sign must be +1 or -1, got {self.sign!r}")


def _frame(value) -> tuple[int, int]:
    frame = tuple(int(v) for v in value)
    if len(frame) != 2 or any(v not in (1, -1) for v in frame):
        raise ValueError(f"swing_frame must be a pair of +1/-1, got {value!r}")
    return frame


@dataclass(frozen=True)
class BipedModel:
    """A planar biped: two legs, a torso, joints; immutable.

    Parameters
    ----------
    name : str
        Catalogue name.
    legs : tuple of two tuples of Segment
        The two physical legs, each listed from the foot up to the hip. Leg 0 is the stance
        leg in the first step. Both legs must have the same number of segments.
    torso : Segment
    joints : tuple of Joint
        The ground joint first, then the others; defines the relative coordinates and the
        input matrix E (Tzafestas eq. (10)).
    swing_frame : (int, int)
        ``(sx, sy)`` of the swing-leg links (see the module docstring).
    gravity : float
        m/s^2.
    source : str
        Where the numbers come from.
    notes : str
        Assumptions, coordinate conventions.

    Examples
    --------
    >>> from bipedlab import models
    >>> m = models.get("tzafestas-small")
    >>> m.mass_matrix([0.1, -0.2, 0.0, 0.3, 0.1]).shape
    (5, 5)
    """

    name: str
    legs: tuple
    torso: Segment
    joints: tuple
    swing_frame: tuple = (1, -1)
    gravity: float = 9.81
    source: str = ""
    notes: str = ""
    angle_names: tuple = field(default=())

    def __post_init__(self):
        legs = tuple(tuple(leg) for leg in self.legs)
        if len(legs) != 2:
            raise ValueError(f"legs must hold two legs, got {len(legs)}")
        if len(legs[0]) == 0 or len(legs[0]) != len(legs[1]):
            raise ValueError(
                f"legs must have the same, non-zero number of segments, got {len(legs[0])} and {len(legs[1])}"
            )
        for leg in legs:
            for seg in leg:
                if not isinstance(seg, Segment):
                    raise ValueError(f"legs must hold Segment objects, got {seg!r}")
        if not isinstance(self.torso, Segment):
            raise ValueError(f"torso must be a Segment, got {self.torso!r}")
        object.__setattr__(self, "legs", legs)
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "swing_frame", _frame(self.swing_frame))
        object.__setattr__(self, "gravity", check.positive("gravity", self.gravity))
        n = self.n_links
        if len(self.joints) != n:
            raise ValueError(f"joints must list {n} joints (one per link), got {len(self.joints)}")
        if self.joints[0].inner is not None:
            raise ValueError("joints[0] must be the ground joint (inner=None)")
        for j in self.joints:
            if not (0 <= j.outer < n) or (j.inner is not None and not 0 <= j.inner < n):
                raise ValueError(f"joint {j.name!r}: link index out of range 0..{n - 1}")
        if not self.angle_names:
            object.__setattr__(self, "angle_names", tuple(f"theta{i + 1}" for i in range(n)))

    # -- structure ---------------------------------------------------------------------
    @property
    def n_links(self) -> int:
        """Number of links (= degrees of freedom in single support)."""
        return 2 * len(self.legs[0]) + 1

    @property
    def n_inputs(self) -> int:
        """Number of actuated joints (columns of E)."""
        return sum(j.actuated for j in self.joints)

    @property
    def total_mass(self) -> float:
        """Sum of the segments' masses (kg)."""
        return sum(s.mass for leg in self.legs for s in leg) + self.torso.mass

    @property
    def leg_length(self) -> float:
        """Foot-to-hip length of leg 0, fully stretched."""
        return sum(s.length for s in self.legs[0])

    def links(self, stance: int = 0) -> tuple:
        """Segments in the stance labelling for the given physical stance leg (0 or 1)."""
        stance = check.stance(stance)
        st, sw = self.legs[stance], self.legs[1 - stance]
        return tuple(st) + (self.torso,) + tuple(reversed(sw))

    # -- as data -----------------------------------------------------------------------
    def to_mapping(self) -> dict:
        """The full description as plain data (str, float, int, bool, lists, dicts): what
        :func:`bipedlab.models.from_mapping` reads back to an equal model, and what a model
        file (TOML or JSON, docs/guide/adding-a-model.md) holds. The ground joint's ``inner``
        is left out (TOML has no null; absent means the ground).

        Examples
        --------
        >>> from bipedlab import models
        >>> m = models.get("tzafestas-small")
        >>> models.from_mapping(m.to_mapping(), register_it=False) == m
        True
        """

        def seg(s):
            return dict(name=s.name, mass=s.mass, length=s.length, com=s.com, inertia=s.inertia)

        def joint(j):
            out = dict(name=j.name, outer=j.outer, sign=j.sign, actuated=j.actuated)
            if j.inner is not None:
                out["inner"] = j.inner
            return out

        return dict(
            name=self.name,
            legs=[[seg(s) for s in leg] for leg in self.legs],
            torso=seg(self.torso),
            joints=[joint(j) for j in self.joints],
            swing_frame=list(self.swing_frame),
            gravity=self.gravity,
            source=self.source,
            notes=self.notes,
            angle_names=list(self.angle_names),
        )

    # -- derived model -----------------------------------------------------------------
    def perturbed(self, *, mass=1.0, inertia=1.0, length=1.0, com=1.0) -> BipedModel:
        """Return a new model with parameters scaled.

        Parameters
        ----------
        mass, inertia, length, com : float or mapping
            A factor for every segment, or a mapping ``{segment key: factor}``. Keys are
            ``"torso"``, ``"leg0.shank"``, ``"leg1.thigh"`` ... (``legN.<segment name>``) or a
            bare segment name (``"thigh"``) for that segment in both legs.

        Returns
        -------
        BipedModel
            The same model with scaled parameters and ``name`` suffixed ``"~perturbed"``.

        Examples
        --------
        >>> from bipedlab import models
        >>> m = models.get("yang-kneeless").perturbed(mass={"torso": 0.75})
        >>> round(m.torso.mass, 2)
        36.75
        """

        def factor(spec, key_full, key_short, what):
            if isinstance(spec, dict):
                known = {"torso"} | {s.name for leg in self.legs for s in leg}
                known |= {f"leg{i}.{s.name}" for i, leg in enumerate(self.legs) for s in leg}
                for k in spec:
                    if k not in known:
                        raise ValueError(
                            f"perturbed: unknown segment {k!r} in {what}; known: {sorted(known)}"
                        )
                return spec.get(key_full, spec.get(key_short, 1.0))
            return spec

        def scale(seg, key_full):
            kw = {
                w: factor(spec, key_full, seg.name, w)
                for w, spec in (("mass", mass), ("inertia", inertia), ("length", length), ("com", com))
            }
            return seg.scaled(**kw)

        legs = tuple(tuple(scale(s, f"leg{i}.{s.name}") for s in leg) for i, leg in enumerate(self.legs))
        torso = scale(self.torso, "torso")
        name = self.name if self.name.endswith("~perturbed") else self.name + "~perturbed"
        return dataclasses.replace(self, name=name, legs=legs, torso=torso)

    def __getstate__(self) -> dict:
        # A model is data: a pickle or deep copy (a Result holding it, a process pool's task) holds
        # its fields, never the engine cached on first use, whose compiled library cannot be
        # pickled; the copy builds its own engine when first asked.
        state = dict(self.__dict__)
        state.pop("engine", None)
        return state

    @cached_property
    def engine(self):
        """The :class:`~bipedlab.dynamics.Engine` deriving this model's equations: relative
        coordinates, kinematics, flight model, ground reaction, momentum, regressor, batches
        (see ``docs/engine.md``). Built once per model, on first use."""
        from ..dynamics.engine import Engine

        return Engine(self)

    # -- the public dynamics API (delegates to the engine) -------------------------------
    def mass_matrix(self, theta, stance: int = 0):
        """Inertia matrix D(theta) of single support (Tzafestas eq. (5), (7))."""
        return self.engine.mass_matrix(theta, stance)

    def bias(self, theta, dtheta, stance: int = 0):
        """h(theta, dtheta) + G(theta) of single support (Tzafestas eq. (6), (8), (9))."""
        return self.engine.bias(theta, dtheta, stance)

    def gravity_vector(self, theta, stance: int = 0):
        """G(theta) (Tzafestas eq. (9)). Also available as ``gravity_torques``."""
        return self.engine.gravity(theta, stance)

    gravity_torques = gravity_vector

    def coriolis(self, theta, dtheta, stance: int = 0):
        """Coriolis matrix C with C dtheta = h and D_dot - 2C skew-symmetric."""
        return self.engine.coriolis(theta, dtheta, stance)

    @property
    def input_matrix(self):
        """E with T_theta = E tau (Tzafestas eq. (10)); shape (n_links, n_inputs)."""
        return self.engine.input_matrix

    def forward_dynamics(self, theta, dtheta, tau, stance: int = 0):
        """theta_ddot from D theta_ddot + h + G = E tau (Tzafestas eq. (11))."""
        return self.engine.forward_dynamics(theta, dtheta, tau, stance)

    def inverse_dynamics(self, theta, dtheta, ddtheta, stance: int = 0):
        """Generalized forces T_theta = D theta_ddot + h + G (Tzafestas eq. (5))."""
        return self.engine.inverse_dynamics(theta, dtheta, ddtheta, stance)

    def swing_foot(self, theta, stance: int = 0):
        """Swing-foot position relative to the stance foot (Tzafestas eq. (1))."""
        return self.engine.swing_foot(theta, stance)

    def impact(self, theta, dtheta, stance: int = 0):
        """Rigid inelastic impact of the swing foot (Tzafestas eq. (18)-(20))."""
        return self.engine.impact(theta, dtheta, stance)

    def relabel(self, theta, dtheta=None):
        """State in the next step's labelling (swing leg becomes stance leg)."""
        return self.engine.relabel(theta, dtheta)
