"""The mixed planner's plans and refusals, bit for bit: a checker for speed-ups that change nothing (D107).

    python benchmarks/plan_bits.py [--only NAME,...] [--out plans.json] [--against before.json]
    python benchmarks/plan_bits.py --only shared-0.03-seed3,shared--0.06-seed3,shared-0.10-seed6  (D128)

Plans (does not walk) staircases of ``benchmarks/mixed_budget.py`` (its ``staircases()``), accepted and
refused, and records for each what a change of speed must leave alone: the outcome, the refusal's words,
the budget's counts (simulated steps by search, spent, repeats, builds recalled, the searches run and
skipped, each one's reach and refusal) and, for an accepted plan, the SHA-256 of every reference table's
knots and coefficients (dtype, shape and bytes) and of the initial state and outputs. Run it on the code
before the change (``--out``) and after (``--against`` that file): any difference is printed and the exit
status is 1. Also printed: each staircase's CPU seconds and its accepted plan's per-step CPU median
(``mixed_staircase.PLAN_STEP_CPU``), which are not compared (they are the point of the change).
"""

import argparse
import dataclasses
import hashlib
import json
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from bipedlab import models  # noqa: E402
from bipedlab.gaits import _mixed_budget as MB  # noqa: E402
from bipedlab.gaits import _mixed_climbs as MC  # noqa: E402
from bipedlab.gaits import mixed_staircase as MS  # noqa: E402
from bipedlab.planning import PlanRefused  # noqa: E402
from mixed_budget import NAME, TREAD, staircases  # noqa: E402

#: The staircases checked by default: accepted and refused, each retry's (mixed_budget's names).
CASES = ("deep-3", "transit-0.09/-0.05", "paced-drawn-seed1", "turned-0.02/-0.07", "grid-0.04/-0.07",
         "climbs-1cm-seed7", "deep-50-seed6", "pair-8-seed5", "pair-100-0.05-seed2",
         "pair-100-0.05-seed7")  # fmt: skip

#: D128 (keptspeed): flights of both signs (50 steps) in which a retry's share of the budget binds (D120's
#: three): there the memo of the searched tier's tries lets a resumed retry spend fewer new steps, so their
#: counts may differ from main's (and only theirs); not in the default run, named with ``--only``.
SHARED = {"shared-0.03-seed3": ((-0.05, -0.01), (0.03, 0.10), 3),
          "shared--0.06-seed3": ((-0.06, -0.01), (0.04, 0.10), 3),
          "shared-0.10-seed6": ((-0.05, -0.01), (0.04, 0.10), 6)}


def _digest(*arrays):
    h = hashlib.sha256()
    for a in arrays:
        if a is None:
            h.update(b"None")
            continue
        a = np.asarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _walk(h, x):
    """Feed ``x`` (a build: a gait plan, its reference and tables, arrays, numbers, mappings) into ``h``."""
    if isinstance(x, np.ndarray):
        h.update(f"{x.dtype.str}{x.shape}".encode())
        h.update(np.ascontiguousarray(x).tobytes())
    elif isinstance(x, float):
        h.update(float.hex(x).encode())
    elif isinstance(x, (tuple, list)):
        h.update(f"{type(x).__name__}{len(x)}".encode())
        for v in x:
            _walk(h, v)
    elif isinstance(x, dict) or type(x).__name__ == "mappingproxy":
        for k in sorted(x):
            h.update(repr(k).encode())
            _walk(h, x[k])
    elif dataclasses.is_dataclass(x) and type(x).__module__.startswith("bipedlab.gaits"):
        h.update(type(x).__name__.encode())
        for f in dataclasses.fields(x):
            _walk(h, getattr(x, f.name))
    else:
        r = f"{type(x).__name__}:{x!r}"
        if " at 0x" in r:  # an address would differ from run to run: say so rather than differ
            raise TypeError(f"plan_bits: no stable digest for {r}")
        h.update(r.encode())


#: Every candidate step a plan builds (``_mixed_budget.kept``'s builds, as each is first made and frozen)
#: fed into one SHA-256 per staircase, in the order built: a change to a builder that moved any value of
#: any candidate (a refused plan's too, whose tables are not otherwise compared) shows there (D121).
_BUILDS = {"h": None, "n": 0}
_freeze = MB._freeze


def _digesting_freeze(x, seen):
    if not seen and _BUILDS["h"] is not None:  # kept's own call on a new build (recursion passes a set)
        _walk(_BUILDS["h"], x)
        _BUILDS["n"] += 1
    return _freeze(x, seen)


MB._freeze = _digesting_freeze


def record(model, rises):
    """What planning ``rises`` afresh gives (the compared fields) and what it cost (not compared)."""
    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    MB._NEEDED.clear()
    MS.PLAN_STEP_CPU.clear()
    _BUILDS.update(h=hashlib.sha256(), n=0)
    cpu = time.process_time()
    try:
        plan = MS.mixed_staircase_gait(model, rises, TREAD)
        out = dict(outcome="accepted", refusal="",
                   tables=[_digest(t.knots, t.coefficients) for t in plan.reference.tables],
                   start=_digest(plan.theta0, plan.dtheta0, plan.outputs))  # fmt: skip
    except PlanRefused as e:
        out = dict(outcome="refused", refusal=str(e), tables=[], start="")
    cpu = time.process_time() - cpu
    builds = f"{_BUILDS['n']} {_BUILDS['h'].hexdigest()}"
    _BUILDS["h"] = None
    b = MB.LAST[0]
    out.update(by=dict(b.by), spent=b.spent, limit=b.limit, repeats=dict(b.repeats), rebuilt=b.rebuilt,
               skipped=list(b.skipped), builds=builds,
               searches=[[s["search"], s["reach"], None if s["refusal"] is None else str(s["refusal"])]
                         for s in b.searches])  # fmt: skip
    steps = np.asarray(MS.PLAN_STEP_CPU) * 1e3
    cost = dict(cpu_s=round(cpu, 2), step_ms_median=round(float(np.median(steps)), 2) if steps.size else None)
    return out, cost


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=None, help="comma-separated names (benchmarks/mixed_budget.py --list)")
    ap.add_argument("--out", default=None, help="write the records here (JSON)")
    ap.add_argument("--against", default=None, help="compare with the records of this file (JSON)")
    a = ap.parse_args(argv)
    want = a.only.split(",") if a.only else list(CASES)
    cases = {name: rises for name, rises, _ in staircases()}
    cases.update({name: MS.random_staircase(NAME, TREAD, 50, seed=seed, sign=0, region=(down, up))
                  for name, (down, up, seed) in SHARED.items()})
    unknown = set(want) - set(cases)
    if unknown:
        raise SystemExit(f"--only: no staircase named {', '.join(sorted(unknown))}")
    before = json.loads(pathlib.Path(a.against).read_text()) if a.against else None
    model = models.get(NAME)
    MS.mixed_staircase_gait(model, (0.05, 0.06), TREAD)  # warm: the C core, the first designs' cycles
    records, costs, differ = {}, {}, []
    for name in want:
        records[name], costs[name] = record(model, cases[name])
        r, c = records[name], costs[name]
        line = f"{name:22s} {r['outcome']:9s} cpu {c['cpu_s']:7.2f} s  step median {c['step_ms_median']} ms"
        if before is not None:
            if name not in before["records"]:
                line += "  (not in --against)"
            else:
                bad = sorted(k for k in r if r[k] != before["records"][name].get(k))
                line += f"  was {before['costs'][name]['cpu_s']:.2f} s, " + (
                    f"DIFFERS in {', '.join(bad)}" if bad else "identical")
                differ += [(name, k) for k in bad]
        print(line, flush=True)
    if a.out:
        pathlib.Path(a.out).write_text(json.dumps(dict(records=records, costs=costs), indent=1))
    if before is not None:
        print("all identical" if not differ else f"{len(differ)} differences: {differ}")
        return 1 if differ else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
