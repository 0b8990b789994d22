"""Helpers shared by the benchmark scripts."""

from __future__ import annotations

import platform


def cpu_name() -> str:
    """The CPU model from /proc/cpuinfo where there is one, else what platform knows."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def pinocchio_chain(model, stance=0):
    """The biped as a Pinocchio revolute-Z chain in the XY plane (gravity -y), stance foot pinned.

    Each body's +y axis runs along its link from the proximal joint, so its counter-clockwise
    orientation is phi = -sx sy theta (+ pi when the link points down) and Pinocchio's joint
    angle is phi_k - phi_parent: q_pin = T theta + q0, a constant affine map (as
    tests/oracle.py). Returns ``(pin_model, joint_ids, T, q0)``.
    """
    import numpy as np
    import pinocchio as pin

    links = model.links(stance)
    n, torso = len(links), len(model.legs[0])
    frames = np.ones((n, 2))
    frames[torso + 1 :] = model.swing_frame
    slope = -frames[:, 0] * frames[:, 1]
    offset = np.where(frames[:, 1] == 1, 0.0, np.pi)
    # Stance chain from the foot, torso on the hip, swing chain hanging from the hip.
    parent = [-1] + [i - 1 for i in range(1, torso + 1)] + [torso - 1]
    parent += [i - 1 for i in range(torso + 2, n)]
    pm = pin.Model()
    pm.gravity.linear = np.array([0.0, -model.gravity, 0.0])
    ids = []
    for i, seg in enumerate(links):
        p = parent[i]
        if p < 0:
            parent_id, placement = 0, pin.SE3.Identity()
        else:
            parent_id = ids[p]
            placement = pin.SE3(np.eye(3), np.array([0.0, links[p].length, 0.0]))
        jid = pm.addJoint(parent_id, pin.JointModelRZ(), placement, f"j{i}")
        local_com = seg.com if i <= torso else seg.length - seg.com
        inertia = pin.Inertia(seg.mass, np.array([0.0, local_com, 0.0]), np.eye(3) * seg.inertia)
        pm.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        ids.append(jid)
    T, q0 = np.zeros((n, n)), np.zeros(n)
    for i, p in enumerate(parent):
        T[i, i], q0[i] = slope[i], offset[i]
        if p >= 0:
            T[i, p] -= slope[p]
            q0[i] -= offset[p]
    return pm, ids, T, q0


def greedy_cover(rows, ok):
    """Greedy set cover: pick the row covering the most cases not yet covered (ties to the row
    covering most overall) until no row adds one, printing each pick as a table row. ``ok[i, j]``:
    row i covers case j. Returns the covered mask (the transition-step searches, D48 and D55)."""
    import numpy as np

    covered = np.zeros(ok.shape[1], bool)
    while True:
        gain = (ok & ~covered).sum(1)
        i = int(np.argmax(gain + 0.01 * ok.sum(1)))
        if gain[i] == 0:
            return covered
        covered |= ok[i]
        print(f"    ({', '.join(f'{v:g}' for v in rows[i])}),  # covers {ok[i].sum()}, {gain[i]} new")


def seeds(text: str) -> list[int]:
    """The seeds of a ``--seeds`` option: comma-separated integers and inclusive ranges ("0-9,12")."""
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def planned_prefixes(model, climbs, prefixes, tread):
    """Each ``(prefix, plan)`` for the climbs ``c`` (comma-separated, m) and the prefixes ("|"-separated
    rise lists, ``c`` standing for the climb) that the mixed planner plans at ``tread`` (m): the stairs
    walked before a transition the transit benchmarks search (a prefix the planner refuses is skipped)."""
    from bipedlab.gaits import mixed_staircase as MS

    for c in (float(v) for v in climbs.split(",")):
        for pattern in prefixes.split("|"):
            pre = tuple(c if v == "c" else float(v) for v in pattern.split(","))
            try:
                plan = MS._mixed_plan(model, pre, tread)
            except ValueError:  # the prefix itself is refused
                continue
            yield pre, plan


def search_reach(budget) -> list[dict]:
    """Each search a mixed staircase's plan ran, in the order run, from its
    :class:`~bipedlab.gaits._mixed_budget.Budget` (``_mixed_budget.LAST[0]`` after the plan): its name, the
    simulated steps its name counts (``Budget.by``: new ones; ``Budget.repeats``: recalled from the memo)
    and how many searches of the plan share that name (the steps are counted by name, not by search), its
    reach (the furthest step it simulated, the step index; -1: none) and the step its refusal names (None:
    it planned, or it stopped for the budget). Then the searches skipped as repeats of one before (reach
    and steps None). A plan's refusal names the plain search's step only: how far the retries got is here
    (D109 read a refusal's step as the retries' reach; D124)."""
    import re

    names = [e["search"] for e in budget.searches]
    out = []
    for e in budget.searches:
        words = None if e["refusal"] is None else str(e["refusal"])
        m = None if words is None else re.search(r"step (\d+)", words)
        out.append(dict(search=e["search"], steps=budget.by.get(e["search"], 0),
                        recalled=budget.repeats.get(e["search"], 0), sharing=names.count(e["search"]),
                        reach=e["reach"], refused_at=None if m is None else int(m.group(1))))  # fmt: skip
    out += [dict(search=s, steps=None, recalled=None, sharing=None, reach=None, refused_at=None, skipped=True)
            for s in budget.skipped]  # fmt: skip
    return out


def print_reach(budget, n=None, indent="    ", file=None) -> None:
    """Print :func:`search_reach`, a line per search: "plain: 1203 steps (88 recalled), furthest step 41,
    refused at step 42" (a name that k searches share: its steps "in all k"; a reach of ``n``, the
    staircase's stairs where given: "the whole staircase"); the last search, refused by nothing,
    "planned", or "stopped: the budget spent" where the retries passed their limit."""
    rows = search_reach(budget)
    run = [r for r in rows if not r.get("skipped")]
    for r in rows:
        if r.get("skipped"):
            print(f"{indent}{r['search']}: skipped (it would repeat a search before it)", file=file)
            continue
        if r["refused_at"] is not None:
            end = f"refused at step {r['refused_at']}"
        elif r is not run[-1]:
            end = "no refusal recorded"
        elif budget.limit is not None and budget.spent > budget.limit:
            end = "stopped: the budget spent"
        else:
            end = "planned"
        shared = f" in all {r['sharing']} {r['search']} searches" if r["sharing"] > 1 else ""
        recalled = f" ({r['recalled']} recalled)" if r["recalled"] else ""
        reach = "the whole staircase" if n is not None and r["reach"] >= n else f"furthest step {r['reach']}"
        print(f"{indent}{r['search']}: {r['steps']} steps{shared}{recalled}, {reach}, {end}",
              file=file)  # fmt: skip


def print_walk(model, plan, rises, tread) -> None:
    """Walk an accepted mixed-staircase ``plan`` and print its margins, or why the walk fails (the tests'
    trajectory check, ``tests/test_stair_designs._check_walk``; the caller has put ``tests/`` on
    ``sys.path``, as the refusal probes do)."""
    from stair_checks import walk_plan
    from test_stair_designs import _check_walk

    try:
        m = _check_walk(walk_plan(model, plan, rises, tread), rises, tread=tread, model=model)
        print("    walks clean:", {k: round(float(v), 4) for k, v in m.items()}, flush=True)
    except AssertionError as e:
        print(f"    the walk FAILS: {str(e)[:200]}", flush=True)



def plan_cold(model, rises, tread, retry_budget=None, probe=None, family=None):
    """The refusal probes' plan of a mixed staircase, made cold (every plan cache and the refusals' needed
    budgets cleared) with ``probe`` installed around it (an object with ``install()`` and ``remove()``, or
    None), of the design ``family`` (``mixed_staircase_gait``'s; None: the table's): (the plan or None, the
    :class:`~bipedlab.planning.PlanRefused` or None, CPU seconds, the plan's budget record
    ``_mixed_budget.LAST[0]``)."""
    import time

    from bipedlab.gaits import _mixed_budget as MB
    from bipedlab.gaits import _mixed_climbs as MC
    from bipedlab.gaits import mixed_staircase as MS
    from bipedlab.planning import PlanRefused

    MS._mixed_plan.cache_clear()
    MC.climb_plan.cache_clear()
    MB._NEEDED.clear()  # else a repeat with a smaller budget is refused unsearched (review12)
    if probe is not None:
        probe.install()
    cpu = time.process_time()
    plan = refused = None
    try:
        plan = MS.mixed_staircase_gait(model, rises, tread, retry_budget=retry_budget, family=family)
    except PlanRefused as e:
        refused = e
    finally:
        if probe is not None:
            probe.remove()
    return plan, refused, time.process_time() - cpu, MB.LAST[0]


def start_key(state) -> tuple:
    """A step's start state as a dict key: its angles, rates and stance foot's place, to 1e-6."""
    import numpy as np

    return tuple(np.round(np.concatenate([state.theta, state.dtheta, [state.foot[0]]]), 6))


class StepRecorder:
    """The mixed planner's ``_step_candidates`` (and ``_gait``, for the controller's outputs) wrapped, so a
    probe sees the start state of every step the search builds candidates for: a subclass's ``keep(k, out,
    designs)`` is called with each call's step index, its result ``(state, tables, ctx, ...)`` and the
    designs; ``install()`` puts the wrappers in place, ``remove()`` the originals back."""

    def __init__(self):
        from bipedlab.gaits import mixed_staircase as MS

        self.MS, self.first = MS, None
        self.inner, self.gait = MS._step_candidates, MS._gait

    def keep(self, k, out, designs) -> None:
        raise NotImplementedError

    def candidates(self, model, rises, tread, designs, k, r, state):
        out = self.inner(model, rises, tread, designs, k, r, state)
        self.keep(k, out, designs)
        return out

    def gait_(self, *a, **k):
        g = self.gait(*a, **k)
        self.first = self.first or g
        return g

    def install(self):
        self.MS._step_candidates, self.MS._gait = self.candidates, self.gait_

    def remove(self):
        self.MS._step_candidates, self.MS._gait = self.inner, self.gait


def one_step(model, rises, tread, outputs, table, state, k):
    """Step k - 1 simulated from ``state`` as the mixed search's ``step`` does: (result, margin or None)."""
    from bipedlab.control.computed_torque import ComputedTorque
    from bipedlab.gaits import mixed_staircase as MS
    from bipedlab.gaits.reference import StepReference
    from bipedlab.sim import simulate
    from bipedlab.terrain import Staircase

    ct = ComputedTorque(model, StepReference((table,)), bandwidth=MS.BANDWIDTH, outputs=outputs)
    try:
        r = simulate(model, ct, initial=state, terrain=Staircase(rises=rises, tread=tread, start=0.2),
                     steps=1, mu=MS.MU, contact="record")  # fmt: skip
    except MS._FAILURES:
        return None, None
    return r, MS._clean_margin(r, rises, tread, k, 0.1 * model.total_mass * model.gravity)

