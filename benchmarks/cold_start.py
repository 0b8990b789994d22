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

``--readme N`` times instead the README's first command's walk, ``bipedlab walk`` on its
defaults (20 steps on flat ground, the figures and the GIF), N times after the build: each
run's wall and CPU time and the wall time until its summary table was printed (the first
result a user sees, D103), then their medians. ``--source DIR`` copies DIR instead of this
tree (e.g. ``git archive main | tar -x -C DIR``: the before of a change).

Each line gives wall time and CPU time (user + system of the child, ``getrusage``). On the
shared 2-core machines wall time moves with the other agents' load; CPU time much less.

Usage::

    python benchmarks/cold_start.py            # steps 2-4 on this interpreter
    python benchmarks/cold_start.py --venv     # and step 1
    python benchmarks/cold_start.py --no-sweep --json out.json
    python benchmarks/cold_start.py --readme 5  # the README walk, medians of 5
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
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


def copy_sources(dest: Path, root: Path = ROOT) -> None:
    """Copy the tree's tracked and untracked-not-ignored files (no caches, no build outputs);
    a ``root`` that is no git work tree (an archive's files) is copied whole, less caches."""
    if not (root / ".git").exists():
        shutil.copytree(root, dest, ignore=shutil.ignore_patterns("__pycache__", "*.so", "build"))
        return
    out = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=root, check=True, capture_output=True,
    ).stdout.decode()
    for rel in filter(None, out.split("\0")):
        src = root / rel
        if not src.is_file():  # deleted in the working tree
            continue
        dst = dest / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dst)


def timed(label: str, cmd: list[str], env: dict, cwd: Path, results: list) -> None:
    """Run ``cmd``, record its wall and CPU time (this process's children, before and after)."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - w0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime + r1.ru_stime) - (r0.ru_utime + r0.ru_stime)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-4000:] + proc.stderr[-4000:])
        raise SystemExit(f"{label}: exit {proc.returncode}")
    results.append({"what": label, "wall_s": wall, "cpu_s": cpu, "stderr": proc.stderr.strip()[-500:]})
    print(f"{label:<44s} wall {wall:7.1f} s   CPU {cpu:7.1f} s", flush=True)


def timed_readme_walk(cmd: list[str], env: dict, cwd: Path) -> dict:
    """One README walk: wall and CPU time, and the wall time until the summary's last row."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = None
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if first is None and "all impacts admissible" in line:
            first = time.perf_counter() - w0
    err = proc.stderr.read()
    proc.wait()
    wall = time.perf_counter() - w0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.stderr.write("".join(lines)[-4000:] + err[-4000:])
        raise SystemExit(f"README walk: exit {proc.returncode}")
    cpu = (r1.ru_utime + r1.ru_stime) - (r0.ru_utime + r0.ru_stime)
    return {"what": "README walk", "wall_s": wall, "cpu_s": cpu, "summary_s": first}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--venv", action="store_true", help="also time pip install -e . into a fresh venv")
    ap.add_argument("--no-sweep", action="store_true", help="skip the first sweep (the lane compile)")
    ap.add_argument("--numba", action="store_true", help="the numba core (BIPEDLAB_CORE=numba), no C build")
    ap.add_argument("--keep", help="make the copy here and keep it (default: a temporary directory)")
    ap.add_argument("--json", help="write the figures here")
    ap.add_argument("--readme", type=int, metavar="N",
                    help="time the README's walk (bipedlab walk, defaults, GIF included) N times instead")
    ap.add_argument("--source", help="copy this directory instead of the working tree")
    args = ap.parse_args(argv)
    if args.readme is not None and args.readme < 1:
        ap.error(f"--readme must be at least 1, got {args.readme}")

    tmp = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bipedlab-cold-"))
    tree = tmp / "bipedlab"
    if tree.exists():
        raise SystemExit(f"{tree} exists: give --keep a fresh directory")
    copy_sources(tree, Path(args.source).resolve() if args.source else ROOT)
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
        if args.readme:
            readme = [py, "-m", "bipedlab.cli", "walk"]
            for k in range(args.readme):
                shutil.rmtree(tmp / "out", ignore_errors=True)
                r = timed_readme_walk(readme, env, tmp)
                results.append(r)
                summary = "n/a" if r["summary_s"] is None else f"{r['summary_s']:.1f} s"
                print(f"README walk {k + 1}: wall {r['wall_s']:6.1f} s   CPU {r['cpu_s']:6.1f} s   "
                      f"summary printed at {summary}", flush=True)
            runs = [r for r in results if r["what"] == "README walk"]
            med = {key: statistics.median(r[key] for r in runs if r[key] is not None)
                   for key in ("wall_s", "cpu_s", "summary_s") if any(r[key] is not None for r in runs)}
            print("README walk, median of " + str(len(runs)) + ": "
                  + "   ".join(f"{key[:-2]} {v:.1f} s" for key, v in med.items()), flush=True)
            return 0
        walk = [py, "-m", "bipedlab.cli", "walk", "--steps", "10", "--no-animation", "--quiet"]
        timed("first walk (cold)", walk + ["--out", str(tmp / "walk1")], env, tmp, results)
        timed("second walk (warm)", walk + ["--out", str(tmp / "walk2")], env, tmp, results)
        if not args.no_sweep:
            (tmp / "sweep.toml").write_text(SWEEP)
            sweep = [py, "-m", "bipedlab.cli", "sweep", str(tmp / "sweep.toml"), "--workers", "0",
                     "--out", str(tmp / "rows.csv"), "--no-progress"]
            timed("first sweep, 64 runs, lanes (cold)", sweep, env, tmp, results)
            timed("the same sweep again (warm)", sweep + ["--overwrite"], env, tmp, results)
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
