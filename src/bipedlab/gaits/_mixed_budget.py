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

**The plan's memo** (D97 (refusefast)). The retries search the same staircase again from step 1, and where
their designs and tiers agree with an earlier search's they simulate the same steps from the same states:
each one-step simulation of a plan (the ``step`` closure of ``mixed_staircase._mixed_search``, through which
the deep tier's look-ahead and the cross tier's pairs go too) is kept in the plan's :class:`Budget`, keyed
by what it depends on exactly (:func:`sim_key`: the reference table's bytes, the start state's bytes, the
step's index, the plan's model, rises, tread and outputs), and a search that asks for it again is handed
the kept result and margin (its arrays read-only) instead of simulating; so are the whole-plan walks
(:func:`walk_key`) and the candidate steps' builds (:func:`kept`, ``tzafestas.stair_gait``,
``descent_step``, ``transit_step``, ``climb_transit_step``). Every plan and every refusal's words are those
of the planner without it, bit for bit; the budget counts only the steps simulated anew (a recalled one
is counted in ``repeats``), so a retry that repeats its predecessors reaches further for the same budget.
The searched tier's simplex (``_mixed_transit``'s ``score``) keeps its tries too (D128 (keptspeed):
:func:`try_context`, :meth:`Budget.tried`), but each still draws a step from the budget as before, so the
count of a plan that never stopped is unchanged; only a retry resumed after its share (D120) counts its
kept tries as repeats, and so goes on where it stopped at the cost of its new tries.

The budget's state is a context variable (:func:`current`): each thread has its own plan under way, and a
plan inside a plan's search has a :class:`Budget` of its own whose draws count against the outer one's
too. The memo lives and dies with its plan: nothing is shared between plans or threads, and when the plan
ends its memo and builds are freed (its counts stay; D105 (memofix)).
"""

from __future__ import annotations

import copy
import functools
import sys
from collections import OrderedDict
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import fields, is_dataclass

import numpy as np

#: The retries' budget (simulated steps) per stair of the staircase, at least :data:`RETRY_LEAST` and at
#: most :data:`RETRY_MOST` (D89, ``benchmarks/mixed_budget.py``; a simulated step of a plan, its candidate's
#: build included, costs ~3.5-4.5 ms of CPU on the C core). The most a retried plan of the tests spent:
#: 113.5 a stair (100 uniform descents, seed 3, the deep retry: 11350), 109 (50, seed 3: 5461), 93 (the
#: junction stop's 1 cm walk: 4663), 395 for 3 stairs (a transit retry); 150 a stair leaves a third more.
#: The floor, 4000 since D91 (lowcross; 2000 in D89): the cross tier's two grid rows spend 3030 and 3760
#: for 4 stairs; a refused 4-stair staircase then costs at most ~12 s of CPU (D91).
#: D97 (refusefast), the memo counting only new simulations: re-measured on what the accepted retried plans
#: now spend anew, and kept: the most is 110 a stair (50 uniform descents to -0.0475 m, seed 6, the deep
#: retry: 5503, was 6301 with its repeats), so 150 still leaves a third; the floor's grid rows 2109 and 2984.
RETRY_PER_STAIR, RETRY_LEAST, RETRY_MOST = 150, 4000, 30000


class BudgetSpent(Exception):
    """The retries' budget is spent (``args[0]``: the :class:`Budget`). Not a ValueError: no retry's
    ``except`` catches it, so the plan stops where it is (``mixed_staircase_gait`` turns it into the first
    refusal of the plan whose budget it is; a plan inside it passes it on)."""


class ShareSpent(Exception):
    """A retry of a staircase of both signs drew its share of the budget (``args[0]``: the :class:`Budget`;
    :func:`shared`, D120 (budgetsplit)). Not a ValueError, as :class:`BudgetSpent`: no search's ``except``
    catches it, so the retry stops where it is and the plan's retry chain goes on to the next retry (it is
    resumed with the rest of the budget if every later one is refused too)."""


class Stalled(ShareSpent):
    """A retry of a staircase of both signs whose furthest step has not grown for its stall clock's steps
    (:func:`stalling`, D135 (smallchain)): stopped as at its share (a :class:`ShareSpent`, so the plan's retry
    chain goes on to the next retry and the stopped one is resumed with the rest of the budget, where every
    later one is refused too)."""


class Budget:
    """The simulated steps of one plan: ``limit`` for the retries (None: no limit), the count of each
    search (``by``, keyed by :func:`label`), the first refusal, each search's record (:func:`begin`), and
    the plan's memo of simulations and builds (D97 (refusefast)). ``parent``: the budget of the plan this
    one is planned inside (its draws count there too)."""

    def __init__(self, limit, parent=None):
        self.limit, self.spent, self.by, self.parent = limit, 0, {}, parent
        self.search = "plain"  # the search under way (:func:`label`): what :meth:`draw` counts against
        self.first = None  # the plain search's refusal
        self.searches = []  # each search's name, tiers, design rises, designs, reach, refusal (:func:`begin`)
        self.skipped = []  # the searches not run: they would have repeated one before them
        self.memo = OrderedDict()  # D97 (refusefast): the simulations by what they depend on (sim_key),
        self.memo_bytes = 0  # the least recently recalled first, at most MEMO_BYTES of results kept
        self.repeats = {}  # the steps each search drew from the memo, not simulated (:meth:`recall`)
        self.builds = {}  # and each candidate step built (:func:`kept`), by its builder and arguments
        self.rebuilt = 0  # the builds drawn from it, not built again
        self.cap = None  # D120: where the retry under way stops (its share, :func:`shared`), None: no share
        self.stopped = []  # and the retries stopped there, to be resumed: (reach, order, name, resume)
        self.tries = {}  # D128: the searched tier's tries (score, clean) by what they depend on (tried)
        self.resumed = False  # D128: the stopped retries are being resumed (``mixed_staircase._resumed``)
        self.tries_recalled = 0  # D128: the tries handed their kept outcome, not simulated again
        # D135 (smallchain): the stall clock of the retry under way (:func:`stalling`): [its steps, the
        # furthest step the retry reached, ``spent`` just before the draw (or recall) that first reached it,
        # the staircase's stairs], or None
        self.stall = None

    @property
    def reached(self):
        """The furthest step the plain search simulated (its index; the whole plan: n), -1 before any."""
        plain = self.searches[0] if self.searches and self.searches[0]["search"] == "plain" else None
        return -1 if plain is None else plain["reach"]

    @property
    def start(self):
        """The plain search's design of the starting step (None before it began)."""
        plain = self.searches[0] if self.searches and self.searches[0]["search"] == "plain" else None
        return None if plain is None else plain["designs"][0]

    def _reach(self, step):
        if step is not None and self.searches:
            self.searches[-1]["reach"] = max(self.searches[-1]["reach"], step)
            # D135: the retry reached further, or walked a whole plan (each walk is news: one that fails
            # sends the search back, and no step after it can be further): the clock starts again
            if self.stall is not None and (step > self.stall[1] or step >= self.stall[3]):
                self.stall[1:3] = step, self.spent

    def draw(self, n=1, step=None, search=None):
        """Count ``n`` simulated steps of ``search`` (default: the one under way); raise
        :class:`BudgetSpent` where a retry passes the limit (this plan's, or that of a plan it is inside).
        ``step``: the index of the step simulated (the search's reach)."""
        search = self.search if search is None else search
        self.by[search] = self.by.get(search, 0) + n
        self._reach(step)
        if search != "plain":
            self.spent += n
            if self.limit is not None and self.spent > self.limit:
                raise BudgetSpent(self)
            if self.cap is not None and self.spent > self.cap:
                raise ShareSpent(self)
            if self.stall is not None and self.spent - self.stall[2] > self.stall[0]:
                raise Stalled(self)
        if self.parent is not None:  # a plan inside a plan: the outer one's budget counts it too
            self.parent.draw(n, None, search)

    def recall(self, key, n=1, step=None):
        """The kept outcome of the simulation ``key`` (:func:`sim_key`), counted as ``n`` repeated steps of
        the search under way (not drawn from the budget; ``step`` moves its reach as :meth:`draw` does), or
        None where it was not simulated yet."""
        kept = self.memo.get(key)
        if kept is not None:
            self.memo.move_to_end(key)
            self.repeats[self.search] = self.repeats.get(self.search, 0) + n
            self._reach(step)
        return kept

    def tried(self, key):
        """D128 (keptspeed): the kept outcome of the searched tier's try ``key`` (:func:`tried`), or None.
        Counted as the simplex counts a try (:meth:`draw`: a step of the budget, the count of a plan that
        never stopped as before D128), except in a retry resumed after its share (D120): there a kept try is
        counted as a recalled simulation is, a repeat of the search under way (the resumed retry goes on
        where it stopped at the cost of its new tries only)."""
        got = self.tries.get(key) if MEMO and key is not None else None
        if got is not None:
            self.tries_recalled += 1
        if got is not None and self.resumed:
            self.repeats[self.search] = self.repeats.get(self.search, 0) + 1
        else:
            self.draw()
        return got

    def keep_try(self, key, outcome):
        """Keep the outcome of the searched tier's try ``key`` (a few floats: at most :data:`TRIES_KEPT`
        of them, then the memo of tries starts afresh; a forgotten try is simulated, and drawn, again)."""
        if MEMO and key is not None:
            if len(self.tries) >= TRIES_KEPT:
                self.tries.clear()
            self.tries[key] = outcome

    def keep(self, key, outcome):
        """Keep ``outcome`` of the simulation ``key``, each :class:`~bipedlab.sim.result.Result` in it made
        read-only (:func:`_nbytes`); past :data:`MEMO_BYTES` of kept results the least recently recalled go
        (a later repeat of one is simulated, and counted, again: the same result)."""
        size = sum(_nbytes(x) for x in outcome)
        self.memo[key] = (outcome, size)
        self.memo_bytes += size
        while self.memo_bytes > MEMO_BYTES and len(self.memo) > 1:
            _, (_, gone) = self.memo.popitem(last=False)
            self.memo_bytes -= gone


#: The most bytes of simulated results one plan keeps (D97): a one-step result of tzafestas-small is ~78 kB,
#: so ~13 000 of them, about what a refused 50-stair plan simulates (plain search and retries); a longer one
#: forgets the least recently recalled. Per plan under way, so per planning thread (n threads planning at
#: once: up to n of these); freed when the plan ends (:func:`budgeted`, D105 (memofix)).
MEMO_BYTES = 1 << 30

#: The most tries of the searched tier one plan keeps (D128 (keptspeed): each its key, the parameters' bytes
#: beside a context shared by its search, and two numbers, ~0.5 kB: ~32 MB at most, beside MEMO_BYTES).
TRIES_KEPT = 1 << 16

#: Whether a plan keeps its one-step simulations for its later searches (D97 (refusefast)); False: each
#: search simulates afresh, as before D97 (``benchmarks/mixed_budget.py --no-memo``, the tests' comparison).
MEMO = True

#: The budget of the plan under way (None: none, the searches count nothing, as when a test calls a search
#: directly). A context variable: each thread (and each asyncio task) has its own, so two plans made at
#: once in two threads count apart; a plan inside a plan's search has its own, whose parent is the outer.
_CURRENT: ContextVar = ContextVar("mixed_budget", default=None)


def current():
    """The :class:`Budget` of the plan under way in this thread, or None."""
    return _CURRENT.get()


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
    b = _CURRENT.get()
    if b is None:
        return None
    b.search = search
    b.searches.append(dict(search=search, flags=flags, rises=list(design_rises), designs=list(designs),
                           reach=-1, refusal=None, drawn=b.spent))  # fmt: skip
    # (drawn: the retries' steps spent before it began, for the benchmark's steps by search, D120)
    if search == "plain":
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
    b = _CURRENT.get()
    if b is not None and b.searches and b.searches[-1]["refusal"] is None:
        b.searches[-1]["refusal"] = refusal
    return refusal


def draw(n=1, step=None):
    """Count ``n`` simulated steps of the search under way (a no-op with no budget under way)."""
    b = _CURRENT.get()
    if b is not None:
        b.draw(n, step)


def _bytes(a):
    """An array's exact identity: its dtype, shape and bytes (None: None)."""
    if a is None:
        return None
    a = np.asarray(a)
    return a.dtype.str, a.shape, a.tobytes()


def _floats(xs):
    """A tuple of floats (or None) exactly: each float's hex (which tells -0.0 from 0.0)."""
    return tuple(None if x is None else float(x).hex() for x in xs)


def sim_key(model, rises, tread, outputs, table, state, k):
    """What a mixed plan's one-step simulation (``mixed_staircase._mixed_search``'s ``step``) depends on,
    exactly (D97 (refusefast)): the plan's model, rises and tread (its terrain, its support weight), the
    outputs tracked (the starting step's), the reference table's knots and coefficients (their bytes), the
    start state's angles, rates, stance and foot (their bytes) and the step's index ``k``; the controller's
    bandwidth, the friction and the checks are the module's constants. Two keys equal: the same simulation,
    bit for bit (the C core is deterministic)."""
    return (_hashed(model), tuple(rises), float(tread).hex(), _bytes(outputs), _bytes(table.knots),
            _bytes(table.coefficients), _bytes(state.theta), _bytes(state.dtheta), int(state.stance),
            _floats(state.foot), int(k))  # fmt: skip


def walk_key(model, rises, tread, first, tables):
    """What a mixed plan's whole-plan verification walk (``mixed_staircase._first_unplanned``) depends on,
    exactly: the plan's model, rises and tread, the starting step's state and outputs, every step's table."""
    return ("walk", _hashed(model), tuple(rises), float(tread).hex(), _bytes(first.outputs),
            _bytes(first.theta0), _bytes(first.dtheta0),
            tuple((_bytes(t.knots), _bytes(t.coefficients)) for t in tables))  # fmt: skip


def try_context(model, rises, tread, outputs, kind, j, th, dth, state):
    """What every try of one search of the searched tier (``_mixed_transit.searched_steps``) depends on
    besides its parameters, exactly (D128 (keptspeed)): the plan's model, rises, tread and outputs, the
    step's kind and index, the state it starts from (the relabelled ``th, dth`` its candidates are built
    from, and the simulation's ``state``); a try's key is this and the parameters' :func:`_exact` key."""
    return ("try", _hashed(model), tuple(rises), float(tread).hex(), _bytes(outputs), kind, int(j),
            _bytes(th), _bytes(dth), _bytes(state.theta), _bytes(state.dtheta), int(state.stance),
            _floats(state.foot))  # fmt: skip


def tried(key):
    """The kept outcome of the searched tier's try ``key`` in the plan under way, or None (not tried, or no
    plan under way: none kept); the try counted either way (:meth:`Budget.tried`)."""
    b = _CURRENT.get()
    if b is None:
        return None
    return b.tried(key)


def keep_try(key, outcome):
    """Keep ``outcome`` of the searched tier's try ``key`` for the plan under way (:meth:`Budget.keep_try`).
    """
    b = _CURRENT.get()
    if b is not None:
        b.keep_try(key, outcome)


def _nbytes(x):
    """The bytes of a result's array fields (0 for anything else), formed or not; the result made read-only
    as it is counted (``sim.simulate.freeze_result``: a kept simulation is handed to every search that repeats
    it, and none may change it; the fields a one-step run defers are made read-only as they are formed, not
    formed here, D117 (refusespeed2))."""
    if not hasattr(x, "impacts"):
        return 0
    from ..sim.simulate import freeze_result

    return freeze_result(x)


def recall(key, n=1, step=None):
    """The kept outcome of the simulation ``key`` of the plan under way (``n`` simulated steps: counted as
    repeats, :meth:`Budget.recall`), or None: not simulated yet, or no plan under way (no memo; a search
    called directly)."""
    b = _CURRENT.get()
    got = None if b is None or not MEMO else b.recall(key, n, step)
    return None if got is None else got[0]


def keep(key, outcome):
    """Keep ``outcome`` (a tuple: a simulation's result, margin, exception, ...) of the simulation ``key`` for
    the plan under way, each :class:`~bipedlab.sim.result.Result` in it read-only (:func:`_nbytes`)."""
    b = _CURRENT.get()
    if b is not None and MEMO:
        b.keep(key, outcome)  # each Result in it frozen there, as it is counted (_nbytes)


class _Hashed:
    """``x`` with its hash kept, as a key: equal to another exactly where ``x ==`` the other's, hashed as
    ``x`` is (so a key holding it finds what a key holding ``x`` found). For the plan's model: a frozen
    dataclass hashes its fields anew at every call (~15 us for tzafestas-small), and every simulation's key
    and every build's holds it (D107 (refusespeed))."""

    __slots__ = ("x", "h")

    def __init__(self, x):
        self.x, self.h = x, hash(x)  # TypeError where x is unhashable, as hash(x)

    def __hash__(self):
        return self.h

    def __eq__(self, other):
        return type(other) is _Hashed and (self.x is other.x or self.x == other.x)


#: id(x) -> (x, its :class:`_Hashed`): the models of the plans under way (a few; cleared past 64). The
#: entry holds x, so its id is not reused while the entry lives; a lookup checks the identity all the same.
_HASHED: dict = {}


def _hashed(x):
    """``x``'s :class:`_Hashed` key, made once per object (a frozen dataclass's hash does not change)."""
    got = _HASHED.get(id(x))
    if got is not None and got[0] is x:
        return got[1]
    w = _Hashed(x)
    if len(_HASHED) >= 64:
        _HASHED.clear()
    _HASHED[id(x)] = (x, w)
    return w


def _exact(x):
    """``x`` (an argument of a step's builder) as an exact, hashable key: arrays by their bytes, floats
    exactly (a nonzero, non-NaN float as itself: two such are equal only where their bits are; a zero or a
    NaN by its hex, which tells -0.0 from 0.0), each value tagged with its type's name (True is not 1, 0.5
    not float32(0.5)); TypeError where a value has no such key (the build is then made afresh).

    D128 (keptspeed): the keys of D97 by the same equality (two arguments' keys are equal exactly where they
    were), built by a dispatch on the exact type (:data:`_EXACT`) and without a hex per float."""
    t = type(x)
    if t is float:
        return ("float", x) if x and x == x else ("float", float.hex(x))
    f = _EXACT.get(t)
    if f is not None:
        return f(x)
    if is_dataclass(x) and not isinstance(x, type):  # a model (frozen: hashable), its hash kept
        _EXACT[t] = _dataclass_key  # is_dataclass reads the type only
        return (t.__name__, _hashed(x))
    if isinstance(x, np.ndarray):
        return ("array", x.dtype.str, x.shape, x.tobytes())
    if isinstance(x, (float, np.floating)):
        return (t.__name__, float(x).hex())
    if isinstance(x, (tuple, list)):
        return (t.__name__, tuple(_exact(v) for v in x))
    if isinstance(x, dict):
        return ("dict", tuple(sorted((k, _exact(v)) for k, v in x.items())))
    hash(x)  # a string, an int, None, ... of another type: themselves (TypeError if unhashable)
    return (t.__name__, x)


def _float64_key(x):
    return ("float64", x) if x and x == x else ("float64", float.hex(x))


def _dataclass_key(x):
    return (type(x).__name__, _hashed(x))


def _dict_key(x):
    # sorted by the names alone: the order sorting the (name, key) pairs gave (the names are distinct);
    # a float value keyed inline (most of a builder's options are)
    out = []
    for k in sorted(x):
        v = x[k]
        if type(v) is float:
            out.append((k, ("float", v) if v and v == v else ("float", float.hex(v))))
        else:
            out.append((k, _exact(v)))
    return ("dict", tuple(out))


#: :func:`_exact`'s keys by exact type (a subclass takes the checks after the table, as before D128); a
#: dataclass type is added when first met.
_EXACT: dict = {
    np.float64: _float64_key,
    tuple: lambda x: ("tuple", tuple(map(_exact, x))),
    list: lambda x: ("list", tuple(map(_exact, x))),
    dict: _dict_key,
    str: lambda x: ("str", x),
    int: lambda x: ("int", x),
    bool: lambda x: ("bool", x),
    type(None): lambda x: ("NoneType", None),
    np.ndarray: lambda x: ("array", x.dtype.str, x.shape, x.tobytes()),
}

_LEAVE = object()  # a type whose objects _fresh and _freeze leave as they are (nor look into)


def _plan_of(t):
    """What :func:`_fresh` and :func:`_freeze` do with an object of type ``t``, found once per type: the
    field names of a gaits dataclass (a gait, its reference, its tables), "seq" for a tuple or list (and
    their subclasses), "array" for an array, else :data:`_LEAVE`. A gaits dataclass is copied by
    ``object.__new__`` and its ``__dict__`` (what ``copy.copy`` does for a class that does not customise
    copying, checked here: else ``copy.copy`` itself)."""
    got = _PLANS.get(t)
    if got is None:
        if issubclass(t, np.ndarray):
            got = "array"
        elif issubclass(t, (tuple, list)):
            got = "seq"
        elif is_dataclass(t) and t.__module__.startswith("bipedlab.gaits"):
            plain = (t.__new__ is object.__new__ and t.__reduce_ex__ is object.__reduce_ex__
                     and t.__reduce__ is object.__reduce__ and "__copy__" not in dir(t)
                     and getattr(t, "__getstate__", object.__getstate__) is object.__getstate__
                     and not hasattr(t, "__setstate__") and not hasattr(t, "__slots__"))  # fmt: skip
            got = (tuple(f.name for f in fields(t)), plain)
        else:
            got = _LEAVE
        _PLANS[t] = got
    return got


_PLANS: dict = {}


def _freeze(x, seen):
    """Make every array reachable from ``x`` through tuples, lists and the gaits' dataclasses (a gait, its
    reference, its tables) read-only; a model or any other object is left as it is. (``kept`` calls it as
    ``_freeze(out, set())`` once per new build: benchmarks/plan_bits.py digests each build there.)"""
    _freeze_into(x, seen)


def _freeze_into(x, seen):
    if id(x) in seen:
        return
    plan = _PLANS.get(type(x)) or _plan_of(type(x))
    if plan is _LEAVE:
        return
    seen.add(id(x))
    if plan == "array":
        x.setflags(write=False)  # as ``x.flags.writeable = False``, in one call
    elif plan == "seq":
        for v in x:
            _freeze_into(v, seen)
    else:
        for name in plan[0]:
            _freeze_into(getattr(x, name), seen)


def _fresh(x):
    """A new object for each of ``x``'s gaits' dataclasses (a gait, its reference, its tables), their arrays
    shared (read-only): a kept build handed to a later caller is equal to the first caller's, not the same
    object, since a search may tell candidates apart by identity (``_mixed_cross.paired``)."""
    plan = _PLANS.get(type(x)) or _plan_of(type(x))
    if plan is _LEAVE or plan == "array":
        return x
    if plan == "seq":
        return type(x)(_fresh(v) for v in x)
    names, plain = plan
    if plain:
        y = object.__new__(type(x))
        y.__dict__.update(x.__dict__)
    else:
        y = copy.copy(x)
    for name in names:
        v = getattr(x, name)
        w = _fresh(v)
        if w is not v:
            object.__setattr__(y, name, w)
    return y


#: What a step's builder may raise from an unusual state (as ``mixed_staircase._FAILURES``): kept and raised
#: again to a search that repeats the build.
_BUILD_FAILURES = (ValueError, ArithmeticError)


def kept(build):
    """``build`` (a builder of a candidate step: ``tzafestas.stair_gait``, ``descent_step``, ...) made once
    per plan for each set of arguments (D97 (refusefast)): a retry of a mixed plan builds the same
    candidates from the same states as the searches before it, so each build (its result, or the
    ValueError it raised) is kept in the plan's :class:`Budget` and handed to every later call with equal
    arguments (:func:`_exact`), its arrays read-only and shared, its objects new (:func:`_fresh`). Outside
    a plan (no budget under way), or with an argument that has no exact key, it builds as before."""

    module, name = build.__module__, build.__qualname__

    @functools.wraps(build)
    def kept_build(*args, **kwargs):
        b = _CURRENT.get()
        if b is None or not MEMO:
            return build(*args, **kwargs)
        try:
            key = (module, name, _exact(args), _exact(kwargs))
        except TypeError:  # an argument with no exact key: built afresh
            return build(*args, **kwargs)
        hit = b.builds.get(key)
        if hit is not None:
            b.rebuilt += 1
            if hit[0]:
                return _fresh(hit[1])
            raise hit[1].with_traceback(None)  # its traceback would grow with each raise (and keep frames)
        try:
            out = build(*args, **kwargs)
        except _BUILD_FAILURES as e:
            # kept, and raised, without the frames it was raised through (the builder's, which it would
            # hold while kept; each raise again would add its own): e itself, hence no "from"
            b.builds[key] = (False, e)
            raise e.with_traceback(None)  # noqa: B904
        _freeze(out, set())
        b.builds[key] = (True, out)
        return out

    return kept_build


#: D120 (budgetsplit): (model, tread in mm) -> the first share of the budget each retry of a staircase of
#: **both signs** may draw (simulated steps a stair): a retry that has drawn its share without planning is
#: stopped, the next one runs, and the stopped ones are resumed afterwards (the furthest reaching first)
#: with what is left of the budget; the memo hands a resumed search every step it simulated before, so it
#: goes on where it stopped (docs/decisions.md D120). Each a third above the most that retry's accepted
#: plans of both signs were measured to spend anew in 50-stair flights (D89's rule): transit 4511 (90 a
#: stair), deep 3566 (71), cross 1868 (37), the climbs' 3015 (60); the joint search none measured (the
#: deep one's). A staircase whose budget is the floor (:data:`RETRY_LEAST`, up to 26 stairs) is not split:
#: its retries' measured needs are the floor's (the cross tier's grid rows, 2109 and 2984 of 4000 for 4
#: stairs, D91). tzafestas-human had none (D120: its transit retry planned a flight with 6458 new steps,
#: D116, a third above which is past the budget). D134 (humanshare): the transit retry's only, 75 a stair, a
#: third above the most its accepted plans of the human's flights spent anew once its own search runs
#: first at a slowed descent (over -0.045 ... -0.01 / 0.05 ... 0.11 m, seeds 0-9: 2796, seed 4); its other
#: retries draw no share (none is named: :func:`share_for`), as before.
#: D135 (smallchain): the sign-joint retry's share where it runs early (``_mixed_signjoint.early``): the deep
#: one's, as D127 tried it. D144 (long100): the paced transit search's (``_mixed_transit.paced_retry``), a
#: third above the one plan measured (the 100-stair flight at seed 0: 2662 new steps, 27 a stair).
#: D151 (humanflight), at the merge: the human's unplaced search (``_mixed_transit.unplaced_retry``), a third
#: above the most its plans spent anew (the -0.05 m flight at seed 8 with climbs to 0.11 m: 1651, 33 a stair),
#: so that refused it cannot spend the budget of the deep, own and cross retries after it (review11).
#: D156 (lowflights): the small biped's climbs' retry run first at a climb after a climb in the low family
#: (``_mixed_climbs.low_run``), a third above the one plan measured (the flight from 0.03 m at seed 6: 5037
#: new steps, 101 a stair).
RETRY_SHARES: dict = {("tzafestas-small", 362): {"transit": 120, "deep": 95, "cross": 50, "pair": 95,
                                                 "climbs": 80, "signjoint": 95, "pacedtransit": 36,
                                                 "lowclimbs": 134},
                      ("tzafestas-human", 533): {"transit": 75, "unplaced": 44}}  # fmt: skip


def share_for(key, retry, n_stairs):
    """The first share (simulated steps) of ``retry`` (a key of :data:`RETRY_SHARES`' entries) for the
    biped ``key`` (model, tread in mm) in a staircase of ``n_stairs`` stairs: None (no share: the whole
    budget) for a biped without shares, a retry its entry does not name (D134) or where the default budget
    is the floor, else its share a stair.
    The same whatever budget the plan was given, so a plan found under a budget is found under any larger
    one (:func:`needed`)."""
    shares = RETRY_SHARES.get(key)
    if shares is None or retry not in shares or RETRY_PER_STAIR * n_stairs <= RETRY_LEAST:
        return None
    return int(shares[retry] * n_stairs)


@contextmanager
def shared(steps):
    """The retry run in the block may draw ``steps`` more simulated steps (its share); past them its next
    draw raises :class:`ShareSpent`. Nested, the smaller share holds. A no-op with no plan under way."""
    b = _CURRENT.get()
    if b is None:
        yield None
        return
    old = b.cap
    b.cap = b.spent + steps if old is None else min(old, b.spent + steps)
    try:
        yield b
    finally:
        b.cap = old


#: D135 (smallchain): (model, tread in mm) -> the stall clock of the retries of a staircase of **both signs**
#: that have one (simulated steps a stair; each runs under its share too, :data:`RETRY_SHARES`): a retry
#: whose furthest step has not grown for as many new simulated steps as this is stopped (:class:`Stalled`)
#: as at its share, the next retry runs, and it is resumed (with no share and no clock) where every later
#: one is refused too. Measured (docs/decisions.md D135, 50-stair flights): the transit and sign-joint
#: retries that planned grew their furthest step at most 1621 and 1721 new steps apart (0.03 m seeds 3 and
#: 9), and those refused or stopped at their share sat still for 2001-4065 steps at the end (the transit
#: retry's later searches never passing its first's furthest step). Not the deep retry: one that planned a
#: flight (to -0.06 m, seed 0, with 30000) sat still past 2000 steps at step 29, and a clock of 40 a stair
#: there stopped it where it plans under the budget; nor the cross, joint and climbs' retries (not measured
#: to sit still where they were refused).
RETRY_STALL: dict = {("tzafestas-small", 362): {"transit": 40, "signjoint": 40}}


def stall_for(key, retry, n_stairs):
    """The stall clock (simulated steps) of the retry ``retry`` (a key of :data:`RETRY_SHARES`' entries) of
    the biped ``key`` (model, tread in mm) in a staircase of ``n_stairs`` stairs of both signs: None (no
    clock) where it has no share (:func:`share_for`) or no clock, else its :data:`RETRY_STALL` steps a
    stair. Like the shares, the same whatever budget the plan was given (:func:`needed` holds)."""
    per_stair = RETRY_STALL.get(key, {}).get(retry)
    if per_stair is None or share_for(key, retry, n_stairs) is None:
        return None
    return int(per_stair * n_stairs)


@contextmanager
def stalling(steps, n_stairs):
    """The retry run in the block is stopped (:class:`Stalled`) at the ``steps``-th new simulated step it
    draws after the one that took it furthest (over all its searches: the largest step index drawn or
    recalled) or walked a whole plan of the ``n_stairs`` stairs (D135 (smallchain)).
    ``steps`` None, or no plan under way: a no-op. Nested, the inner clock holds in the block (none nests
    today)."""
    b = _CURRENT.get()
    if b is None or steps is None:
        yield None
        return
    old = b.stall
    b.stall = [steps, -1, b.spent, n_stairs]
    try:
        yield b
    finally:
        b.stall = old


def refused(first):
    """The plain search refused with ``first``: the retries draw from the budget from now on."""
    b = _CURRENT.get()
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
    """A plan under the retries' budget ``limit``: yields its :class:`Budget`, the plan under way in this
    thread until the block ends. Nested (a plan inside a plan's search), the inner plan has a budget of its
    own (its searches, its memo, its first refusal), whose draws also count against the outer one's."""
    outer = _CURRENT.get()
    b = Budget(limit, parent=outer)
    if outer is None:
        LAST[0] = b
    token = _CURRENT.set(b)
    try:
        yield b
    finally:
        _CURRENT.reset(token)
        # the memo is the plan's only (up to MEMO_BYTES of results and every build): freed as it ends, the
        # counts kept (LAST holds the last plan's Budget for the benchmark and the tests)
        b.memo.clear()
        b.memo_bytes = 0
        b.builds.clear()
        b.tries.clear()
        # and its searches' refusals kept without the frames they were raised through (each search's, its
        # candidates' results with them); the words stay. Not the refusal this plan raises: the caller's.
        raised = sys.exc_info()[1]
        for e in (b.first, *(s["refusal"] for s in b.searches)):
            if e is not None and e is not raised:
                e.with_traceback(None)


#: (model, rises, tread) -> (the retries' steps a cached plan needed, the plain search's refusal's words): D97
#: (refusefast). ``mixed_staircase._mixed_plan`` and ``_mixed_climbs.climb_plan`` cache a plan by staircase,
#: whatever budget found it; the count is deterministic, so a plan whose retries spent S steps is found
#: under any budget >= S and refused under any smaller one, with the plain search's refusal and the clause
#: (:func:`spent_refusal`): :func:`needed` gives that refusal instead of the cached plan. A refusal is never
#: cached (an lru_cache keeps no exception), so a larger budget always searches again.
_NEEDED: dict = {}


def _needed_key(model, rises, tread, family):
    """:data:`_NEEDED`'s key: the staircase, and the plan's design family where it has one (D170)."""
    key = (model, tuple(rises), float(tread))
    return key if family is None else (*key, family)


def found(model, rises, tread, b, family=None):
    """The plan of ``b`` was found (or taken from the cache): remember what its retries spent. A plan taken
    from a cache (no search began) keeps what its search spent when it was made. ``family``: the plan's
    design family (``mixed_staircase_gait``'s; None: the table's), a plan of its own (D170)."""
    if b.searches and b.parent is None:
        if len(_NEEDED) >= 4096:  # bounded: the oldest go (a plan then found again costs its search)
            _NEEDED.pop(next(iter(_NEEDED)))
        # the refusal's words only (spent_refusal formats it): not the exception, its traceback and frames
        got = (b.spent, None if b.first is None else str(b.first))
        _NEEDED[_needed_key(model, rises, tread, family)] = got


def needed(model, rises, tread, limit, family=None):
    """The refusal of a cached plan of ``rises`` (of the design ``family``, D170) whose retries spent more
    than ``limit``, or None."""
    got = _NEEDED.get(_needed_key(model, rises, tread, family))
    if got is None or got[0] <= limit:
        return None
    b = Budget(limit)
    b.first = got[1]
    return spent_refusal(b)


def spent_refusal(b):
    """The :class:`~bipedlab.planning.PlanRefused` of a plan whose retries spent the budget ``b``: the plain
    search's refusal, its step and reason, and a clause naming the budget."""
    from ..planning.planner import PlanRefused

    return PlanRefused(f"{b.first}; its retries were stopped when they had spent their budget of {b.limit} "
                       f"simulated steps (retry_budget)")  # fmt: skip
