"""Build and load the leaf C sources of the compiled core (src/bipedlab/_csrc: kernels, laws,
reference, terrain) for the tests that compare them with their numba originals.

The sources are compiled as the package build compiles them (``-O3 -fno-math-errno``, no
fast-math) into a shared library in a temporary directory and loaded with ctypes. The argument
types come from the headers' prototypes themselves, so a header that disagrees with its source
fails to load or to match here, not silently.
"""

from __future__ import annotations

import ctypes
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np

CSRC = Path(__file__).resolve().parents[1] / "src" / "bipedlab" / "_csrc"
LEAF = ("kernels", "reference", "terrain", "laws")
FLAGS = ("-O3", "-fno-math-errno", "-std=c99", "-Wall", "-Wextra", "-Wno-unused-parameter")

_CTYPES = {"double": ctypes.c_double, "int": ctypes.c_int, "void": None}
_PROTO = re.compile(r"^(void|int|double)\s+(bl_\w+)\(([^;{]*?)\);", re.M | re.S)


def compiler() -> str | None:
    """The C compiler: $CC when set (``CC=clang``, as the package build reads it), else the
    system's (cc, gcc or clang), or None."""
    for name in (os.environ.get("CC", "").strip(), "cc", "gcc", "clang"):
        if not name:
            continue
        path = shutil.which(name)
        if path:
            return path
    return None


def prototypes() -> dict:
    """{name: (return type, [argument types])} of every bl_ function the leaf headers declare."""
    out = {}
    for mod in LEAF:
        text = re.sub(r"/\*.*?\*/", "", (CSRC / f"{mod}.h").read_text(), flags=re.S)
        for ret, name, args in _PROTO.findall(text):
            types = []
            for arg in " ".join(args.split()).split(","):
                arg = arg.strip()
                if "*" in arg:
                    types.append(ctypes.c_void_p)
                else:
                    types.append(_CTYPES[arg.rsplit(" ", 1)[0].replace("const ", "")])
            out[name] = (_CTYPES[ret], types)
    return out


def build(directory: Path) -> tuple[Path, dict]:
    """Compile the leaf sources into ``directory``/libbl_leaf.so; (its path, timings)."""
    cc = compiler()
    lib = Path(directory) / "libbl_leaf.so"
    cmd = [cc, *FLAGS, "-shared", "-fPIC", *(str(CSRC / f"{m}.c") for m in LEAF), "-o", str(lib), "-lm"]
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return lib, {"wall_s": wall, "cpu_s": cpu, "command": " ".join(cmd)}


class Leaf:
    """The loaded library; ``leaf.name(*args)`` calls ``bl_name`` with numpy arrays passed by
    pointer (float64 or int64, C-contiguous: checked) and Python numbers by value."""

    def __init__(self, path: Path):
        self.lib = ctypes.CDLL(str(path))
        self.protos = prototypes()
        for name, (ret, args) in self.protos.items():
            fn = getattr(self.lib, name)
            fn.restype = ret
            fn.argtypes = args

    def __getattr__(self, name):
        fn = getattr(self.lib, "bl_" + name)

        def call(*args):
            conv = []
            for a in args:
                if isinstance(a, np.ndarray):
                    if not a.flags.c_contiguous or a.dtype not in (np.float64, np.int64):
                        raise TypeError(
                            f"bl_{name}: arrays must be C-contiguous float64 or int64, not {a.dtype}"
                        )
                    conv.append(a.ctypes.data)
                else:
                    conv.append(a)
            return fn(*conv)

        return call
