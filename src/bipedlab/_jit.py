"""numba's decorators, applied when numba is first imported, so that ``import bipedlab`` does not.

The simulation loop runs on the C core (docs/compiled-core.md); numba is its fallback
(``BIPEDLAB_CORE=numba``) and the compiler of a few tools off the default path. Importing numba
costs about 0.4 s, more than the rest of ``import bipedlab``, so the compiled modules take
their decorators from here: ``njit`` and ``intrinsic`` return a stand-in (:class:`Lazy`) that
holds the Python function and the options, and the numba names that modules read at compile
time (``types``, ``prange``, ...) are stand-ins too (:class:`LazyName`).

The first use of any of them imports numba (a call, or an attribute of a dispatcher such as
``signatures``). Whoever imports numba first, this package or not, triggers the same step,
:func:`activate`, from an import hook (:class:`_NumbaWatch`):

1. the compile notice and the inliner's copy (``_numba_cache``, ``_numba_inline``) are
   installed, as they were at import before;
2. every stand-in made so far gets its numba object, made with the same decorator and the
   same options, in the order the decorators ran;
3. every reference to a stand-in in a loaded module's namespace (and in tuples there, and in
   the closure cells of the compiled functions) is replaced by that object.

numba reads a compiled function's globals when it compiles the function, which is after (3):
it sees its dispatchers exactly as when the decorators were numba's, so inlining
(``inline="always"``), the disk cache (keyed by the same Python function's file, name and
line) and the machine code are those of before. From then on ``njit`` is numba's own. If
numba is already imported when this module is, everything is numba's from the start.
"""

from __future__ import annotations

import functools
import importlib
import sys
import threading
import warnings

__all__ = ["Lazy", "LazyName", "activate", "active", "intrinsic", "njit", "numba_version"]

_lock = threading.RLock()
_active = False
_pending: list[Lazy] = []


class Lazy:
    """A numba-decorated function whose decorator has not run yet (see the module notes).

    Calling it, or reading an attribute of the dispatcher (``signatures``, ``inspect_types``,
    ...), imports numba, which makes every stand-in's numba object (:func:`activate`).
    ``py_func`` is the Python function itself and needs no numba.
    """

    __slots__ = ("py_func", "_decorator", "_args", "_kwargs", "_target", "__dict__", "__weakref__")

    def __init__(self, py_func, decorator: str, args: tuple, kwargs: dict):
        self.py_func = py_func
        self._decorator = decorator
        self._args = args
        self._kwargs = kwargs
        self._target = None
        functools.update_wrapper(self, py_func, updated=())

    def _make(self):
        """The numba object (numba imported: called from :func:`activate`)."""
        if self._target is None:
            self._target = _apply(self._decorator, self.py_func, self._args, self._kwargs)
        return self._target

    def dispatcher(self):
        """The numba object, numba imported and every stand-in made first."""
        if self._target is None:
            activate()
        return self._target

    def __call__(self, *args, **kwargs):
        return self.dispatcher()(*args, **kwargs)

    def __getattr__(self, name):
        if name.startswith("__"):  # copy, pickle, inspect, doctest probes: not the dispatcher's
            raise AttributeError(name)
        return getattr(self.dispatcher(), name)

    def __reduce__(self):
        # By name only where the name leads back to this very stand-in (a module-level function,
        # numba not imported yet: the receiver's module makes its own, no numba needed). A
        # closure's (qualname with ``<locals>``) would not load, and a re-decoration of another
        # module's function (sim/_core.py's inlined terrain_height) would load as the other
        # module's, without its options: those pickle by value, numba's own form (the Python
        # function and the options), as the dispatchers did before the stand-ins.
        try:
            named = _by_name(self.py_func.__module__, self.py_func.__qualname__) is self
        except (AttributeError, ImportError):
            named = False
        if named:
            return (_by_name, (self.py_func.__module__, self.py_func.__qualname__))
        return self.dispatcher().__reduce__()

    def __repr__(self):
        return f"<bipedlab lazy {self._decorator} {self.py_func.__module__}.{self.py_func.__qualname__}>"


def _by_name(module: str, qualname: str):
    obj = importlib.import_module(module)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return obj


class LazyName:
    """A name from numba (a module, or an attribute of one), imported on first use."""

    __slots__ = ("_module", "_attr", "_target")

    def __init__(self, module: str, attr: str | None = None):
        self._module = module
        self._attr = attr
        self._target = None

    def resolve(self):
        """The named object (imports numba, hence :func:`activate`)."""
        if self._target is None:
            obj = importlib.import_module(self._module)
            self._target = obj if self._attr is None else getattr(obj, self._attr)
        return self._target

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.resolve(), name)

    def __call__(self, *args, **kwargs):
        return self.resolve()(*args, **kwargs)

    def __repr__(self):
        return f"<bipedlab lazy name {self._module}{'.' + self._attr if self._attr else ''}>"


def _decorator(kind: str, args: tuple, kwargs: dict):
    """numba's ``njit(...)``/``intrinsic(...)`` call forms: bare on a function, or with options."""
    if len(args) == 1 and not kwargs and callable(args[0]):  # a signature string is not callable
        return _wrap(kind, args[0], (), {})
    return lambda func: _wrap(kind, func, args, kwargs)


def _wrap(kind: str, func, args: tuple, kwargs: dict):
    with _lock:
        if _active:
            return _apply(kind, func, args, kwargs)
        lazy = Lazy(func, kind, args, kwargs)
        _pending.append(lazy)
        return lazy


def _apply(kind: str, func, args: tuple, kwargs: dict):
    """numba's decorator ``kind`` applied to ``func`` with the options given (numba imported)."""
    decorate = _numba_decorator(kind)
    if args or kwargs:
        decorate = decorate(*args, **kwargs)
    return decorate(func)  # no options: numba's bare form (``@njit``), as the module wrote it


def _numba_decorator(kind: str):
    if kind == "njit":
        import numba

        return numba.njit
    from numba.extending import intrinsic as numba_intrinsic

    return numba_intrinsic


def njit(*args, **kwargs):
    """``numba.njit``, applied when numba is first imported (see the module notes)."""
    return _decorator("njit", args, kwargs)


def intrinsic(*args, **kwargs):
    """``numba.extending.intrinsic``, applied when numba is first imported."""
    return _decorator("intrinsic", args, kwargs)


#: The numba names the compiled modules read (at compile time, or from Python).
numba = LazyName("numba")
prange = LazyName("numba", "prange")
types = LazyName("numba.core.types")
cgutils = LazyName("numba.core.cgutils")
make_array = LazyName("numba.np.arrayobj", "make_array")
populate_array = LazyName("numba.np.arrayobj", "populate_array")


def numba_version() -> str:
    """numba's version, without importing numba when it is not imported yet (provenance)."""
    if "numba" in sys.modules:
        return sys.modules["numba"].__version__
    from importlib.metadata import version

    return version("numba")


def active() -> bool:
    """Whether numba is imported and every stand-in has its numba object."""
    return _active


def _real(value, made: dict):
    """``value`` with its stand-ins replaced (tuples rebuilt), or ``value`` itself.

    Exact type checks, never ``isinstance``: that reads ``value.__class__``, which some other
    libraries' lazy objects compute and raise from (Django's settings before configuration),
    and the namespaces searched are every loaded module's.
    """
    kind = type(value)
    if kind is Lazy:
        return value._make()
    if kind is LazyName:
        return value.resolve()
    if kind is tuple and value:
        key = id(value)
        if key not in made:
            items = tuple(_real(v, made) for v in value)
            made[key] = items if any(a is not b for a, b in zip(items, value, strict=True)) else value
        return made[key]
    return value


def _replace_references() -> None:
    """Swap every stand-in in loaded modules' namespaces and in the compiled functions'
    closures for its numba object, so that numba, reading globals at compile time, sees its own."""
    made: dict = {}
    for module in list(sys.modules.values()):
        try:  # the instance's own __dict__: a lazy module's __getattribute__ would load it
            namespace = object.__getattribute__(module, "__dict__")
        except Exception:  # no namespace (slots), or a proxy that refuses: nothing of ours there
            continue
        if type(namespace) is not dict:
            continue
        try:
            items = list(namespace.items())
        except RuntimeError:  # a namespace changing under us (another thread importing)
            continue
        for name, value in items:
            kind = type(value)
            if kind is Lazy or kind is LazyName or kind is tuple:  # exact types: see _real
                real = _real(value, made)
                if real is not value:
                    namespace[name] = real
    for lazy in _pending:
        for cell in lazy.py_func.__closure__ or ():
            try:
                value = cell.cell_contents
            except ValueError:  # an empty cell
                continue
            real = _real(value, made)
            if real is not value:
                cell.cell_contents = real


def activate() -> None:
    """Import numba and give every stand-in its numba object (see the module notes)."""
    global _active
    if _active:
        return
    import numba  # noqa: F401  (the watch calls back here once numba is in; a second call returns)

    with _lock:
        if _active:
            return
        # importlib, not import statements: this module is read by every compiled module, and an
        # import statement would make the cache's own modules sources of their compiled code
        importlib.import_module("bipedlab._numba_cache").install_compile_notice()
        importlib.import_module("bipedlab._numba_inline").install()
        for lazy in _pending:
            lazy._make()
        _replace_references()
        _active = True
        _pending.clear()


class _NumbaWatch:
    """A meta-path finder that only watches: once ``numba`` has executed, :func:`activate`.

    numba's spec comes from the finders after this one, in their order (``PathFinder``, or one
    that an application bundler or an editable install put on ``sys.meta_path``), so numba is
    found where it would be without the watch.
    """

    def find_spec(self, name, path=None, target=None):
        if name != "numba":
            return None
        spec = None
        for finder in list(sys.meta_path):
            find = getattr(finder, "find_spec", None)
            if finder is self or find is None:
                continue
            spec = find(name, path, target)
            if spec is not None:
                break
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        execute = spec.loader.exec_module

        def exec_module(module):
            if module.__name__ != "numba":  # a loader that loads other modules too (one for all)
                return execute(module)
            execute(module)
            _unwatch()
            try:
                activate()
            except Exception as exc:  # a bipedlab bug must not break numba's import
                # the stand-ins stay; the first one called runs activate() again and raises
                warnings.warn(f"bipedlab could not swap in numba's dispatchers at numba's import: "
                              f"{type(exc).__name__}: {exc}", RuntimeWarning, stacklevel=2)

        try:
            spec.loader.exec_module = exec_module
        except (AttributeError, TypeError):  # a loader that takes no attributes: unwatched
            pass  # (the stand-ins still make their numba objects when first used)
        return spec


_watch = _NumbaWatch()


def _unwatch() -> None:
    try:
        sys.meta_path.remove(_watch)
    except ValueError:
        pass


if "numba" in sys.modules:
    activate()
else:
    sys.meta_path.insert(0, _watch)
