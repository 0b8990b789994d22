"""A refusal's CPU on two source trees, alternated in the same minutes: medians per staircase (D128).

    python benchmarks/refusal_time.py --against /work/main/src [--only NAME,...] [--rounds 3]

Each staircase of ``benchmarks/mixed_budget.py`` named (default: the refusals D107-D121 timed, and the
accepted deep-50 plan; or a flight of ``plan_bits.py``'s ``SHARED``) is planned by ``mixed_budget.py
--only NAME`` (``plan_bits.py --only NAME``) in a process of its own (its warm-up
plan first, not timed), once with this tree's sources (``src/`` beside this script) and once with the
``--against`` tree's, the order swapped every round, so that the two see the same load. Printed per
staircase: the outcome, each side's CPU seconds (the plan only: ``cpu_s``), median [runs], and the median
of the paired differences (this tree minus the other); and the load average before and after. CPU seconds
on a shared host move with its load (±20 % between neighbouring runs): compare within a run of this script.
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
#: The staircases timed by default (``mixed_budget.py`` names): the refusals of 50 and 100 stairs, and an
#: accepted plan of the deep retry. The 50-stair refusal was climbs-1cm-seed7 until D142 planned it.
CASES = ("descents-0.06-seed7", "pair-100-0.05-seed2", "pair-100-0.05-seed7", "deep-50-seed6")


def plan_cpu(src, name):
    """(outcome, CPU s) of planning ``name`` with the package at ``src`` (a fresh process): a staircase of
    ``mixed_budget.py``, or one of ``plan_bits.py``'s flights where a share binds (``SHARED``, D128)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "row.json"
        env = {**os.environ, "PYTHONPATH": str(src)}
        script = "plan_bits.py" if name.startswith("shared") else "mixed_budget.py"
        subprocess.run([sys.executable, str(HERE / script), "--only", name, "--out", str(out)],
                       env=env, check=True, stdout=subprocess.DEVNULL)  # fmt: skip
        if script == "plan_bits.py":
            got = json.loads(out.read_text())
            return got["records"][name]["outcome"], got["costs"][name]["cpu_s"]
        row = json.loads(out.read_text().splitlines()[-1])
    return row["outcome"], row["cpu_s"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", required=True, help="the other tree's src/ (e.g. /work/main/src)")
    ap.add_argument("--only", default=None, help="comma-separated mixed_budget.py names")
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args(argv)
    if a.rounds < 1:
        ap.error(f"--rounds must be >= 1, got {a.rounds}")
    other = pathlib.Path(a.against).resolve()
    if not (other / "bipedlab" / "__init__.py").is_file():
        ap.error(f"--against must be a src/ directory holding bipedlab, got {a.against!r}")
    ours = HERE.parent / "src"
    names = a.only.split(",") if a.only else list(CASES)
    print(f"load before: {' '.join(f'{x:.1f}' for x in os.getloadavg())}", flush=True)
    got = {n: {"ours": [], "other": [], "outcome": set()} for n in names}
    for k in range(a.rounds):
        for name in names:
            order = (("ours", ours), ("other", other)) if k % 2 else (("other", other), ("ours", ours))
            for side, src in order:
                outcome, cpu = plan_cpu(src, name)
                got[name][side].append(cpu)
                got[name]["outcome"].add(f"{side}: {outcome}")
            print(f"round {k + 1} {name:22s} ours {got[name]['ours'][-1]:6.2f} s  "
                  f"other {got[name]['other'][-1]:6.2f} s", flush=True)  # fmt: skip
    print(f"load after: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    for name in names:
        g = got[name]
        diff = statistics.median(o - t for o, t in zip(g["ours"], g["other"], strict=True))
        print(f"{name:22s} other {statistics.median(g['other']):6.2f} {g['other']}  ours "
              f"{statistics.median(g['ours']):6.2f} {g['ours']}  paired {diff:+.2f} s  "
              f"({'; '.join(sorted(g['outcome']))})")  # fmt: skip


if __name__ == "__main__":
    main()
