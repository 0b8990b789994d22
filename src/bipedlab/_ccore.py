"""The compiled core's loader: the C library built at install, or numba when there is none.

``setup.py`` builds every ``_csrc/*.c`` into one shared library inside the package
(``bipedlab/_ccore_lib.<abi>.so``, see :mod:`bipedlab._build`); this module loads it with
:mod:`ctypes` and wraps its ``bl_*`` functions with the signatures of the numba functions they
port (``sim._core.drive``, ``split_log``, the kernels ``Engine.K`` calls), their prototypes
generated from the C headers (``_csig.py``, by :func:`bipedlab._build.prototypes`). ctypes for
the loop: its C side needs no Python API, and the per-call cost (a few microseconds of
argument conversion) is paid once per run by a built-in controller, and once per sample by a
Python controller, whose own call costs more. The Engine's calls, where those microseconds
would be most of each call, are the same library's own Python functions (``_csrc/module.c``,
:func:`engine_calls`: the buffer protocol, ``Python.h`` only, nothing of numpy's C API; D42).

Which core runs: ``BIPEDLAB_CORE=c`` (the library, an error if it is missing),
``BIPEDLAB_CORE=numba`` (the numba functions, compiled on first use), unset: the library when
present, else numba, with one warning saying so (a source install without a C compiler).
"""

from __future__ import annotations

import ctypes
import importlib.machinery
import os
import threading
import warnings
import weakref
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve().parent
_F64 = np.dtype(np.float64)
_I64 = np.dtype(np.int64)

#: The environment variable that forces a core.
ENV = "BIPEDLAB_CORE"

_lib = None
_tried = False
_warned = False


def library_path() -> Path | None:
    """The built library's file in the package, or None."""
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        p = _HERE / f"_ccore_lib{suffix}"
        if p.exists():
            return p
    return None


def choice() -> str:
    """``"c"`` or ``"numba"``: the core this process runs (see the module notes)."""
    want = os.environ.get(ENV, "").strip().lower()
    if want not in ("", "c", "numba"):
        raise ValueError(f"{ENV} must be 'c' or 'numba', got {os.environ[ENV]!r}")
    if want == "numba":
        return "numba"
    if load() is not None:
        return "c"
    if want == "c":
        raise RuntimeError(
            f"{ENV}=c but the compiled core is not built (no bipedlab/_ccore_lib* in {_HERE}): "
            "reinstall with a C compiler (pip install -e .), or build it in place with "
            "`python -m bipedlab._build`"
        )
    global _warned
    if not _warned:
        _warned = True
        warnings.warn(
            "bipedlab: the compiled core is not built (no C compiler at install?); running on numba, "
            "whose first walk compiles for about two minutes. Reinstall with a C compiler, or set "
            f"{ENV}=numba to silence this.",
            RuntimeWarning,
            stacklevel=3,
        )
    return "numba"


def use_c() -> bool:
    """Whether the C core runs in this process."""
    return choice() == "c"


def load():
    """The ctypes library with its prototypes declared, or None when it is not built."""
    global _lib, _tried
    if _tried:
        return _lib
    _tried = True
    path = library_path()
    if path is None:
        return None
    csrc = _HERE / "_csrc"
    if (_HERE.parent.parent / "setup.py").is_file() and csrc.is_dir():  # a checkout: is the library current?
        built = path.stat().st_mtime
        newer = [p.name for p in csrc.iterdir() if p.suffix in (".c", ".h") and p.stat().st_mtime > built]
        if newer:
            warnings.warn(
                f"bipedlab: the compiled core {path.name} is older than its sources "
                f"({', '.join(sorted(newer))}); rebuild: `python -m bipedlab._build` or pip install -e .",
                RuntimeWarning,
                stacklevel=3,
            )
    lib = ctypes.CDLL(str(path))
    _declare(lib)
    _lib = lib
    return lib


_c_char = ctypes.c_char
_addressof = ctypes.addressof
_P = ctypes.c_void_p
_I = ctypes.c_int
_D = ctypes.c_double


#: The ctypes type of each letter of the generated signatures (``_csig.py``).
_KIND = {"p": _P, "i": _I, "d": _D, "": None}


def _declare(lib) -> None:
    """argtypes and restype of every ``bl_*`` function the headers declare, from their one
    declaration: the headers themselves, through the generated ``_csig.SIGNATURES``
    (``bipedlab._build.prototypes``; a test regenerates it and compares)."""
    from ._csig import SIGNATURES

    for name, (res, args) in SIGNATURES.items():
        f = getattr(lib, name, None)
        if f is None:  # declared, not built (a stale library: load() has warned)
            continue
        f.restype = _KIND[res]
        f.argtypes = [_KIND[a] for a in args]


def _ptr(a, name: str, dtype=_F64) -> int:
    """The address of a C-contiguous array of ``dtype`` (what the C side indexes flat); a
    TypeError naming the argument otherwise (the C side has no bounds or stride checks)."""
    if type(a) is np.ndarray and (a.dtype is dtype or a.dtype == dtype):
        fl = a.flags
        if fl.c_contiguous:
            if fl.writeable and a.size:
                return _addressof(_c_char.from_buffer(a))  # ~3x faster than a.ctypes.data
            return _readonly_address(a)
    ok = isinstance(a, np.ndarray)
    got = f"{a.dtype}, contiguous={a.flags.c_contiguous}" if ok else type(a).__name__
    raise TypeError(f"compiled core: {name} must be a C-contiguous {dtype} numpy array, got {got}")


_READONLY: dict = {}


def _readonly_address(a) -> int:
    """A read-only (or empty) array's address, kept by identity: the engine's packed models
    and the terrain's tables are read-only and passed at every call; ``a.ctypes.data`` costs
    ~1.5 us. Weak references: a freed array's entry is never reused for another."""
    hit = _READONLY.get(id(a))
    if hit is not None and hit[0]() is a:
        return hit[1]
    addr = a.ctypes.data
    if len(_READONLY) > 512:
        _READONLY.clear()
    _READONLY[id(a)] = (weakref.ref(a), addr)
    return addr


def _addr(a) -> int:
    """The address of a C-contiguous float64 array the caller has checked."""
    if a.flags.writeable and a.size:
        return _addressof(_c_char.from_buffer(a))
    return _readonly_address(a)


def _cols(a) -> int:
    return a.shape[1] if a.ndim == 2 else 1


# -- the loop (sim/_core.py) ---------------------------------------------------------------


_DRIVE_NAMES = (
    "Ps", "T", "RL", "O", "LIM", "X", "Lg", "Ev", "Im", "cp", "cs", "rp", "noise_meas", "noise_tau", "ext",
    "meas", "scratch",
)  # fmt: skip
_last = threading.local()


#: control._laws.EXTERNAL (a Python controller, which re-enters bl_drive every sample);
#: tests/test_sim_caches.py checks it equal.
_EXTERNAL = 3


def _drive_args(arrays, kind):
    """bl_drive's arguments for these arrays: their addresses and sizes (checked)."""
    Ps, T, RL, O, LIM, X, Lg, Ev, Im, cp, cs, rp, nm, nt, ext, meas, scratch = arrays
    p = [_ptr(a, name) for a, name in zip(arrays, _DRIVE_NAMES, strict=True)]
    return (
        p[0], Ps.shape[1], p[1], p[2], p[3], p[4], p[5], p[6], Lg.shape[1], Lg.shape[0], p[7], Ev.shape[1],
        Ev.shape[0], p[8], Im.shape[1], Im.shape[0], int(kind), p[9], cp.shape[0], p[10], cs.shape[0], p[11],
        p[12], _cols(nm), nm.shape[0], p[13], _cols(nt), p[14], p[15], p[16], scratch.shape[0],
    )  # fmt: skip


def drive(Ps, T, RL, O, LIM, X, Lg, Ev, Im, kind, cp, cs, rp, noise_meas, noise_tau, ext, meas, scratch):
    """``sim._core.drive`` in C: the same arguments, the same return codes.

    The arrays' addresses are kept from the previous call of this thread while the same array
    objects come back (a Python controller's run calls once per sample with the same buffers):
    reading an address costs ~1.5 us per array, 17 arrays per call. Weak references, so that
    the cache keeps no run's buffers alive. (An array resized in place, ``ndarray.resize``,
    would keep a stale address: the buffers are grown by concatenation, as ever.)"""
    arrays = (Ps, T, RL, O, LIM, X, Lg, Ev, Im, cp, cs, rp, noise_meas, noise_tau, ext, meas, scratch)
    if kind != _EXTERNAL:
        # A compiled law's run calls once (again only when a buffer filled, with new buffers):
        # nothing to keep (17 weak references, ~10 us in the loop's wake, D62).
        return _lib.bl_drive(*_drive_args(arrays, kind))
    last = getattr(_last, "drive", None)
    if last is not None and last[1] == kind:
        for ref, a in zip(last[0], arrays):  # noqa: B905 - both of _DRIVE_NAMES' length
            if ref() is not a:
                break
        else:
            return _lib.bl_drive(*last[2])
    args = _drive_args(arrays, kind)
    _last.drive = (tuple(weakref.ref(a) for a in arrays), kind, args)
    return _lib.bl_drive(*args)


def split_log(rows, n, n_in, t, stance, step, foot, reaction, theta, dtheta, tau, qd, dqd, e, internal):
    """``sim._core.split_log`` in C (stance and step as int64)."""
    if rows.shape[0] == 0:
        return
    _lib.bl_split_log(
        _ptr(rows, "rows"), rows.shape[1], rows.shape[0], int(n), int(n_in), _ptr(t, "t"),
        _ptr(stance, "stance", _I64), _ptr(step, "step", _I64), _ptr(foot, "foot"),
        _ptr(reaction, "reaction"),
        _ptr(theta, "theta"), _ptr(dtheta, "dtheta"), _ptr(tau, "tau"), _ptr(qd, "qd"), _ptr(dqd, "dqd"),
        _ptr(e, "e"), _ptr(internal, "internal"), internal.shape[1],
    )  # fmt: skip


def rk4_step(P, x, tau, h, n, xout, W, s, c, D, acc, s0, c0):
    """``sim._core.rk4_step`` in C."""
    return bool(_lib.bl_rk4_step(
        _ptr(P, "P"), _ptr(x, "x"), _ptr(tau, "tau"), float(h), int(n), _ptr(xout, "xout"), _ptr(W, "W"),
        W.shape[1], _ptr(s, "s"), _ptr(c, "c"), _ptr(D, "D"), D.shape[1], _ptr(acc, "acc"), _ptr(s0, "s0"),
        _ptr(c0, "c0"),
    ))  # fmt: skip


def dopri_step(P, x, tau, h, n, rtol, atol, xout, W, s, c, D, acc):
    """``sim._core.dopri_step`` in C: (ok, error norm)."""
    err = ctypes.c_double()
    ok = _lib.bl_dopri_step(
        _ptr(P, "P"), _ptr(x, "x"), _ptr(tau, "tau"), float(h), int(n), float(rtol), float(atol),
        _ptr(xout, "xout"), _ptr(W, "W"), W.shape[1], _ptr(s, "s"), _ptr(c, "c"), _ptr(D, "D"), D.shape[1],
        _ptr(acc, "acc"), ctypes.byref(err),
    )  # fmt: skip
    return bool(ok), err.value


# -- the kernels Engine.K calls (dynamics/kernels.py), on the leaf's C ------------------------


class Kernels:
    """``dynamics.kernels``' functions that :class:`~bipedlab.dynamics.engine.Engine` calls
    through ``self.K``, with the same names and arguments, on the C kernels (no compile)."""

    def __init__(self, lib):
        self._lib = lib

    def trig_into(self, theta, s, c):
        self._lib.bl_trig_into(_ptr(theta, "theta"), theta.shape[0], _ptr(s, "s"), _ptr(c, "c"))

    def mass_matrix_into(self, P, s, c, D):
        self._lib.bl_mass_matrix_into(_ptr(P, "P"), _ptr(s, "s"), _ptr(c, "c"), _ptr(D, "D"), D.shape[1])

    def bias_into(self, P, s, c, dtheta, out):
        self._lib.bl_bias_into(
            _ptr(P, "P"), _ptr(s, "s"), _ptr(c, "c"), _ptr(dtheta, "dtheta"), _ptr(out, "out")
        )

    def gravity_into(self, P, s, out):
        self._lib.bl_gravity_into(_ptr(P, "P"), _ptr(s, "s"), _ptr(out, "out"))

    def coriolis_into(self, P, s, c, dtheta, C):
        self._lib.bl_coriolis_into(
            _ptr(P, "P"), _ptr(s, "s"), _ptr(c, "c"), _ptr(dtheta, "dtheta"), _ptr(C, "C"), C.shape[1]
        )

    def forward_dynamics_into(self, P, theta, dtheta, tau, out, s, c, D):
        return bool(self._lib.bl_forward_dynamics_into(
            _ptr(P, "P"), _ptr(theta, "theta"), _ptr(dtheta, "dtheta"), _ptr(tau, "tau"), _ptr(out, "out"),
            _ptr(s, "s"), _ptr(c, "c"), _ptr(D, "D"), D.shape[1],
        ))  # fmt: skip

    def forward_dynamics_generalized_into(self, P, theta, dtheta, force, out, s, c, D):
        return bool(self._lib.bl_forward_dynamics_generalized_into(
            _ptr(P, "P"), _ptr(theta, "theta"), _ptr(dtheta, "dtheta"), _ptr(force, "force"),
            _ptr(out, "out"), _ptr(s, "s"), _ptr(c, "c"), _ptr(D, "D"), D.shape[1],
        ))  # fmt: skip

    def flight_mass_matrix_into(self, P, s, c, Da):
        self._lib.bl_flight_mass_matrix_into(
            _ptr(P, "P"), _ptr(s, "s"), _ptr(c, "c"), _ptr(Da, "Da"), Da.shape[1]
        )

    def flight_bias_into(self, P, s, c, dtheta, out):
        self._lib.bl_flight_bias_into(
            _ptr(P, "P"), _ptr(s, "s"), _ptr(c, "c"), _ptr(dtheta, "dtheta"), _ptr(out, "out")
        )

    def impact(self, P, theta, dtheta):
        n = int(P[0])
        dtp, imp, vb = np.empty(n), np.empty(2), np.empty(2)
        ok = self._lib.bl_impact(
            _ptr(P, "P"),
            _ptr(theta, "theta"),
            _ptr(dtheta, "dtheta"),
            _ptr(dtp, "dtp"),
            _ptr(imp, "imp"),
            _ptr(vb, "vb"),
        )
        return dtp, imp, vb, bool(ok)

    def ground_reaction_into(self, P, s, c, dtheta, ddtheta, out):
        self._lib.bl_ground_reaction_into(
            _ptr(P, "P"),
            _ptr(s, "s"),
            _ptr(c, "c"),
            _ptr(dtheta, "dtheta"),
            _ptr(ddtheta, "ddtheta"),
            _ptr(out, "out"),
        )

    def regressor_into(self, P, cols, s, c, dtheta, ddtheta, Y):
        self._lib.bl_regressor_into(
            _ptr(P, "P"), _ptr(cols, "cols", _I64), cols.shape[1], cols.shape[0], _ptr(s, "s"), _ptr(c, "c"),
            _ptr(dtheta, "dtheta"), _ptr(ddtheta, "ddtheta"), _ptr(Y, "Y"), Y.shape[1],
        )  # fmt: skip

    def forward_dynamics_batch(self, P, theta, dtheta, tau, out):
        self._lib.bl_forward_dynamics_batch(
            _ptr(P, "P"), _ptr(theta, "theta"), theta.shape[1], theta.shape[0], _ptr(dtheta, "dtheta"),
            dtheta.shape[1], _ptr(tau, "tau"), tau.shape[1], _ptr(out, "out"), out.shape[1],
        )  # fmt: skip

    def mass_matrix_batch(self, P, theta, out):
        self._lib.bl_mass_matrix_batch(_ptr(P, "P"), _ptr(theta, "theta"), theta.shape[1], theta.shape[0],
                                       _ptr(out, "out"))  # fmt: skip

    def bias_batch(self, P, theta, dtheta, out):
        self._lib.bl_bias_batch(
            _ptr(P, "P"), _ptr(theta, "theta"), theta.shape[1], theta.shape[0], _ptr(dtheta, "dtheta"),
            dtheta.shape[1], _ptr(out, "out"), out.shape[1],
        )  # fmt: skip

    def impact_batch(self, P, theta, dtheta, dtp, imp, vb):
        self._lib.bl_impact_batch(
            _ptr(P, "P"), _ptr(theta, "theta"), theta.shape[1], theta.shape[0], _ptr(dtheta, "dtheta"),
            dtheta.shape[1], _ptr(dtp, "dtheta_plus"), dtp.shape[1], _ptr(imp, "impulse"), imp.shape[1],
            _ptr(vb, "base_velocity"), vb.shape[1],
        )  # fmt: skip


def _control_law(kind, cp, cs, rp, meas, n, tau, qd, dqd, e, wk):
    """``control._laws.control_law`` in C."""
    _lib.bl_control_law(
        int(kind), _ptr(cp, "cp"), cp.shape[0], _ptr(cs, "cs"), _ptr(rp, "rp"), _ptr(meas, "meas"), int(n),
        _ptr(tau, "tau"), _ptr(qd, "qd"), _ptr(dqd, "dqd"), _ptr(e, "e"), _ptr(wk, "wk"),
    )  # fmt: skip


def control_law():
    """The control law that runs (a built-in controller's ``compute`` from Python): C's when
    the core is built, so that a built-in law called from Python gives the loop's own torques
    bit for bit; else numba's."""
    if use_c():
        return _control_law
    from .control._laws import control_law as numba_law

    return numba_law


def _reference_eval(rp, t, step, q, dq, ddq):
    """``gaits.reference.reference_eval`` in C."""
    f = _lib.bl_reference_eval
    f(_ptr(rp, "rp"), float(t), int(step), _ptr(q, "q"), _ptr(dq, "dq"), _ptr(ddq, "ddq"))


def reference_eval():
    """The reference evaluator that runs: C's when the core is built, else numba's
    (``gaits.reference.reference_eval``, compiled on first use)."""
    if use_c():
        return _reference_eval
    from .gaits.reference import reference_eval as numba_eval

    return numba_eval


def _reference_eval_at(rp, t, step, x, q, dq, ddq):
    """``gaits.reference.reference_eval_at`` in C."""
    f = _lib.bl_reference_eval_at
    f(_ptr(rp, "rp"), float(t), int(step), float(x), _ptr(q, "q"), _ptr(dq, "dq"), _ptr(ddq, "ddq"))


def reference_eval_at():
    """:func:`reference_eval` with the stance foot's position (landing feedback): C's or numba's."""
    if use_c():
        return _reference_eval_at
    from .gaits.reference import reference_eval_at as numba_eval

    return numba_eval


def terrain_height():
    """``terrain.terrain_height(T, x)`` that runs: C's when the core is built, else numba's."""
    if use_c():
        f = _lib.bl_terrain_height
        return lambda T, x: f(_ptr(T, "T"), float(x))
    from .terrain import terrain_height as numba_height

    return numba_height


def terrain_slope():
    """``terrain.terrain_slope(T, x)`` that runs: C's when the core is built, else numba's."""
    if use_c():
        f = _lib.bl_terrain_slope
        return lambda T, x: f(_ptr(T, "T"), float(x))
    from .terrain import terrain_slope as numba_slope

    return numba_slope


_kernels = None
_engine_calls = None

#: The Engine's calls that the extension module defines (``_csrc/module.c``).
ENGINE_CALLS = (
    "mass_matrix", "bias", "gravity", "coriolis", "forward_dynamics", "forward_dynamics_generalized",
    "flight_mass_matrix", "flight_bias", "impact", "ground_reaction", "regressor", "forward_dynamics_batch",
    "mass_matrix_batch", "bias_batch", "impact_batch",
)  # fmt: skip


def engine_calls():
    """The extension module whose METH_FASTCALL functions serve
    :class:`~bipedlab.dynamics.engine.Engine` (the same library imported as a module, its
    arrays read through the buffer protocol: ~0.3 us a call where ctypes costs several), or
    None under numba or for a library built before them (a stale build: rebuild it)."""
    global _engine_calls
    if not use_c():
        return None
    if _engine_calls is None:
        import importlib

        mod = importlib.import_module(__package__ + "._ccore_lib")
        _engine_calls = mod if all(hasattr(mod, f) for f in ENGINE_CALLS) else False
    return _engine_calls or None


def kernels():
    """The C-backed kernel object (:class:`Kernels`), or None under numba."""
    global _kernels
    if not use_c():
        return None
    if _kernels is None:
        _kernels = Kernels(_lib)
    return _kernels
