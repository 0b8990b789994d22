"""The seeded sweep of short mixed staircases (D67 (mixedfix)): does each plan, or is it refused clearly?

    python benchmarks/mixed_refusals.py [--seed 1] [--per-model 150] [--limit 120] [--out sweep.jsonl]

For each biped at its tabulated tread (tzafestas-small at 0.362 and 0.42 m, tzafestas-human at 0.533 m),
``--per-model`` staircases of 2-4 stairs drawn from the tabulated rises of both signs, the midpoints
between neighbouring ones (the interpolated designs, the former gaps), and just outside each range
(weighted 0.15: most stairs are inside), each planned by ``mixed_staircase.mixed_staircase_gait`` (the
planner the ``walk --terrain stairs`` command uses) and classified: ``plans``; ``refused`` (a
``PlanRefused``, or the boundary's ``stair_height[k] = ...`` ValueError naming the range); ``raw`` (any
other exception: its type and message); ``slow`` (past ``--limit`` s of wall time). One JSON line per
staircase; the counts printed at the end (and returned by :func:`main`).
"""

import argparse
import json
import signal
import time
import warnings
from collections import Counter

import numpy as np

from bipedlab import models
from bipedlab.gaits import mixed_staircase as MS
from bipedlab.gaits import stair_designs as SD
from bipedlab.planning import PlanRefused

BIPEDS = (("tzafestas-small", 0.362), ("tzafestas-human", 0.533), ("tzafestas-small", 0.42))


def pool(name, tread):
    """(rises, weights): the tabulated rises of both signs, the midpoints, and 5 mm past each end."""
    up, down = SD.tabulated(name, tread, 1), SD.tabulated(name, tread, -1)
    inside = set(up) | set(down)
    inside |= {round(0.5 * (a + b), 4) for seq in (up, down) for a, b in zip(seq, seq[1:], strict=False)}
    outside = {round(d[0] - 0.005, 3) for d in (up, down) if d} | {-0.005}
    outside |= {round(up[-1] + 0.005, 3)} if up else set()
    rises = sorted(inside | outside)
    w = np.array([1.0 if r in inside else 0.15 for r in rises])
    return rises, w / w.sum()


def cases(seed, per_model):
    rng = np.random.default_rng(seed)
    out = []
    for name, tread in BIPEDS:
        rises, p = pool(name, tread)
        for _ in range(per_model):
            r = tuple(float(x) for x in rng.choice(rises, size=int(rng.integers(2, 5)), p=p))
            if len(set(r)) > 1:
                out.append((name, tread, r))
    return out


def _alarm(signum, frame):
    raise TimeoutError


def classify(model, rises, tread, limit):
    """(kind, message, CPU s) of planning ``rises``."""
    MS._mixed_plan.cache_clear()
    t0 = time.process_time()
    signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(int(limit))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            MS.mixed_staircase_gait(model, rises, tread)
        out = ("plans", "")
    except PlanRefused as e:
        out = ("refused", str(e))
    except TimeoutError:
        out = ("slow", f"past {limit} s")
    except Exception as e:  # noqa: BLE001  (what the sweep looks for)
        boundary = isinstance(e, ValueError) and str(e).startswith("stair_height[")
        out = ("refused" if boundary else "raw", f"{type(e).__name__}: {e}")
    finally:
        signal.alarm(0)
    return (*out, time.process_time() - t0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--per-model", type=int, default=150)
    ap.add_argument("--limit", type=float, default=120.0)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    counts = Counter()
    sink = open(args.out, "w") if args.out else None  # noqa: SIM115
    try:
        for name, tread, rises in cases(args.seed, args.per_model):
            kind, msg, cpu = classify(models.get(name), rises, tread, args.limit)
            counts[kind] += 1
            line = json.dumps(dict(model=name, tread=tread, rises=rises, kind=kind, msg=msg[:300],
                                   cpu=round(cpu, 2)))  # fmt: skip
            print(line, file=sink, flush=True) if sink else print(line, flush=True)
    finally:
        if sink:
            sink.close()
    print(dict(counts))
    return counts


if __name__ == "__main__":
    main()
