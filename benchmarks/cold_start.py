"""The first walk and the first sweep from a fresh copy of the sources (issue 19's targets).

Copies the working tree's files (tracked and untracked-but-not-ignored: what a fresh clone
plus the uncommitted edits would hold, without any ``__pycache__``, so numba's cache is
empty), then times, each in its own process:

1. ``pip install -e .`` into a fresh venv (``--venv``; it downloads nothing new only if pip's
   cache holds the wheels, and takes minutes: off by default, the copy then runs on this
   interpreter with ``PYTHONPATH`` pointing at it);
   Without ``--venv``, the C core is built in the copy as the install would
   (``python -m bipedlab._build``), and timed; ``--numba`` runs the numba core instead;
2. the first ``bipedlab walk --steps 10 --no-animation`` (cold: every compiled function of
   the scalar loop compiles and is cached in the copy);
3. the same walk again (warm: the cache serves it);
4. the first sweep: 64 W1-like runs (tzafestas-small, computed torque, the Tzafestas gait,
   10 steps, 8 uncertainty levels × 8 random plants) through ``bipedlab sweep`` in-process
   (``--workers 0``), lanes on (the sweeps' default): the lane loop's compile on top of the
   walk's.

Then, the copy warm (built, its cache filled), each ``--repeat`` times (default 5), the median:

5. ``python -c "import bipedlab"``: the import alone (numba is not imported by it, nor by a
   walk on the C core: ``bipedlab._jit``; the line after says whether that holds);
6. the README's first command, ``bipedlab walk`` on its defaults (20 steps, the figures and
   the animation: the first result a user sees).

Each line gives wall time and CPU time (user + system of the child, ``getrusage``). On the
shared 2-core machines wall time moves with the other agents' load; CPU time much less.
``--rev REV`` times the sources of a git revision instead of the working tree (the figures
before a change: ``--rev main``).

Usage::

    python benchmarks/cold_start.py            # steps 2-4 on this interpreter
    python benchmarks/cold_start.py --venv     # and step 1
    python benchmarks/cold_start.py --no-sweep --json out.json
    python benchmarks/cold_start.py --no-sweep --rev main   # the same, on main's sources
"""

from __future__ import annotations

import argparse
import io
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

SWEEP = """\
[sweep]
name = "cold-start"
seed = 19
draws = 8
lanes = true

[base]
model = "tzafestas-small"
controller = "ct"
gait = "tzafestas"
pattern = "random"
steps = 10

[[axes]]
name = "uncertainty"
linspace = [0.05, 0.3, 8]
"""


def copy_sources(dest: Path, rev: str | None = None) -> None:
    """Copy the tree's tracked and untracked-not-ignored files (no caches, no build outputs),
    or, given ``rev``, the files of that git revision."""
    if rev is not None:
        dest.mkdir(parents=True)
        archive = subprocess.run(["git", "archive", "--format=tar", rev], cwd=ROOT, check=True,
                                 capture_output=True).stdout
        with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
            tar.extractall(dest, filter="data")
        return
    out = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT, check=True, capture_output=True,
    ).stdout.decode()
    for rel in filter(None, out.split("\0")):
        src = ROOT / rel
        if not src.is_file():  # deleted in the working tree
            continue
        dst = dest / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dst)


def _measure(label: str, cmd: list[str], env: dict, cwd: Path) -> tuple[float, float, str]:
    """Run ``cmd`` once: its wall time, CPU time (this process's children, before and after)
    and stderr; a failure stops the benchmark with the command's output."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - w0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-4000:] + proc.stderr[-4000:])
        raise SystemExit(f"{label}: exit {proc.returncode}")
    return wall, (r1.ru_utime + r1.ru_stime) - (r0.ru_utime + r0.ru_stime), proc.stderr


def timed(label: str, cmd: list[str], env: dict, cwd: Path, results: list) -> None:
    """Run ``cmd`` once and record its wall and CPU time (:func:`_measure`)."""
    wall, cpu, stderr = _measure(label, cmd, env, cwd)
    results.append({"what": label, "wall_s": wall, "cpu_s": cpu, "stderr": stderr.strip()[-500:]})
    print(f"{label:<44s} wall {wall:7.1f} s   CPU {cpu:7.1f} s", flush=True)


def repeated(label: str, cmd: list[str], env: dict, cwd: Path, results: list, times: int) -> None:
    """:func:`_measure` ``times`` times; the line and the record give the medians."""
    runs = [_measure(label, cmd, env, cwd)[:2] for _ in range(times)]
    wall = statistics.median(w for w, _ in runs)
    cpu = statistics.median(c for _, c in runs)
    results.append({"what": label, "wall_s": wall, "cpu_s": cpu, "runs": runs})
    print(f"{label:<44s} wall {wall:7.2f} s   CPU {cpu:7.2f} s   (median of {times})", flush=True)


#: Which heavy modules a process has imported: after ``import bipedlab``, and after a walk.
PROBE = """\
import sys
import bipedlab
heavy = ("numba", "llvmlite", "matplotlib")
print("import bipedlab:", [m for m in heavy if m in sys.modules])
from bipedlab.cli import main
rc = main(["walk", "--steps", "2", "--no-animation", "--quiet", "--out", sys.argv[1]])
print("a 2-step walk:", [m for m in heavy[:2] if m in sys.modules])
"""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--venv", action="store_true", help="also time pip install -e . into a fresh venv")
    ap.add_argument("--no-sweep", action="store_true", help="skip the first sweep (the lane compile)")
    ap.add_argument("--numba", action="store_true", help="the numba core (BIPEDLAB_CORE=numba), no C build")
    ap.add_argument("--keep", help="make the copy here and keep it (default: a temporary directory)")
    ap.add_argument("--json", help="write the figures here")
    ap.add_argument("--repeat", type=int, default=5, help="runs of the warm import and README walk (median)")
    ap.add_argument("--rev", help="time this git revision's sources instead of the working tree")
    args = ap.parse_args(argv)

    tmp = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bipedlab-cold-"))
    tree = tmp / "bipedlab"
    if tree.exists():
        raise SystemExit(f"{tree} exists: give --keep a fresh directory")
    copy_sources(tree, args.rev)
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_") and k != "PYTHONPATH"}
    env["MPLBACKEND"] = "Agg"
    env["BIPEDLAB_COMPILE_NOTICE"] = "1"  # the one line the first compile prints, recorded below
    results: list = []
    try:
        if args.venv:
            venv = tmp / "venv"
            timed("python -m venv", [sys.executable, "-m", "venv", str(venv)], env, tmp, results)
            py = str(venv / "bin" / "python")
            timed("pip install -e .", [py, "-m", "pip", "install", "-q", "-e", str(tree)], env, tmp, results)
        else:
            py = sys.executable
            env["PYTHONPATH"] = str(tree / "src")
            if not args.numba:
                # What `pip install -e .` compiles: the C core, in place (bipedlab._build).
                timed("build the compiled core (C)", [py, "-m", "bipedlab._build"], env, tree, results)
        if args.numba:
            env["BIPEDLAB_CORE"] = "numba"
        walk = [py, "-m", "bipedlab.cli", "walk", "--steps", "10", "--no-animation", "--quiet"]
        timed("first walk (cold)", walk + ["--out", str(tmp / "walk1")], env, tmp, results)
        timed("second walk (warm)", walk + ["--out", str(tmp / "walk2")], env, tmp, results)
        if not args.no_sweep:
            (tmp / "sweep.toml").write_text(SWEEP)
            sweep = [py, "-m", "bipedlab.cli", "sweep", str(tmp / "sweep.toml"), "--workers", "0",
                     "--out", str(tmp / "rows.csv"), "--no-progress"]
            timed("first sweep, 64 runs, lanes (cold)", sweep, env, tmp, results)
            timed("the same sweep again (warm)", sweep + ["--overwrite"], env, tmp, results)
        if args.repeat > 0:
            repeated("import bipedlab (warm)", [py, "-c", "import bipedlab"], env, tmp, results, args.repeat)
            probe = subprocess.run([py, "-c", PROBE, str(tmp / "probe")], env=env, cwd=tmp,
                                   capture_output=True, text=True)
            said = "; ".join(probe.stdout.splitlines()[:2]) if probe.returncode == 0 else probe.stderr[-300:]
            print(f"  of numba, llvmlite, matplotlib, imported by {said}", flush=True)
            readme = [py, "-m", "bipedlab.cli", "walk", "--out", str(tmp / "readme")]
            repeated("bipedlab walk, README defaults (warm)", readme, env, tmp, results, args.repeat)
        first = next(r for r in results if r["what"].startswith("first walk"))
        if first["stderr"]:
            print(f"the first walk said (stderr): {first['stderr'].splitlines()[0]}")
    finally:
        if args.json:
            Path(args.json).write_text(json.dumps(results, indent=1))
        if not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
