"""How the compiled core is built: the one extension of every ``_csrc/*.c`` (D27, D38).

Read by ``setup.py`` (``pip install``, ``pip wheel``) by path, without importing bipedlab (the
build environment has no numpy), and by ``python -m bipedlab._build`` for a checkout run from
its sources (``PYTHONPATH=src``), which builds the library in place after regenerating the
ctypes signatures ``_csig.py`` from the headers (:func:`write_signatures`). Standard library
and setuptools only.

Flags: ``-O3 -fno-math-errno`` (glibc's sin and cos need no errno), FMA contraction allowed
(``-ffp-contract=fast``: numba contracts too) and no other fast-math liberty, so NaN and
infinities keep their IEEE meaning; link-time optimisation (``-flto``) and, on Linux,
``-fno-semantic-interposition``, so that the loop inlines the leaves' small functions across
files as numba inlines them into ``advance`` (W1 measured the same speed as numba's with them,
D38). ``-march=native`` for a build on the machine that runs it
(FMA instructions exist only there); a portable build (``BIPEDLAB_PORTABLE=1``, set for the
wheels by ``[tool.cibuildwheel]``) leaves it out.
"""

from __future__ import annotations

import os
import platform
import re
import sys
from pathlib import Path

#: The package's importable name of the library (``bipedlab/_ccore_lib.<abi suffix>``).
NAME = "bipedlab._ccore_lib"
CSRC = Path(__file__).resolve().parent / "_csrc"


def flags() -> list[str]:
    """The compiler's flags for this platform and build (GCC and clang alike; MSVC on Windows).

    MSVC: ``/O2``; ``/fp:precise``, IEEE semantics (its default, written out: never
    ``/fp:fast``); no contraction into FMAs (MSVC 2022 contracts only under ``/fp:contract``,
    and x64 code without ``/arch:AVX2`` has no FMA instructions: a Windows build rounds like a
    portable one, and agrees with numba to rounding, not bit for bit); ``/GL``, whole-program
    optimisation (MSVC's ``-flto``), which obliges the link to ``/LTCG`` (:func:`link_flags`;
    without it link.exe restarts itself with ``/LTCG`` and a warning). MSVC has no VLAs: the
    sources take ``_alloca`` there (``STACK`` in kernels.c and module.c).
    """
    if sys.platform == "win32":
        return ["/O2", "/fp:precise", "/GL"]
    out = ["-O3", "-fno-math-errno", "-ffp-contract=fast", "-std=gnu99", "-flto"]
    if sys.platform.startswith("linux"):
        # The link-time optimisation's partitions compiled in parallel, one job per core (GCC's
        # -flto=auto; plain -flto compiles its 4 partitions one after another, ~14 s of the
        # install's ~16 s of C build on one core): the same partitions, so the same library,
        # byte for byte (D61). clang takes -flto=auto as -flto.
        out[out.index("-flto")] = "-flto=auto"
        # ELF: let GCC inline the exported functions into their callers (without it an
        # exported function of a -fPIC library may be interposed, so is never inlined; the
        # leaves' angle addition and derivative are exported for the tests and Engine.K).
        out.append("-fno-semantic-interposition")
    if os.environ.get("BIPEDLAB_PORTABLE", "") in ("", "0"):
        # This CPU's instructions (FMA among them). On 64-bit ARM the option is -mcpu=native:
        # clang (Apple's included) refuses -march=native there, GCC takes both.
        arm = platform.machine().lower() in ("arm64", "aarch64")
        out.append("-mcpu=native" if arm else "-march=native")
    return out


def link_flags() -> list[str]:
    """The linker's: link-time optimisation with the compile flags (GCC and clang), so that the
    loop (core.c) inlines the leaves' small functions (terrain height, angle addition, the
    foot point) across files, as numba inlines them into ``advance``."""
    if sys.platform == "win32":
        return ["/LTCG"]
    return flags()  # -flto among them: the link optimises with the compile's flags


#: A prototype in a header: ``[BL_EXPORT] (void|int|double) bl_name(arguments);`` (a
#: ``static inline`` function has a body, not a ``;``, and is not one).
_PROTO = re.compile(r"^(?:BL_EXPORT\s+)?(void|int|double)\s+(bl_\w+)\s*\(([^;{)]*)\)\s*;", re.M)
#: The ctypes letter of a C type: "p" any pointer, "i" int, "d" double, "" void.
_KINDS = {"void": "", "int": "i", "double": "d"}


def prototypes() -> dict[str, tuple[str, str]]:
    """``{name: (return, arguments)}`` of every ``bl_*`` function the headers declare, each
    type one letter of :data:`_KINDS` (``"p"`` for a pointer): what the ctypes declarations
    (``_csig.py``) are generated from. A prototype declared twice must agree; a type that
    is none of these is an error (extend ``_KINDS``, and ``_ccore``'s map, first)."""
    out: dict[str, tuple[str, str]] = {}
    for h in sorted(CSRC.glob("*.h")):
        text = re.sub(r"/\*.*?\*/", " ", h.read_text(), flags=re.S)
        for ret, name, args in _PROTO.findall(text):
            kinds = ""
            for arg in (a.strip() for a in " ".join(args.split()).split(",")):
                if "*" in arg:
                    kinds += "p"
                    continue
                ctype = " ".join(w for w in arg.split()[:-1] if w != "const")
                if ctype not in _KINDS or ctype == "void":
                    raise ValueError(f"{h.name}: {name}: argument {arg!r} has no ctypes kind")
                kinds += _KINDS[ctype]
            sig = (_KINDS[ret], kinds)
            if out.setdefault(name, sig) != sig:
                raise ValueError(f"{h.name}: {name} declared twice with different types")
    return dict(sorted(out.items()))


def exported() -> list[str]:
    """The ``bl_*`` functions the headers declare (not the ``static inline`` ones): the
    symbols a Windows DLL must export for ctypes to find them (elsewhere every non-static
    symbol is visible)."""
    return list(prototypes())


#: The generated ctypes declarations (read by ``bipedlab._ccore``).
SIGNATURES = CSRC.parent / "_csig.py"


def signatures_source() -> str:
    """The text of :data:`SIGNATURES`, generated from the headers (:func:`prototypes`)."""
    lines = [
        '"""The ctypes signatures of the compiled core\'s ``bl_*`` functions, generated from the',
        "headers ``_csrc/*.h`` by ``bipedlab._build`` (``python -m bipedlab._build``, which builds",
        "the library and rewrites this file; tests/test_c_interface.py regenerates it and compares): do",
        'not edit.',
        "",
        '``SIGNATURES[name] = (return, arguments)``, one letter per type: ``p`` a pointer, ``i``',
        '``int``, ``d`` ``double``; an empty return is ``void``.',
        '"""',
        "",
        "SIGNATURES = {",
    ]
    lines += [f'    "{name}": ("{ret}", "{args}"),' for name, (ret, args) in prototypes().items()]
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_signatures() -> bool:
    """Rewrite :data:`SIGNATURES` from the headers; whether it changed."""
    text = signatures_source()
    if SIGNATURES.is_file() and SIGNATURES.read_text() == text:
        return False
    SIGNATURES.write_text(text)
    return True


def extension(root: Path, optional: bool = True):
    """The setuptools Extension; ``root`` is the project directory (sources relative to it).
    ``optional``: a failed build only warns (an install without a compiler)."""
    from setuptools import Extension

    sources = sorted(str(p.relative_to(root)).replace(os.sep, "/") for p in CSRC.glob("*.c"))
    return Extension(
        NAME,
        sources=sources,
        include_dirs=[str(CSRC.relative_to(root)).replace(os.sep, "/")],
        extra_compile_args=flags(),
        extra_link_args=link_flags(),
        libraries=[] if sys.platform == "win32" else ["m"],
        depends=sorted(str(p.relative_to(root)).replace(os.sep, "/") for p in CSRC.glob("*.h")),
        export_symbols=exported(),
        optional=optional,
    )


def build_inplace() -> Path:
    """Build the library next to this file (for a ``PYTHONPATH=src`` checkout); its path."""
    from setuptools import Distribution

    root = CSRC.parent.parent.parent
    cwd = os.getcwd()
    os.chdir(root)
    try:
        dist = Distribution(
            {"name": "bipedlab", "ext_modules": [extension(root, optional=False)], "package_dir": {"": "src"}}
        )
        cmd = dist.get_command_obj("build_ext")
        cmd.inplace = 1
        cmd.force = 1  # flags may have changed with no source newer than the library
        cmd.ensure_finalized()
        cmd.run()
        return Path(cmd.get_ext_fullpath(NAME)).resolve()
    finally:
        os.chdir(cwd)


if __name__ == "__main__":
    if write_signatures():
        print(f"rewrote {SIGNATURES.name} from the headers")
    print(build_inplace())
