"""The terrain registry: a terrain name -> how to build it from a scenario, and its options.

A terrain of :class:`bipedlab.scenario.Scenario` (``terrain = "stairs"``) is looked up here,
as gaits and controllers are in their registries, so that a new terrain is one
:func:`register_terrain` call: ``Scenario``, :meth:`Scenario.run`, the config files, the
sweeps and ``bipedlab walk`` (its options and ``--help``) then accept it with no other edit.

The interface:

``register_terrain(name, factory, options=(...), description="...", gaits=(...))``

``factory(values, scenario) -> AbstractTerrain``
    Builds the terrain (:mod:`bipedlab.terrain`). ``values`` maps each of the terrain's
    option names to its validated value; ``scenario`` is the whole scenario (for anything
    else, e.g. the model's leg length). It must depend only on these. It is called when the
    scenario is made (so that a bad geometry is refused at the boundary, naming the field) and
    at every run; it should be cheap (a few microseconds for the built-in terrains).

:class:`TerrainOption` ``(name, default, parse=float, check=None, help="", flag=None)``
    One setting of the terrain. Its value comes from

    * the :class:`Scenario` field of that name when there is one (``stair_height``,
      ``stair_tread``, ``stair_count``: the stairs' options, kept as fields for
      compatibility). Such a field is validated by every terrain that declares it, whatever
      the scenario's terrain (a bad ``stair_height`` is refused on flat ground too);
    * otherwise the key of ``Scenario.terrain_options`` (a flat table), ``default`` when
      absent. ``terrain_options`` may hold only the options of the scenario's terrain. In a
      config file or a sweep's ``[base]`` the key may also be written at the top level
      (``slope = 0.05``); a sweep axis varies it as ``terrain_options.KEY``.

    ``check(value) -> value`` validates (and may convert) a value, raising ValueError that
    names the option and the value (see :mod:`bipedlab._validation`). ``parse(text)`` turns
    the command-line text into a value (a ValueError becomes a one-line usage error naming
    the flag); ``flag`` is the option of ``bipedlab walk`` (default ``--`` + the name with
    dashes). Two terrains may share an option (same name): the CLI shows it once, with the
    first registration's parse, help and flag.

``gaits``
    Registered gaits (:func:`bipedlab.scenario.register_gait`) that walk this terrain besides
    those whose own ``terrains`` list it: a new terrain on which an existing gait can walk
    (a bumpy floor for the flat-ground gaits) needs no edit of the gait's registration. A
    scenario on a terrain that no gait of its model walks is refused when it is made.

An example: :func:`register_terrain`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from . import _validation as check

__all__ = [
    "TerrainOption",
    "TerrainSpec",
    "register_terrain",
    "unregister_terrain",
    "terrain_names",
    "get",
    "options",
    "values",
    "build",
]


@dataclass(frozen=True)
class TerrainOption:
    """One setting of a registered terrain (see the module docstring).

    Attributes
    ----------
    name : str
        A :class:`~bipedlab.scenario.Scenario` field, or a key of ``terrain_options``.
    default : object
        The value when a ``terrain_options`` key is absent (a field has its own default).
    parse : callable
        Command-line text -> value (default ``float``).
    check : callable or None
        value -> validated value; raises ValueError naming the option and the value.
    help : str
        One line for ``bipedlab walk --help``.
    flag : str or None
        The command-line option (default ``--`` + ``name`` with dashes).
    """

    name: str
    default: object = None
    parse: Callable = float
    check: Callable | None = None
    help: str = ""
    flag: str | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"a terrain option's name must be an identifier, got {self.name!r}")
        if self.flag is None:
            object.__setattr__(self, "flag", "--" + self.name.replace("_", "-"))

    def validate(self, value):
        """The option's value after its check (which raises a ValueError naming the field)."""
        return self.check(value) if self.check is not None else value


@dataclass(frozen=True)
class TerrainSpec:
    """A registered terrain: its factory, options and description."""

    name: str
    factory: Callable
    options: tuple
    description: str = ""
    gaits: tuple = ()


_TERRAINS: dict[str, TerrainSpec] = {}


def register_terrain(
    name: str,
    factory: Callable,
    *,
    options: Sequence[TerrainOption] = (),
    description: str = "",
    gaits: Sequence[str] = (),
) -> None:
    """Make a terrain available by name (see the module docstring for the interface).

    Registering an existing name replaces it (its options and checks included).

    Examples
    --------
    A ramp of constant grade, as a user height function (the planner's ``slope`` terrain is
    registered the same way):

    >>> from bipedlab.terrain import HeightFunction
    >>> from bipedlab import _validation as check
    >>> register_terrain(
    ...     "ramp", lambda v, s: HeightFunction(lambda x: v["grade"] * x.clip(0.0), 0.0, 5.0),
    ...     options=[TerrainOption("grade", 0.05, check=lambda g: check.finite("grade", g))],
    ...     description="a ramp from x = 0", gaits=("tzafestas",))
    >>> from bipedlab.scenario import Scenario
    >>> s = Scenario(terrain="ramp", terrain_options={"grade": 0.1})
    >>> round(s.terrain_object().height(2.0), 6), s.gait_name()
    (0.2, 'tzafestas')
    >>> Scenario(terrain="ramp", terrain_options={"grde": 0.1})
    Traceback (most recent call last):
    ...
    ValueError: terrain_options key 'grde' is not an option of terrain 'ramp' (its options there: grade)
    >>> unregister_terrain("ramp")
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"a terrain needs a name, got {name!r}")
    if not callable(factory):
        raise ValueError(f"terrain {name!r}: factory must be callable, got {factory!r}")
    opts = tuple(options)
    for opt in opts:
        if not isinstance(opt, TerrainOption):
            raise ValueError(f"terrain {name!r}: options must be TerrainOption, got {opt!r}")
    if isinstance(gaits, str):
        gaits = (gaits,)
    _TERRAINS[name] = TerrainSpec(name, factory, opts, description, tuple(gaits))


def unregister_terrain(name: str) -> None:
    """Remove a registered terrain (tests, examples)."""
    _TERRAINS.pop(name, None)


def terrain_names() -> list[str]:
    """Names of the registered terrains (:func:`register_terrain`), in registration order."""
    return list(_TERRAINS)


def get(name: str) -> TerrainSpec:
    """The registered terrain ``name``; ValueError listing the known ones."""
    spec = _TERRAINS.get(name) if isinstance(name, str) else None
    if spec is None:
        raise ValueError(f"unknown terrain {name!r}; known: {', '.join(_TERRAINS)}")
    return spec


def options() -> dict[str, TerrainOption]:
    """Every registered terrain's options by name (the first registration of a shared name)."""
    out: dict[str, TerrainOption] = {}
    for spec in _TERRAINS.values():
        for opt in spec.options:
            out.setdefault(opt.name, opt)
    return out


def owners(option: str) -> list[str]:
    """The terrains that have an option of that name."""
    return [s.name for s in _TERRAINS.values() if any(o.name == option for o in s.options)]


def values(scenario) -> dict:
    """The validated option values of the scenario's terrain (and a check of every terrain's
    option that is a scenario field). Raises ValueError naming the option or key."""
    fields = set(type(scenario).fields())
    for spec in _TERRAINS.values():
        for opt in spec.options:
            if opt.name in fields:
                opt.validate(getattr(scenario, opt.name))
    spec = get(scenario.terrain)
    table = scenario.terrain_options
    own = {o.name for o in spec.options}
    for key in table:
        if key not in own or key in fields:
            accepted = ", ".join(sorted(own - fields)) or "none"
            raise ValueError(
                f"terrain_options key {key!r} is not an option of terrain {spec.name!r} "
                f"(its options there: {accepted})"
            )
    out = {}
    for opt in spec.options:
        raw = getattr(scenario, opt.name) if opt.name in fields else table.get(opt.name, opt.default)
        out[opt.name] = opt.validate(raw)
    return out


def build(scenario, values_: Mapping | None = None):
    """The scenario's terrain object (:mod:`bipedlab.terrain`)."""
    from .terrain import AbstractTerrain

    spec = get(scenario.terrain)
    ground = spec.factory(dict(values(scenario) if values_ is None else values_), scenario)
    if not isinstance(ground, AbstractTerrain):
        # A factory that returned None walked level ground silently (the simulator's default), and
        # one that returned a number was refused by the simulator, far from the registration.
        raise ValueError(f"terrain {spec.name!r}: its factory returned {type(ground).__name__} {ground!r}, "
                         "not a terrain (bipedlab.terrain: Flat, Stairs, Staircase, Slope, "
                         "HeightFunction)")  # fmt: skip
    return ground


# -- the built-in terrains ----------------------------------------------------------------------
def _flat(values, scenario):
    from .terrain import Flat

    return Flat()


def _stairs(values, scenario):
    from .terrain import Staircase, Stairs

    rise, tread, count = values["stair_height"], values["stair_tread"], values["stair_count"]
    count = flight_count(rise, count, getattr(scenario, "steps", None))
    if isinstance(rise, tuple) or rise < 0.0:  # a mixed staircase, or stairs down
        rises = rise if isinstance(rise, tuple) else (rise,) * count
        return Staircase(rises=rises, tread=tread, start=0.2)
    return Stairs(rise=rise, tread=tread, count=count)


def flight_count(rise, count, steps):
    """The stairs a flight of ``count`` has under a walk of ``steps`` steps: the stair gaits walk one
    stair per step and design no landing, so a uniform flight has at least one stair per step of the
    walk, and one more (a rise list is the staircase as given: ``count`` is returned unused)."""
    if not isinstance(rise, tuple) and isinstance(steps, int) and steps >= count:
        return steps + 1
    return count


def _nonzero_rise(field, value):
    import numpy as np

    if isinstance(value, bool | np.bool_):  # float(True) is a 1 m rise, refused as "not a stair" (review16)
        raise ValueError(f"{field} must be a rise (m), got {value!r}")
    h = check.finite(field, value)
    if h == 0.0:
        raise ValueError(f"{field} must be a nonzero finite number (up positive, down negative), "
                         f"got {value!r} (level ground: terrain 'flat', --terrain flat)")
    return h


def stair_height(value):
    """A stair rise (m, nonzero: up positive, down negative), or a sequence of them, one per stair.

    Returns a float, or a tuple of floats for two or more rises.
    """
    if isinstance(value, str):  # float() would read "0.05" and refuse "0.05,0.06" as not a number
        raise ValueError(f"stair_height must be a rise or a list of rises (m), got the text {value!r} "
                         "(a list in Python: [0.05, 0.06]; terrain_registry.parse_rises reads the command "
                         "line's '0.05,0.06')")  # fmt: skip
    if isinstance(value, list | tuple):
        rises = tuple(_nonzero_rise(f"stair_height[{k}]", v) for k, v in enumerate(value))
        if not rises:
            raise ValueError("stair_height must hold at least one rise, got an empty list")
        return rises if len(rises) > 1 else rises[0]
    return _nonzero_rise("stair_height", value)


def parse_rises(text):
    """``--stair-height`` text: one rise, or a comma-separated list (a mixed staircase)."""
    parts = [p.strip() for p in str(text).split(",")]
    rises = []
    for k, part in enumerate(parts):
        try:
            rises.append(float(part))
        except ValueError:
            what = "is empty" if not part else f"is {part!r}, not a number"
            where = f"entry {k + 1} of {len(parts)}" if len(parts) > 1 else "the rise"
            raise ValueError(f"expected a rise or comma-separated rises (m), got {text!r}: {where} "
                             f"{what}") from None  # fmt: skip
    rises = tuple(rises)
    return rises if len(rises) > 1 else rises[0]


def _count(value):
    import numpy as np

    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ValueError(f"stair_count must be a positive integer, got {value!r}")
    return int(value)


register_terrain("flat", _flat, description="level ground at height 0")
register_terrain(
    "stairs",
    _stairs,
    options=[
        TerrainOption("stair_height", 0.10, parse=parse_rises, check=stair_height,
                      help="stair rise, m (default 0.10, Tzafestas §4.3); negative: down; a comma-separated "
                           "list: one rise per stair (a mixed staircase, walked stair by stair by "
                           "default)"),
        TerrainOption("stair_tread", 0.362, check=lambda v: check.positive("stair_tread", v),
                      help="stair depth, m (default: the model's; 0.362, 0.533 for tzafestas-human)"),
        TerrainOption("stair_count", 10, parse=int, check=_count,
                      help="number of stairs (default 10; a uniform flight has at least one more than the "
                           "walk's steps)"),
    ],
    description="a flight of stairs after 0.2 m of level ground (Tzafestas §4.3), up, down or mixed",
)  # fmt: skip
