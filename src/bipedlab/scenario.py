"""Scenarios: one walk described as plain data, shared by ``bipedlab walk`` and the sweeps.

A :class:`Scenario` names a model of the catalogue, a controller, a gait, a terrain and a
plant perturbation; :meth:`Scenario.run` builds them and calls :func:`bipedlab.simulate`. The
controller always holds the *nominal* model (the estimate); the plant is the perturbed one
(Tzafestas §4.4). Everything is a plain value (str, float, int, None, flat dicts), so a
scenario round-trips through TOML, JSON and a sweep's result rows.

Controllers, gaits and terrains are looked up in registries, so a new controller, gait or
terrain becomes available to the command line, the config files and the sweeps by one
:func:`register_controller` / :func:`register_gait` /
:func:`bipedlab.terrain_registry.register_terrain` call. A registration says which catalogue
models (and, for a controller, which gaits) it goes with; a scenario that puts together a
model, controller, gait and terrain that do not go together is refused when it is made, with
an error naming the combination. Each model has a default controller and gait
(:data:`MODEL_DEFAULTS`: the paper's): ``Scenario(model="rabbit")`` walks Chevallereau's
time-scaling law on the designed path, ``Scenario(model="yang-kneeless")`` Yang's adaptive law
on Yang's gait, the Tzafestas bipeds computed torque on Tzafestas's gait.

Examples
--------
>>> s = Scenario.from_mapping({"model": "tzafestas-small", "steps": 2})
>>> s.controller, s.bandwidth, s.terrain
('ct', 150.0, 'flat')
>>> Scenario.from_mapping({"modle": "rabbit"})  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ValueError: unknown scenario key 'modle'; accepted: model, controller, bandwidth, gait, ...
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from . import _validation as check
from . import models as _models
from . import terrain_registry as _terrains
from .gaits.plan import GaitPlan  # it lives in gaits/; kept importable from here
from .models.uncertainty import PATTERNS as _PATTERNS
from .terrain_registry import TerrainOption, register_terrain, terrain_names  # noqa: F401 (re-exported)

# GaitPlan (bipedlab.gaits.plan), register_terrain, TerrainOption and terrain_names
# (bipedlab.terrain_registry) are importable from here too; they are documented where they live.
__all__ = [
    "Scenario",
    "register_controller",
    "register_gait",
    "set_model_defaults",
    "MODEL_DEFAULTS",
    "AUTO_FIELDS",
    "DEFAULT_STAIR_TREAD",
    "controller_names",
    "gait_names",
]


def __getattr__(name):
    if name == "TERRAINS":  # the registered terrains, now (was a fixed tuple)
        return tuple(terrain_names())
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


#: name -> (factory(model, scenario) -> GaitPlan, terrains it handles, one-line description)
_GAITS: dict[str, tuple[Callable, tuple[str, ...], str]] = {}
#: gait name -> the catalogue models it walks (absent or None: any)
_GAIT_MODELS: dict[str, tuple | None] = {}
#: name -> (factory(estimate, plan, scenario) -> AbstractController, one-line description)
_CONTROLLERS: dict[str, tuple[Callable, str]] = {}
#: controller name -> (models it drives or None, gaits it tracks or None, reads ``bandwidth``)
_CONTROLLER_SCOPE: dict[str, tuple[tuple | None, tuple | None, bool]] = {}
_ANY_SCOPE = (None, None, True)
#: Per catalogue model, the settings ``"auto"`` stands for (the paper's controller and gait, and
#: any other default such as Yang's infinite friction and gains). Models not listed: ``ct``,
#: the newest gait registered for the terrain (and the model), mu 0.66, lambda 150.
MODEL_DEFAULTS: dict[str, dict] = {}
#: Stair depth in m where a model names none (Tzafestas et al. 1996, §4.3: the small biped's stairs).
DEFAULT_STAIR_TREAD = 0.362
_DEFAULT_MU = 0.66
#: The fields whose default "auto" is resolved per model when a scenario is made.
AUTO_FIELDS = ("controller", "bandwidth", "mu", "stair_tread")
_DEFAULT_BANDWIDTH = 150.0
#: Gait plans already built, by (gait, model, model parameters, the scenario without the
#: plant's draw): a sweep over plant uncertainty builds its reference once, not once per run
#: (the Tzafestas gait's matched start alone takes ~0.2 s). Least recently used first.
_PLANS: dict[tuple, GaitPlan] = {}
#: Plans kept (a plan is a few tens of kB).
PLAN_CACHE_SIZE = 64
#: Scenario fields that only choose the plant's perturbation: not part of a plan's key.
_PLANT_ONLY = ("uncertainty", "pattern", "seed")


def clear_gait_plans() -> None:
    """Forget every cached gait plan (:meth:`Scenario.gait_plan`) and built-in controller."""
    _PLANS.clear()
    _BUILT.clear()


#: Built-in controllers already built, by (controller, plan key): copied per run.
_BUILT: dict = {}


def _cached(cache: dict, key, make: Callable):
    """``cache[key]``, made by ``make()`` if missing; the least recently used entry goes when
    the cache holds PLAN_CACHE_SIZE (a dict keeps insertion order: most recently used last)."""
    value = cache.pop(key, None)
    if value is None:
        value = make()
        while len(cache) >= PLAN_CACHE_SIZE:
            del cache[next(iter(cache))]
    cache[key] = value
    return value


def _own_copy(controller):
    """A shallow copy of ``controller`` with its own arrays (one level into tuples and dicts):
    what a fresh build holds, but no model, reference or plan is rebuilt (they are shared, as
    a fresh build shares the catalogue model and the cached plan)."""
    import copy

    def array(a):
        if not isinstance(a, np.ndarray):
            return a
        c = a.copy()
        c.setflags(write=a.flags.writeable)  # e.g. the model's packed parameters stay read-only
        return c

    def own(v):
        if isinstance(v, tuple):
            return tuple(array(a) for a in v)
        if isinstance(v, dict):
            return {k: array(a) for k, a in v.items()}
        return array(v)

    out = copy.copy(controller)
    out.__dict__.update({k: own(v) for k, v in vars(controller).items()})
    return out


def _read_only(plan: GaitPlan) -> GaitPlan:
    """Mark the plan's arrays read-only, the reference's included: a cached plan is shared."""

    def freeze(obj, depth=0):
        if isinstance(obj, np.ndarray):
            obj.setflags(write=False)
        elif isinstance(obj, list | tuple):
            for v in obj:
                freeze(v, depth)
        elif hasattr(obj, "__dict__") and depth < 3:  # the reference and its pieces
            for v in vars(obj).values():
                freeze(v, depth + 1)

    for a in (plan.theta0, plan.dtheta0, plan.outputs, plan.reference):
        freeze(a)
    return plan


def register_gait(
    name: str, factory: Callable, *, terrains=("flat",), description: str = "", models=None
) -> None:
    """Make a gait available by name; the newest registration for a terrain (and model) is its
    default, unless the model's :data:`MODEL_DEFAULTS` name one.

    ``factory(estimate, scenario)`` must depend only on the estimate (the nominal model) and on
    the scenario's fields other than the plant's ``uncertainty``, ``pattern`` and ``seed``:
    its plan is cached on exactly that (see :meth:`Scenario.gait_plan`) and shared, read-only,
    by every scenario with the same key. Registering a name drops its cached plans.
    ``models``: the catalogue models it walks (None: any); another is refused by name.
    """
    _GAITS[name] = (factory, tuple(terrains), description)
    _GAIT_MODELS[name] = None if models is None else tuple(models)
    for key in [k for k in _PLANS if k[0] == name]:
        del _PLANS[key]
    for key in [k for k in _BUILT if k[1][0] == name]:
        del _BUILT[key]


def register_controller(
    name: str, factory: Callable, *, description: str = "", models=None, gaits=None, bandwidth=True
) -> None:
    """Make a controller available by name (``factory(estimate, plan, scenario)``).

    ``models`` and ``gaits``: the catalogue models it drives and the gaits it tracks (None:
    any); a scenario pairing it with another is refused with an error naming both.
    ``bandwidth``: whether it reads the scenario's ``bandwidth`` (shown with it in the walk's
    summary).
    """
    _CONTROLLERS[name] = (factory, description)
    _CONTROLLER_SCOPE[name] = (
        None if models is None else tuple(models), None if gaits is None else tuple(gaits), bool(bandwidth)
    )  # fmt: skip
    for key in [k for k in _BUILT if k[0] == name]:
        del _BUILT[key]


def set_model_defaults(model: str, **settings) -> None:
    """What ``"auto"`` means for a catalogue model: ``controller``, ``gait``, ``mu``, ``bandwidth``,
    ``stair_tread``."""
    bad = set(settings) - {"controller", "gait", "mu", "bandwidth", "stair_tread"}
    if bad:
        raise ValueError(
            "model defaults are controller, gait, mu, bandwidth and stair_tread, "
            f"not {', '.join(sorted(bad))}"
        )
    MODEL_DEFAULTS[model] = {**MODEL_DEFAULTS.get(model, {}), **settings}


def gait_names() -> list[str]:
    """Names of the registered gaits (:func:`register_gait`)."""
    return list(_GAITS)


def controller_names() -> list[str]:
    """Names of the registered controllers (:func:`register_controller`)."""
    return list(_CONTROLLERS)


def describe() -> dict[str, dict[str, str]]:
    """{"controllers": {name: description}, "gaits": {name: description}}."""
    return {
        "controllers": {k: v[1] for k, v in _CONTROLLERS.items()},
        "gaits": {k: v[2] for k, v in _GAITS.items()},
        "terrains": {k: _terrains.get(k).description for k in terrain_names()},
    }


def combinations() -> dict[str, dict]:
    """Per catalogue model: its default controller and gait, and the controllers and gaits
    (with their terrains) that go with it."""
    out = {}
    for model in _models.names():
        gaits = {g: list(gait_terrains(g)) for g in _GAITS if _walks(g, model)}
        ctrls = []
        for c in _CONTROLLERS:
            c_models, c_gaits, _ = controller_scope(c)
            tracks = c_gaits is None or any(g in gaits for g in c_gaits)
            if (c_models is None or model in c_models) and tracks:
                ctrls.append(c)
        d = MODEL_DEFAULTS.get(model, {})
        out[model] = dict(controller=d.get("controller", "ct"), gait=d.get("gait", "auto"),
                          controllers=ctrls, gaits=gaits)  # fmt: skip
    return out


@dataclass(frozen=True)
class Scenario:
    """One walk as data. Every field has a default: ``Scenario()`` is the README's main job.

    Attributes
    ----------
    model : str
        A catalogue name (``bipedlab models``), or the name of a model registered beside the catalogue
        (:func:`bipedlab.models.load` of a model file): it walks as its base
        (:func:`bipedlab.models.base_of`), with its base's defaults, controllers and gaits.
    controller : str
        A registered controller (:func:`controller_names`), or ``"auto"`` (the default): the
        model's (:data:`MODEL_DEFAULTS`; ``ct`` for the Tzafestas bipeds), resolved when the
        scenario is made (``Scenario().controller == "ct"``). :meth:`replace` keeps the
        resolved name: pass ``controller="auto"`` with a new model to resolve it again.
    bandwidth : float or "auto"
        lambda of K_P = lambda^2, K_D = 2 lambda (Tzafestas eq. (26)) for the tracking laws
        (not read by ``time-scaling`` and ``slotine-li``). ``"auto"`` (the default): the
        model's, 150 (sqrt(10) for Yang's biped: Yang's K_p = 10, K_v = 6.325).
    gait : str
        A registered gait, or ``"auto"``: the model's default gait if it walks the terrain,
        else the newest registered gait for the terrain and the model.
    uncertainty : float
        e of the plant perturbation (masses and inertias by factors in [1/(1+e), 1+e]).
    pattern : str
        Perturbation pattern (:data:`bipedlab.models.uncertainty.PATTERNS`).
    seed : int or None
        Seed of the random pattern and of any noise.
    terrain : str
        A registered terrain (:func:`terrain_names`: ``flat``, ``stairs`` ...).
    stair_height, stair_tread : float
        Stairs geometry in m (Tzafestas §4.3: 0.10 m rise). ``stair_tread`` ``"auto"`` (the
        default): the model's (:data:`MODEL_DEFAULTS`; :data:`DEFAULT_STAIR_TREAD`, Tzafestas's
        0.362 m, for the small biped; 0.533 m for ``tzafestas-human``, the tread its stair designs
        are tabulated at), resolved when the scenario is made, as ``controller`` is.
        ``stair_height`` may be negative (down) or a sequence, one rise per stair (a mixed
        staircase); the ``tzafestas-stairs`` gait walks only the rises its table holds
        (:mod:`bipedlab.gaits.stair_designs`).
    stair_count : int
    steps, duration
        Stop after this many steps or seconds (duration wins when both are given).
    mu : float, None or "auto"
        Friction coefficient of the contact monitor (None, or ``math.inf``, which is stored as
        None: infinite friction; ``--mu inf`` and ``mu = inf`` in a TOML file). ``"auto"`` (the
        default): the model's (0.66, Chevallereau §VI; None for Yang's biped, whose paper
        assumes the stance foot never slips), resolved when the scenario is made.
    control_period : float
        Sampling period of the controller in s (Tzafestas Table III: 2 ms). Local PD with the
        literal gains K_P = lambda^2, K_D = 2 lambda needs ~2e-5 s on these links
        (docs/reproductions/tzafestas.md). The RK4 substep is min(0.5 ms, control_period).
    controller_options, gait_options : dict
        Extra keyword arguments for the controller and gait factories (flat, plain values).
    terrain_options : dict
        Settings of the terrain that are not fields of their own
        (:mod:`bipedlab.terrain_registry`).
    """

    model: str = "tzafestas-small"
    controller: str = "auto"
    bandwidth: float | str = "auto"
    gait: str = "auto"
    uncertainty: float = 0.0
    pattern: str = "heavy"
    seed: int | None = None
    terrain: str = "flat"
    stair_height: float = 0.10
    stair_tread: float | str = "auto"
    stair_count: int = 10
    steps: int | None = 20
    duration: float | None = None
    mu: float | None | str = "auto"
    control_period: float = 0.002
    controller_options: Mapping = field(default_factory=dict)
    gait_options: Mapping = field(default_factory=dict)
    terrain_options: Mapping = field(default_factory=dict)

    def __post_init__(self):
        if not _models.known(self.model):
            own = _models.registered()
            own = f" (registered: {', '.join(own)})" if own else ""
            # A model file's path is what --model and a config's model take; a Scenario names the model
            # registered from it (D167: the path alone read as an unknown name).
            hint = (f"; a model file is read with bipedlab.models.load({self.model!r}), and the Scenario "
                    f"then names the model it registers (its name)"
                    if _models.files.is_model_file(self.model) else "")  # fmt: skip
            raise ValueError(f"unknown model {self.model!r}; known: {', '.join(_models.names())}{own}{hint}")
        # A model registered from a file walks as its base (bipedlab.models.base_of): its defaults,
        # controllers and gaits.
        defaults = MODEL_DEFAULTS.get(_models.base_of(self.model), {})
        if isinstance(self.stair_height, np.ndarray) and self.stair_height.ndim == 1:
            # numpy's rises (a random_staircase of one's own, np.full(...)) as a list's: "must be a
            # finite number, got array([...])" before D167
            object.__setattr__(self, "stair_height", self.stair_height.tolist())
        if isinstance(self.stair_height, list):  # one rise per stair, kept hashable
            object.__setattr__(self, "stair_height", tuple(self.stair_height))
        if self.controller == "auto":
            object.__setattr__(self, "controller", defaults.get("controller", "ct"))
        if isinstance(self.mu, str) and self.mu == "auto":
            object.__setattr__(self, "mu", defaults.get("mu", _DEFAULT_MU))
        if isinstance(self.stair_tread, str) and self.stair_tread == "auto":
            object.__setattr__(self, "stair_tread", defaults.get("stair_tread", DEFAULT_STAIR_TREAD))
        if isinstance(self.bandwidth, str) and self.bandwidth == "auto":
            object.__setattr__(self, "bandwidth", defaults.get("bandwidth", _DEFAULT_BANDWIDTH))
        if self.controller not in _CONTROLLERS:
            raise ValueError(
                f"unknown controller {self.controller!r}; known: auto, {', '.join(controller_names())}"
            )
        if self.gait != "auto" and self.gait not in _GAITS:
            raise ValueError(f"unknown gait {self.gait!r}; known: auto, {', '.join(gait_names())}")
        _terrains.get(self.terrain)  # unknown terrain: the known ones listed
        if isinstance(self.bandwidth, bool | str):
            # float() took "150" and True (lambda = 1) silently, and a law that squares lambda met the
            # string itself (path-tracking: "unsupported operand type(s) for **").
            raise ValueError(f"bandwidth must be a positive number or 'auto', got {self.bandwidth!r}")
        check.positive("bandwidth", self.bandwidth)
        for name in ("uncertainty", "duration", "mu", "control_period", "stair_tread"):
            # float() reads a bool and a number's text: mu=True walked at mu = 1, uncertainty=True at
            # 100 %, control_period=True at 1 s, mu="0.5" at 0.5 (review16; from_mapping refused them,
            # and D167 this constructor's bandwidth, steps and seed): the words from_mapping says
            value = getattr(self, name)
            if isinstance(value, bool | np.bool_ | str):
                raise ValueError(f"{name} must be a number, got {value!r}")
        check.nonnegative("uncertainty", self.uncertainty)
        if self.pattern not in _PATTERNS:
            raise ValueError(f"unknown pattern {self.pattern!r}; known: {', '.join(_PATTERNS)}")
        # A bool is an int to isinstance: steps=True walked one step and seed=True drew seed 1 (D167).
        def whole(v):
            return isinstance(v, int | np.integer) and not isinstance(v, bool)

        if self.seed is not None and (not whole(self.seed) or self.seed < 0):
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")
        if self.steps is not None and (not whole(self.steps) or self.steps < 1):
            raise ValueError(f"steps must be a positive integer, got {self.steps!r}")
        if self.duration is not None:
            check.positive("duration", self.duration)
        if self.steps is None and self.duration is None:
            raise ValueError("give steps or duration")
        if _is_infinite_friction(self.mu):  # --mu inf, mu = inf in TOML: the monitor's None
            object.__setattr__(self, "mu", None)
        if self.mu is not None:
            try:
                check.positive("mu", self.mu)
            except ValueError:  # "finite" would be wrong: inf is accepted, as infinite friction (D159)
                raise ValueError(f"mu must be a positive number (inf: infinite friction), got "
                                 f"{self.mu!r}") from None
        check.positive("control_period", self.control_period)
        for name in ("controller_options", "gait_options", "terrain_options"):
            value = getattr(self, name)
            if not isinstance(value, Mapping):
                raise ValueError(f"{name} must be a table of options, got {value!r}")
            object.__setattr__(self, name, dict(value))
        # The terrain's options validated and the terrain built once: a bad geometry is
        # refused here, naming the field, not at the first run.
        _terrains.build(self, _terrains.values(self))
        self._check_combination()

    def _check_combination(self) -> None:
        """Refuse a model / controller / gait / terrain that do not go together, naming them."""
        c_models, c_gaits, _ = controller_scope(self.controller)
        if c_models is not None and _models.base_of(self.model) not in c_models:
            raise ValueError(
                f"controller {self.controller!r} does not drive model {self.model!r} (it drives "
                f"{', '.join(c_models)}; for {self.model} {_controllers_for(self.model)})"
            )
        gait = self.gait_name()
        terrains = gait_terrains(gait)
        g_models = _GAIT_MODELS.get(gait)
        if g_models is not None and _models.base_of(self.model) not in g_models:
            raise ValueError(f"gait {gait!r} is for model {', '.join(g_models)}, not {self.model!r}")
        if self.terrain not in terrains:
            raise ValueError(
                f"model {self.model!r} with gait {gait!r} cannot walk on terrain {self.terrain!r} "
                f"(gait {gait!r} is for terrain {', '.join(terrains)})"
            )
        if c_gaits is not None and gait not in c_gaits:
            raise ValueError(
                f"controller {self.controller!r} tracks gait {', '.join(c_gaits)}, not {gait!r} "
                f"(model {self.model!r}, terrain {self.terrain!r})"
            )
        if self.duration is not None and gait == "tzafestas-stairs":
            # The stair gait walks one stair a step and designs no landing: the staircase is sized
            # by the steps (a uniform flight one stair more, a rise list its own length), so a walk
            # timed past its last stair ran off it and ended "slipped", and a rise list under a
            # duration was refused naming the default 20 steps the user never gave (D159).
            raise ValueError(
                f"duration {self.duration!r} on terrain 'stairs': the stair gait walks one stair per step "
                f"and designs no landing, so a stair walk is counted in steps (give steps, --steps N: a "
                f"uniform flight then has N + 1 stairs, a rise list at most its length), not a duration"
            )

    # -- plain data ---------------------------------------------------------------------------
    def _repr_html_(self) -> str:
        from .viz.notebook import scenario_html

        return scenario_html(self)

    @classmethod
    def fields(cls) -> list[str]:
        return list(_FIELDS)

    @classmethod
    def from_mapping(cls, data: Mapping) -> Scenario:
        """A scenario from a dict (a TOML table, a JSON object); unknown keys are errors.

        A key naming a registered terrain's option that is not a field (``slope``) goes into
        ``terrain_options``.
        """
        if not isinstance(data, Mapping):
            raise ValueError(f"a scenario must be a table of settings, got {type(data).__name__}")
        known = _FIELDS
        terrain_keys = [k for k in data if k not in known and k in _terrains.options()]
        if terrain_keys:
            data = dict(data)
            table = data.get("terrain_options") or {}
            if not isinstance(table, Mapping):
                raise ValueError(f"terrain_options must be a table of options, got {table!r}")
            table = dict(table)
            for key in terrain_keys:
                table[key] = data.pop(key)
            data["terrain_options"] = table
        for key in data:
            if key not in known:
                # every field, and the terrains' own options: "model, controller, ..." left the user
                # guessing at the key they meant (a sweep's [base]; D159)
                extra = ", ".join(sorted(set(_terrains.options()) - set(known)))
                raise ValueError(f"unknown scenario key {key!r}; accepted: {', '.join(known)}"
                                 + (f" (and a terrain's option: {extra})" if extra else ""))
        floats, ints = _FLOAT_FIELDS, _INT_FIELDS
        clean = {}
        for key, value in data.items():
            if key in ("mu", "bandwidth", "stair_tread") and value == "auto":
                pass
            elif key == "stair_height" and isinstance(value, list | tuple):
                value = tuple(value)  # a mixed staircase: one rise per stair (validated by the terrain)
            elif key in floats and value is not None:
                if isinstance(value, bool) or not isinstance(value, int | float):
                    hint = ""
                    if key == "stair_height" and isinstance(value, str) and "," in value:  # the flag's form
                        hint = f" (one rise per stair is a list: stair_height = [{value.replace(',', ', ')}])"
                    elif key == "mu" and isinstance(value, str) and value.strip().lower() == "inf":
                        hint = " (infinite friction is the bare number inf: mu = inf, unquoted in TOML)"
                    raise ValueError(f"{key} must be a number, got {value!r}{hint}")
                value = float(value)
            elif key in ints and value is not None:
                if isinstance(value, bool) or not isinstance(value, int):
                    raise ValueError(f"{key} must be an integer, got {value!r}")
            elif key not in _NUMBER_OR_TABLE_FIELDS:
                if not isinstance(value, str):
                    raise ValueError(f"{key} must be a string, got {value!r}")
            clean[key] = value
        return cls(**clean)

    def to_dict(self) -> dict:
        """The fields as a dict: :func:`dataclasses.asdict`'s result (the option tables and
        any containers in them deep-copied), without its recursion over the plain values
        (~40 -> ~5 us; a sweep writes one per row)."""
        out = {}
        for name in _FIELDS:
            v = getattr(self, name)
            out[name] = copy.deepcopy(v) if isinstance(v, dict | list | tuple) else v
        return out

    def replace(self, **changes) -> Scenario:
        """A copy with some fields changed (validated like a new scenario)."""
        return dataclasses.replace(self, **changes)

    # -- building blocks ----------------------------------------------------------------------
    def estimate(self):
        """The controller's model: the nominal catalogue model."""
        return _models.get(self.model)

    def plant(self):
        """The simulated robot: the nominal model perturbed at ``uncertainty`` (Tzafestas §4.4)."""
        from .models.uncertainty import perturb

        base = self.estimate()
        if self.uncertainty == 0.0:
            return base
        return perturb(base, self.uncertainty, pattern=self.pattern, seed=self.seed)

    def terrain_object(self):
        """The terrain (:mod:`bipedlab.terrain`) its registered factory builds."""
        return _terrains.build(self)

    def gait_name(self) -> str:
        """The gait: the named one, or for ``"auto"`` the model's default gait if it walks the
        terrain, else the newest registered gait for the terrain and the model."""
        if self.gait != "auto":
            return self.gait
        default = MODEL_DEFAULTS.get(_models.base_of(self.model), {}).get("gait")
        if default in _GAITS and self.terrain in gait_terrains(default):
            return default
        for name in reversed(list(_GAITS)):
            if self.terrain in gait_terrains(name) and _walks(name, self.model):
                return name
        own = {g: gait_terrains(g) for g in _GAITS if _walks(g, self.model)}
        walks = sorted(dict.fromkeys(t for terrains in own.values() for t in terrains))
        gaits = ", ".join(f"{g} ({'/'.join(t)})" for g, t in own.items()) or "none"
        raise ValueError(
            f"no registered gait walks model {self.model!r} on terrain {self.terrain!r} (it walks on: "
            f"{', '.join(walks) or 'nothing'}; its gaits: {gaits})"
        )

    def gait_plan(self, *, cache: bool = True) -> GaitPlan:
        """The gait's plan for this scenario's model, built once per key and then shared.

        The key is the gait, the model (its name and packed parameters) and every field of
        the scenario except ``uncertainty``, ``pattern`` and ``seed``, which choose the plant
        and not the reference (the controller and its gait see the nominal model). The plan's
        arrays are read-only. ``cache=False`` builds a fresh plan and leaves the cache alone.
        """
        if not cache:
            factory, model = self._gait_factory()
            return factory(model, self)
        return self._keyed_plan()[1]

    def _gait_factory(self) -> tuple:
        """(the gait's factory, the nominal model), the terrain checked."""
        name = self.gait_name()
        factory, terrains = _GAITS[name][0], gait_terrains(name)
        if self.terrain not in terrains:
            raise ValueError(f"gait {name!r} is for terrain {', '.join(terrains)}, not {self.terrain!r}")
        return factory, self.estimate()

    def _keyed_plan(self) -> tuple:
        """(the plan's cache key, the cached plan) of :meth:`gait_plan`."""
        factory, model = self._gait_factory()
        key = self._plan_key(self.gait_name(), model)
        return key, _cached(_PLANS, key, lambda: _read_only(factory(model, self)))

    def _plan_key(self, gait: str, model) -> tuple:
        return (gait, model.name, model.engine.packed(0).tobytes(), self._plan_fields())

    def _plan_fields(self) -> str:
        # The fields read directly (no dataclasses.asdict: it deep-copies, ~0.1 ms per run).
        items = []
        for f in dataclasses.fields(self):
            if f.name not in _PLANT_ONLY:
                v = getattr(self, f.name)
                items.append((f.name, sorted(v.items()) if isinstance(v, Mapping) else v))
        return repr(items)

    def build(self):
        """(plant, controller, simulate keyword arguments)."""
        key, plan = self._keyed_plan()
        ctrl = self._controller(plan, key)
        kwargs = dict(
            initial=(plan.theta0, plan.dtheta0),
            terrain=self.terrain_object(),
            steps=None if self.duration is not None else self.steps,
            duration=self.duration,
            mu=self.mu,
            seed=self.seed,
            control_period=self.control_period,
            substep=min(0.0005, self.control_period),
        )
        kwargs.update(plan.simulate)  # what the gait needs of the simulator (Yang's timed exchange)
        return self.plant(), ctrl, kwargs

    def _controller(self, plan: GaitPlan, plan_key: tuple):
        """The controller of this scenario. A built-in one (:data:`_CACHED_CONTROLLERS`) is
        built once per plan key (it depends on the nominal model, the plan and the fields of
        that key only) and then copied: a copy with its own arrays, as a fresh build (its
        internal state is rebound at every reset). A sweep over plants builds it once."""
        factory = _CONTROLLERS[self.controller][0]
        estimate = self.estimate()
        if factory not in _CACHED_CONTROLLERS:
            return factory(estimate, plan, self)
        proto = _cached(_BUILT, (self.controller, plan_key), lambda: factory(estimate, plan, self))
        return _own_copy(proto)

    def run(self, **simulate_options):
        """Simulate the scenario; extra keywords go to :func:`bipedlab.simulate`."""
        from .sim import simulate

        plant, ctrl, kwargs = self.build()
        kwargs.update(simulate_options)
        return simulate(plant, ctrl, **kwargs)


#: The field names in order, and the kinds from_mapping checks (computed once, not per run).
_FIELDS = tuple(f.name for f in dataclasses.fields(Scenario))
_FLOAT_FIELDS = frozenset(
    ("bandwidth", "uncertainty", "stair_height", "stair_tread", "duration", "mu", "control_period")
)
_INT_FIELDS = frozenset(("seed", "steps", "stair_count"))
_TABLE_FIELDS = frozenset(("controller_options", "gait_options", "terrain_options"))
_NUMBER_OR_TABLE_FIELDS = _FLOAT_FIELDS | _INT_FIELDS | _TABLE_FIELDS


def _controllers_for(model: str) -> str:
    base = _models.base_of(model)
    names = [c for c in _CONTROLLERS if controller_scope(c)[0] is None or base in controller_scope(c)[0]]
    return "use " + ", ".join(names) if names else "no registered controller drives it"


def _is_infinite_friction(mu) -> bool:
    """+inf as a friction coefficient: no friction limit, the contact monitor's ``mu=None``."""
    return isinstance(mu, float | int | np.floating) and not isinstance(mu, bool) and mu == float("inf")


def _walks(gait: str, model: str) -> bool:
    models = _GAIT_MODELS.get(gait)
    return models is None or _models.base_of(model) in models


def gait_terrains(gait: str) -> tuple:
    """The terrains a gait walks: those it was registered with, and those registered naming it
    (:func:`bipedlab.terrain_registry.register_terrain`'s ``gaits``)."""
    own = _GAITS[gait][1]
    return own + tuple(t for t in terrain_names() if t not in own and gait in _terrains.get(t).gaits)


def controller_scope(name: str) -> tuple:
    """(models it drives or None, gaits it tracks or None, whether it reads ``bandwidth``)."""
    return _CONTROLLER_SCOPE.get(name, _ANY_SCOPE)


# -- built-in registrations ---------------------------------------------------------------------
#: Posture-gait settings per catalogue model that walk 50 steps under CT (tests/test_controllers.py).
_POSTURE = {
    "tzafestas-small": dict(swing_time=0.3, rate=1.3),
    "tzafestas-human": dict(swing_time=0.35, rate=1.1),
}


def _posture(model, scenario: Scenario) -> GaitPlan:
    from .control.computed_torque import torso_vertical_outputs
    from .gaits.posture import posture_gait

    base = _models.base_of(model)
    if base not in _POSTURE:
        raise ValueError(f"gait 'posture' is for the 5-link bipeds {', '.join(_POSTURE)}, not {base!r}")
    opts = {**_POSTURE[base], **scenario.gait_options}
    blend = float(opts.pop("blend", 0.15))
    g = posture_gait(**opts)
    return GaitPlan(g.reference, g.theta0, g.dtheta0, torso_vertical_outputs(model), blend)


def _ct(estimate, plan: GaitPlan, scenario: Scenario):
    from .control.computed_torque import ComputedTorque

    return ComputedTorque(
        estimate,
        plan.reference,
        bandwidth=scenario.bandwidth,
        outputs=plan.outputs,
        blend=plan.blend,
        **scenario.controller_options,
    )


def _pd(estimate, plan: GaitPlan, scenario: Scenario):
    from .control.pd import JointPD

    opts = dict(scenario.controller_options)
    if plan.outputs is not None:
        # The gait's reference is for the outputs z = R_out theta (e.g. the torso angle in the
        # stance hip's row, Tzafestas eq. (59)); JointPD must track the same outputs.
        opts["outputs"] = plan.outputs
    return JointPD(estimate, plan.reference, bandwidth=scenario.bandwidth, **opts)


_TZAFESTAS_BIPEDS = ("tzafestas-small", "tzafestas-human")
register_gait(
    "posture", _posture, models=_TZAFESTAS_BIPEDS,
    description="straight stance leg, vertical torso, quintic swing",
)  # fmt: skip
register_controller(
    "ct", _ct, models=_TZAFESTAS_BIPEDS + ("yang-kneeless",),
    description="computed torque with the nominal model (Tzafestas §3.1)",
)  # fmt: skip
register_controller(
    "pd", _pd, models=_TZAFESTAS_BIPEDS,
    description="local decoupled PD (Tzafestas §4.2; the literal gains need control_period ~2e-5 s)",
)  # fmt: skip


def _smc(estimate, plan: GaitPlan, scenario: Scenario):
    """Sliding mode (Tzafestas §3.3, §4.4). ``controller_options`` may set the bounds the law
    assumes (e_m, e_I, e_l, e_d; Table III's 0.45, 0.45, 0.10, 0.20 by default), eta (30) and
    integral_fraction (None: integrate everywhere; §4.5's 0.5, 0.2)."""
    from .control.sliding_mode import SlidingMode

    return SlidingMode(
        estimate,
        plan.reference,
        bandwidth=scenario.bandwidth,
        outputs=plan.outputs,
        blend=plan.blend,
        **scenario.controller_options,
    )


register_controller(
    "smc", _smc, models=_TZAFESTAS_BIPEDS,
    description="sliding mode with the nominal model (Tzafestas §3.3, §4.4)",
)  # fmt: skip

#: The factories whose controllers Scenario.build copies from one built per plan key: built-in
#: compiled laws, functions of (the nominal model, the plan, the key's fields) only, whose
#: per-run state is the internal-state array that reset() rebinds.
_CACHED_CONTROLLERS = (_ct, _pd, _smc)


# -- Tzafestas's gaits (§4.1, §4.3; src/bipedlab/gaits/tzafestas.py) ----------------------------
#: Walking-gait settings per biped that walk 50 steps under CT at lambda = 150 within the contact
#: constraints (tests/test_tzafestas_gait.py). Both take q_h = 0.40, q_k = 0.30 rather than the
#: paper's 0.52: with it the small biped's trailing foot does not lift off at the impact, and the
#: human-sized one walks it only on the exact model and the light corner
#: (docs/reproductions/tzafestas.md).
TZAFESTAS_WALK = {
    "tzafestas-small": dict(
        q_h=0.40, q_k=0.30, step_time=0.4, swing_fraction=0.6, knee_fraction=0.6, knee_lift=0.7
    ),
    "tzafestas-human": dict(q_h=0.40, q_k=0.30, step_time=0.4, swing_fraction=0.6, knee_fraction=0.6),
}
#: Stair-gait settings per biped (rise and tread come from the scenario's terrain). The defaults of
#: stair_gait are the design for the small biped on 10 cm stairs of 0.362 m (gaits/tzafestas.py
#: STAIR_DESIGN); the human-sized biped is run with the same design and does not climb with it
#: (docs/reproductions/tzafestas.md).
TZAFESTAS_STAIRS = {
    "tzafestas-small": dict(),
    "tzafestas-human": dict(),
}


def _tzafestas_base(model, gait: str, table: dict) -> str:
    base = _models.base_of(model)  # a model of your own (bipedlab.models.load) walks as its base
    if base not in table:
        raise ValueError(f"gait {gait!r} is for the 5-link bipeds {', '.join(table)}, not {base!r}")
    if model.legs[0] != model.legs[1]:
        # The gait holds one touchdown posture and one swing for both legs (Tzafestas §4.1): with legs of
        # two builds it finds no touchdown, or walks a step and falls (measured on +-10-20 % copies).
        diff = [f"{s.name}.{k} {getattr(s, k):g} / {getattr(t, k):g}"
                for s, t in zip(*model.legs, strict=True)
                for k in ("mass", "length", "com", "inertia") if getattr(s, k) != getattr(t, k)]  # fmt: skip
        raise ValueError(f"gait {gait!r} walks a biped whose two legs are alike; {model.name}'s differ "
                         f"(leg0 / leg1: {', '.join(diff)})")  # fmt: skip
    return base


def _tzafestas(model, scenario: Scenario) -> GaitPlan:
    from .gaits.tzafestas import walking_gait

    base = _tzafestas_base(model, "tzafestas", TZAFESTAS_WALK)
    # The impact-consistent start (post-impact rates, static-reaction accelerations) relies on
    # the law applying the reference's accelerations through the model (CT, SMC). Local PD has
    # no feedforward: right after the impact the post-impact rates' centripetal terms would lift
    # the stance foot, so PD keeps the at-rest start, whose rate error brakes the knee.
    opts = {"post_impact_rates": scenario.controller != "pd"}
    return walking_gait(model, **{**TZAFESTAS_WALK[base], **opts, **scenario.gait_options})


def _tzafestas_stairs(model, scenario: Scenario) -> GaitPlan:
    from .gaits.stair_designs import staircase_gait

    base = _tzafestas_base(model, "tzafestas-stairs", TZAFESTAS_STAIRS)
    rise = scenario.stair_height
    rises = rise if isinstance(rise, tuple) else (rise,)
    if len(rises) > 1 and isinstance(scenario.steps, int) and scenario.steps > len(rises):
        raise ValueError(f"steps {scenario.steps} is more than the {len(rises)} stairs of stair_height: the "
                         f"stair gaits walk one stair per step and design no landing")  # fmt: skip
    # The design for each rise from the table (gaits/stair_designs.py): up in motion, down with a
    # held touchdown; a rise outside it is refused, naming the range and the limit; a list of
    # differing rises is planned step by step (mixed_staircase.mixed_staircase_gait).
    opts = {**TZAFESTAS_STAIRS[base], **scenario.gait_options}
    if opts.get("family") is not None and len(set(rises)) == 1:
        # the mixed planner's descent family (D170) plans a staircase step by step; a uniform flight walks
        # its own periodic design (a crouched start below -0.07 m, D92), whatever family is asked
        raise ValueError(f"gait_options.family = {opts['family']!r} plans a staircase of differing rises; "
                         f"this one is a uniform flight of {rises[0]:g} m (every stair that rise), which "
                         f"walks its own design: leave the family out")  # fmt: skip
    if opts.pop("robust_design", False):  # the design searched with the 45 % corners (D49, D71)
        from .gaits.stair_envelope import robust_staircase_gait

        if opts:
            raise ValueError(f"robust_design takes no other gait option, got {', '.join(sorted(opts))}")
        return robust_staircase_gait(model, rises, scenario.stair_tread)
    if opts.pop("landing_feedback", False):
        from .gaits.landing import scenario_landing_gait

        return scenario_landing_gait(model, rises, scenario.stair_tread, opts)
    try:
        return staircase_gait(model, rises, scenario.stair_tread, **opts)
    except ValueError as e:
        raise _at_walk_mu(e, scenario.mu) from None


def _at_walk_mu(error: ValueError, mu) -> ValueError:
    """``error`` with this walk's friction beside the stair table's where the words name the table's
    (``"... beyond tzafestas-small at mu = 0.66 (...)"``): the designs are searched and walk-verified at
    :data:`~bipedlab.gaits.stair_designs.MU` and walked at any mu unchanged, so at ``--mu 1`` the range
    named is still theirs (D113)."""
    from .gaits.stair_designs import MU
    from .planning import PlanRefused

    words = str(error)
    if type(error) not in (ValueError, PlanRefused) or mu == MU or f" at mu = {MU:g} (" not in words:
        return error
    walk = "inf" if mu is None else f"{mu:g}"
    return type(error)(f"{words} (the stair designs are searched and walk-verified at mu = {MU:g}; this "
                       f"walk's mu = {walk} walks the same designs)")  # fmt: skip


register_gait(
    "tzafestas", _tzafestas, terrains=("flat",), models=tuple(TZAFESTAS_WALK),
    description="Tzafestas §4.1: held touchdown posture (eq. (60)-(61)), vertical torso, starting step",
)  # fmt: skip
register_gait(
    "tzafestas-stairs", _tzafestas_stairs, terrains=("stairs",), models=tuple(TZAFESTAS_STAIRS),
    description="Tzafestas §4.3: one stair per step, raised swing hip falling back before contact",
)  # fmt: skip

# RABBIT's and Yang's gaits and controllers (Chevallereau et al. 2004, Yang): bipedlab/walkers.py.
from . import walkers as _walkers  # noqa: E402,F401  (registers them)

# The step planner's ramp terrain and gait (bipedlab/planning/walk.py).
from .planning import walk as _planned_walk  # noqa: E402

_planned_walk._register()
# The compass gait's passive walk down a ramp (McGeer 1990; Goswami et al. 1998): bipedlab/passive.py.
from . import passive as _passive  # noqa: E402,F401  (registers it)
