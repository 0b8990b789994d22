"""What a biped of one's own walks, as a user finds it: seeded model files over flat ground, stairs, a
mixed staircase and ramps (docs/decisions.md D102 (ownbiped2), docs/guide/adding-a-model.md).

    BIPEDLAB_CACHE=/tmp/own-cache nice python benchmarks/own_models_envelope.py            # 8 copies
    BIPEDLAB_CACHE=/tmp/own-cache nice python benchmarks/own_models_envelope.py --quick    # 1 copy, 4 cases
    python benchmarks/own_models_envelope.py --table benchmarks/own_models_envelope.jsonl  # the table only

The sample: copies of tzafestas-small written as model files (``base = "tzafestas-small"`` and a
``[torso]``, ``[thigh]``, ``[shank]`` table each), every segment's mass, length and inertia multiplied by
its own log-uniform factor (the centre of mass moves with the length: com/length is kept), the two legs
alike; ``--copies`` of them (default 8) split between the two spans x0.8-1.2 and x0.7-1.3, drawn from
``--seed``. Each file is read by :func:`bipedlab.models.load` (registered, walking as its base) and every
case is walked as a fresh ``bipedlab walk --model FILE`` walks it (no stair row registered before it): made
ready by :func:`bipedlab.design_cache.prepare_walk` (the stair rows the walk reads designed, or read from
the design cache, flat ground's settings, the check on the nominal model), then :class:`bipedlab.Scenario`
run with every contact event recorded. The cases: flat ground 20 steps; 20 stairs up 0.05, 0.08, 0.10,
0.12 m and down -0.02, -0.04, -0.06 m (tread 0.362 m); a mixed staircase of five stairs (0.05, 0.08, 0.10,
-0.04, -0.02 m) walked stair by stair; ramps of +-5 % (20 steps); and the stair options the catalogue's
tables hold, at 0.10 m: ``--landing-feedback`` and ``--robust-design``.

Each case is one of:

* ``walked``: the steps made, every impact admissible, no contact event but touchdowns;
* ``refused``: a ValueError before the walk (a design refused, a gait's limit), with its words;
* ``failed``: the walk ran and ended early or unclean (a bug by the project's rule: a failure must be a
  refusal before the walk, naming the limit), with the status and the events;
* ``error``: another exception (a traceback: a bug).

Each result is one line of ``--out`` (jsonl, appended as it is made; a case already there is not walked
again, so a run cut short goes on where it stopped). One case at a time; run it with ``nice``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
import traceback
from collections import defaultdict
from pathlib import Path

import numpy as np

#: The cases: name -> (terrain, stair_height or slope, gait options).
CASES = {
    "flat": ("flat", None, None),
    "up+0.05": ("stairs", 0.05, None),
    "up+0.08": ("stairs", 0.08, None),
    "up+0.10": ("stairs", 0.10, None),
    "up+0.12": ("stairs", 0.12, None),
    "down-0.02": ("stairs", -0.02, None),
    "down-0.04": ("stairs", -0.04, None),
    "down-0.06": ("stairs", -0.06, None),
    "mixed5": ("stairs", (0.05, 0.08, 0.10, -0.04, -0.02), None),
    "ramp+5%": ("slope", 0.05, None),
    "ramp-5%": ("slope", -0.05, None),
    "landing+0.10": ("stairs", 0.10, {"landing_feedback": True}),
    "robust+0.10": ("stairs", 0.10, {"robust_design": True}),
}
QUICK_CASES = ("flat", "up+0.10", "down-0.04", "ramp+5%")
STEPS = 20
BASE, TREAD = "tzafestas-small", 0.362
#: The contact events a clean walk records none of (tests/stair_checks.py's).
VIOLATIONS = ("SLIP", "LIFTOFF", "SCUFF", "PENETRATION", "TRIP", "INADMISSIBLE_IMPACT", "FALL", "NONFINITE",
              "SINGULAR", "ZENO", "STALL")  # fmt: skip


def copy_file(directory, name, span, rng) -> Path:
    """A model file of tzafestas-small with each segment's mass, length and inertia times its own
    exp(U(-log(1+span), log(1+span))) (com/length kept), both legs alike."""
    from bipedlab import models

    base = models.get(BASE)
    segs = {base.torso.name: base.torso, **{s.name: s for s in base.legs[0]}}
    lines = [f'name = "{name}"', f'base = "{BASE}"',
             f'notes = "benchmarks/own_models_envelope.py: x{1 - span:g}-{1 + span:g}"']
    lo, hi = math.log(1.0 - span), math.log(1.0 + span)
    for sname, s in segs.items():
        f = {k: float(np.exp(rng.uniform(lo, hi))) for k in ("mass", "length", "inertia")}
        lines += [f"[{sname}]", f"mass = {s.mass * f['mass']!r}", f"length = {s.length * f['length']!r}",
                  f"com = {s.com * f['length']!r}", f"inertia = {s.inertia * f['inertia']!r}"]  # fmt: skip
    path = Path(directory) / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def sample(copies, seed, directory):
    """[(name, span, path)]: half the copies within x0.8-1.2, the rest within x0.7-1.3."""
    rng = np.random.default_rng(seed)
    spans = [0.2] * ((copies + 1) // 2) + [0.3] * (copies // 2)
    out = []
    for k, span in enumerate(spans):
        name = f"own{int(span * 100)}-{seed}-{k}"
        out.append((name, span, copy_file(directory, name, span, rng)))
    return out


def scenario_of(name, case):
    from bipedlab import Scenario

    terrain, value, gait = CASES[case]
    kw = dict(model=name, terrain=terrain, gait_options=dict(gait or {}))
    if terrain == "stairs":
        listed = isinstance(value, tuple)  # a mixed staircase: one step per stair (D96)
        kw.update(stair_height=value, steps=len(value) if listed else STEPS,
                  stair_count=len(value) if listed else STEPS + 2)
    elif terrain == "slope":
        kw.update(steps=STEPS, terrain_options={"slope": value})
    else:
        kw.update(steps=STEPS)
    return Scenario(**kw)


def walk_case(model, case, *, cache=True, plain=False) -> dict:
    """One case walked as ``bipedlab walk`` walks it (:func:`bipedlab.design_cache.prepare_walk`; ``plain``:
    as before D102, the stair rows designed and nothing checked); the outcome as a dict (the module's doc)."""
    from bipedlab import design_cache
    from bipedlab.gaits.stair_homotopy import unregister_stair_designs

    t0 = time.process_time()
    out = {"model": model.name, "case": case, "checked": not plain}
    unregister_stair_designs(model.name)  # each walk as a fresh `bipedlab walk` makes it: rows from the cache
    try:
        s = scenario_of(model.name, case)
        if not plain:
            s = design_cache.prepare_walk(s, cache=cache)
            if s.gait_options != scenario_of(model.name, case).gait_options:
                out["gait_options"] = dict(s.gait_options)
        elif s.terrain == "stairs" and s.gait_name() == "tzafestas-stairs":  # the CLI's _own_stairs then
            rises = s.stair_height if isinstance(s.stair_height, tuple) else (s.stair_height,)
            design_cache.ensure_stairs(model, rises, s.stair_tread, cache=cache)
        out["design_cpu_s"] = round(time.process_time() - t0, 1)
        r = s.run(contact="record")
    except ValueError as err:
        out.update(outcome="refused", why=str(err))
    except Exception as err:  # noqa: BLE001 - a traceback is what is measured here
        out.update(outcome="error", why=f"{type(err).__name__}: {err}",
                   trace=traceback.format_exc(limit=6)[-1500:])  # fmt: skip
    else:
        events = sorted({e.kind.name for e in r.events if e.kind.name in VIOLATIONS})
        bad = sum(not i.admissible for i in r.impacts)
        ok = r.status.name == "COMPLETED_STEPS" and not events and not bad and r.n_steps == s.steps
        out.update(outcome="walked" if ok else "failed", steps=r.n_steps, status=r.status.name.lower())
        if not ok:
            out.update(events=events, inadmissible=bad, why=r.message)
    out["cpu_s"] = round(time.process_time() - t0, 1)
    return out


def table(rows):
    """The outcome counts by case and span, as markdown."""
    by = defaultdict(lambda: defaultdict(int))
    spans = sorted({r.get("span", 0) for r in rows})
    for r in rows:
        by[r["case"]][(r.get("span"), r["outcome"])] += 1
    head = "| case | " + " | ".join(f"x{1 - s:g}-{1 + s:g}" for s in spans) + " |"
    lines = [head, "|---" * (len(spans) + 1) + "|"]
    for case in [c for c in CASES if c in by]:
        cells = []
        for s in spans:
            n = {o: by[case][(s, o)] for o in ("walked", "refused", "failed", "error")}
            total = sum(n.values())
            extra = ", ".join(f"{v} {o}" for o, v in n.items() if v and o != "walked")
            cells.append(f"{n['walked']}/{total}" + (f" ({extra})" if extra else ""))
        lines.append(f"| {case} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help=f"one copy, the cases {', '.join(QUICK_CASES)}")
    p.add_argument("--copies", type=int, default=8)
    p.add_argument("--seed", type=int, default=102)
    p.add_argument("--cases", help="comma-separated cases (default all: " + ", ".join(CASES) + ")")
    p.add_argument("--models", help="comma-separated copies to walk (default all), e.g. own20-102-0")
    p.add_argument("--out", default="benchmarks/own_models_envelope.jsonl")
    p.add_argument("--no-design-cache", action="store_true")
    p.add_argument("--plain", action="store_true", help="as before D102: the stair rows designed, the walk "
                   "not checked on the nominal model first, flat ground at the base's settings")
    p.add_argument("--table", metavar="JSONL", help="print the table of a results file and stop")
    args = p.parse_args(argv)
    if args.table:
        rows = [json.loads(line) for line in Path(args.table).read_text().splitlines() if line.strip()]
        for checked, title in ((False, "as before D102 (--plain)"), (True, "made ready by prepare_walk")):
            part = [r for r in rows if r.get("checked", False) == checked]
            if part:
                print(f"{title}:\n{table(part)}\n")
        return 0
    from bipedlab import models

    copies = 1 if args.quick else args.copies
    cases = list(QUICK_CASES if args.quick else (args.cases.split(",") if args.cases else CASES))
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        p.error(f"unknown case {unknown[0]!r}; known: {', '.join(CASES)}")
    out = Path(args.out)
    done = set()
    if out.is_file():
        for line in out.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                done.add((r["model"], r["case"], r.get("checked", False)))  # none: before D102
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        picked = set(args.models.split(",")) if args.models else None
        bipeds = [(models.load(path), span) for name, span, path in sample(copies, args.seed, tmp)
                  if picked is None or name in picked]  # fmt: skip
        # case by case, every copy (a run cut short has each case for all of them); the mixed staircase
        # after the rises it reads, the gait options after the 0.10 m row
        for case in cases:
            for model, span in bipeds:
                name = model.name
                if (name, case, not args.plain) in done:
                    continue
                r = walk_case(model, case, cache=not args.no_design_cache, plain=args.plain)
                r.update(span=span, seed=args.seed)
                rows.append(r)
                print(f"{name:14s} {case:13s} {r['outcome']:8s} {r['cpu_s']:7.1f} s  "
                      f"{r.get('why', '')[:160]}", flush=True)  # fmt: skip
                with out.open("a", encoding="utf-8") as f:
                    f.write(json.dumps(r) + "\n")
    print(table(rows))
    return 1 if any(r["outcome"] in ("failed", "error") for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
