"""One budget over the retries of a mixed staircase's plan, counted in simulated steps (D89 (budget)).

A mixed plan (:func:`bipedlab.gaits.mixed_staircase.mixed_staircase_gait`) that its plain search refuses
is searched again by each retry in turn: across a junction of the climb families (D78), with the posed
and searched changes of sign (:mod:`._mixed_transit`, D83), with the deep tier (:mod:`._mixed_deep`,
D81), with the paced climbs and the stopped design rises (:mod:`._mixed_climbs`, D82). Each search has its
own backtracking bound (``SIM_BUDGET``, ``DEEP_BUDGET`` steps a stair), so a staircase that every retry
refuses paid for all of them: up to two minutes of CPU for 50 climbs (docs/planner.md). Here the retries
draw from **one** budget of simulated steps for the whole plan: every one-step simulation of a retry's
search (its ``step`` closure, the deep tier's look-ahead, the searched tier's simplex) and every whole-plan
verification walk (as many steps as the staircase has) is counted, and when the count passes the budget
the retry stops where it is and the plan is refused with the **first** refusal (the plain search's,
naming its step and reason) and a clause naming the budget.

The count is deterministic: simulated steps, not seconds, so a plan (or a refusal) is the same on any
machine and under any load. The plain search is counted too (for the benchmark) but draws nothing: its
own bound is as it was, and a plan it finds is unchanged. A budget large enough that no retry reaches it
leaves every plan as it was, bit for bit (:data:`RETRY_PER_STAIR` was sized so: docs/decisions.md D89).
"""

from __future__ import annotations

from contextlib import contextmanager

#: The retries' budget (simulated steps) per stair of the staircase, at least :data:`RETRY_LEAST` and at
#: most :data:`RETRY_MOST` (D89, ``benchmarks/mixed_budget.py``; a simulated step of a plan, its candidate's
#: build included, costs ~3.5-4.5 ms of CPU on the C core). The most a retried plan of the tests spent:
#: 113.5 a stair (100 uniform descents, seed 3, the deep retry: 11350), 109 (50, seed 3: 5461), 93 (the
#: junction stop's 1 cm walk: 4663), 395 for 3 stairs (a transit retry); 150 a stair leaves a third more.
#: The floor, 4000 since D91 (lowcross; 2000 in D89): the cross tier's two grid rows spend 3030 and 3760
#: for 4 stairs; a refused 4-stair staircase then costs at most ~12 s of CPU (D91).
RETRY_PER_STAIR, RETRY_LEAST, RETRY_MOST = 150, 4000, 30000


class BudgetSpent(Exception):
    """The retries' budget is spent. Not a ValueError: no retry's ``except`` catches it, so the plan stops
    where it is (:func:`budgeted` turns it into the first refusal)."""


class Budget:
    """The simulated steps of one plan: ``limit`` for the retries (None: no limit), the count of each
    search (``by``, keyed by :func:`label`), the first refusal and how far the plain search simulated."""

    def __init__(self, limit):
        self.limit, self.spent, self.by = limit, 0, {}
        self.first = None  # the plain search's refusal
        self.reached = -1  # the furthest step the plain search simulated (its index; the whole plan: n)
        self.start = None  # the plain search's design of the starting step
        self.searches = []  # each search's tiers, design rises, designs, reach and refusal (:func:`begin`)
        self.skipped = []  # the searches not run: they would have repeated one before them

    def draw(self, search, n=1, step=None):
        """Count ``n`` simulated steps of ``search``; raise :class:`BudgetSpent` where a retry passes the
        limit. ``step``: the index of the step simulated (the plain search's reach)."""
        self.by[search] = self.by.get(search, 0) + n
        if step is not None and self.searches:
            self.searches[-1]["reach"] = max(self.searches[-1]["reach"], step)
        if search == "plain":
            if step is not None:
                self.reached = max(self.reached, step)
            return
        self.spent += n
        if self.limit is not None and self.spent > self.limit:
            raise BudgetSpent(search)


#: The budget of the plan under way (None: none, the searches count nothing, as when a test calls a
#: search directly).
_current: list = [None]
#: The search under way (:func:`label`): what :func:`draw` counts against.
_search: list = ["plain"]


def label(junction=False, paced=False, posed=False, deep=False, stop=False):
    """The name a search of ``_mixed_search`` is counted under, from its arguments: "plain" (the first
    search), "junction" (D78), "transit" (D83), "deep" (D81), "paced" and "stopped" (D82)."""
    if stop:
        return "stopped"
    if paced:
        return "paced"
    if deep:
        return "deep"
    if posed:
        return "transit"
    return "junction" if junction else "plain"


def begin(search, flags, design_rises, designs):
    """A search starts: count what follows against ``search`` (:func:`label`). Returns a refusal the search
    would only repeat, so need not run (the caller raises it), or None:

    * the plain search was refused at the starting step, simulating no other, and this one starts from
      the same design (every retry's tiers begin at step 1): its refusal;
    * an earlier search of the plan with the same tiers (``flags``: paced, posed, deep) and the same design
      rises and designs at every step it simulated and the one after (its reach; the steps beyond it were
      never built) was refused: this one is the same search step for step, and its refusal is that one's
      (the climbs' stopped and junction retries where their design rises or designs change only past the
      step where the searches before them stopped)."""
    _search[0] = search
    b = _current[0]
    if b is None:
        return None
    b.searches.append(dict(flags=flags, rises=list(design_rises), designs=list(designs), reach=-1,
                           refusal=None))  # fmt: skip
    if search == "plain":
        b.start = designs[0]
        return None
    # Refused at step 0 with no later step simulated: step 0's one candidate (the starting step of its
    # design, no tier before step 1) is all a retry could change, and with the same design it cannot.
    if (b.first is not None and str(b.first).split(": ", 1)[-1].startswith("step 0 (")
            and b.reached <= 0 and designs[0] == b.start):
        return b.first
    for e in b.searches[:-1]:
        n = e["reach"] + 2  # the steps it built: those it simulated and the one after
        if (e["refusal"] is not None and e["flags"] == flags and e["rises"][:n] == list(design_rises[:n])
                and e["designs"][:n] == list(designs[:n])):
            b.skipped.append(search)
            return e["refusal"]
    return None


def noted(refusal):
    """``refusal`` (a search's :class:`~bipedlab.planning.PlanRefused`), kept as the search under way's."""
    b = _current[0]
    if b is not None and b.searches and b.searches[-1]["refusal"] is None:
        b.searches[-1]["refusal"] = refusal
    return refusal


def draw(n=1, step=None):
    """Count ``n`` simulated steps of the search under way (a no-op with no budget under way)."""
    b = _current[0]
    if b is not None:
        b.draw(_search[0], n, step)


def refused(first):
    """The plain search refused with ``first``: the retries draw from the budget from now on."""
    b = _current[0]
    if b is not None and b.first is None:
        b.first = first


def limit_for(n_stairs):
    """The default retries' budget of a staircase of ``n_stairs`` stairs (simulated steps)."""
    return int(min(max(RETRY_PER_STAIR * n_stairs, RETRY_LEAST), RETRY_MOST))


def check(retry_budget):
    """``retry_budget`` validated: None (the default, :func:`limit_for`) or a whole number >= 0."""
    if retry_budget is None:
        return None
    if isinstance(retry_budget, bool) or not isinstance(retry_budget, int) and not (
            isinstance(retry_budget, float) and retry_budget.is_integer()):
        raise ValueError(f"retry_budget must be a whole number of simulated steps (>= 0) or None, "
                         f"got {retry_budget!r}")  # fmt: skip
    if retry_budget < 0:
        raise ValueError(f"retry_budget must be >= 0 simulated steps, got {retry_budget!r}")
    return int(retry_budget)


#: The budget of the last plan (for ``benchmarks/mixed_budget.py``: its count by search).
LAST: list = [None]


@contextmanager
def budgeted(limit):
    """A plan under the retries' budget ``limit``: yields its :class:`Budget`. Nested (a plan inside a
    plan's search), the outer one counts."""
    if _current[0] is not None:
        yield _current[0]
        return
    b = Budget(limit)
    _current[0], LAST[0] = b, b
    saved = _search[0]
    try:
        yield b
    finally:
        _current[0], _search[0] = None, saved


def spent_refusal(b):
    """The :class:`~bipedlab.planning.PlanRefused` of a plan whose retries spent the budget ``b``: the plain
    search's refusal, its step and reason, and a clause naming the budget."""
    from ..planning.planner import PlanRefused

    return PlanRefused(f"{b.first}; its retries were stopped when they had spent their budget of {b.limit} "
                       f"simulated steps (retry_budget)")  # fmt: skip
