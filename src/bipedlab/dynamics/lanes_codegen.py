"""Source generator of the lane-vectorised state derivative (:mod:`bipedlab.dynamics.lanes`).

The scalar kernel (:func:`bipedlab.dynamics.kernels.state_derivative_fused_into`) advances one
robot; a sweep advances many robots of one structure with different parameters. Written with
the robot index innermost ("lanes") and every intermediate a scalar local, the same arithmetic
compiles to SIMD instructions that evaluate several robots at once. LLVM vectorises that loop
only when (i) the trip count and every offset are compile-time constants and (ii) all loads
and stores go through one array (otherwise it needs run-time alias checks between every pair
of accessed rows and gives up: "too many memory checks needed"). Both are easiest to meet with
generated straight-line code, so this module writes it, and ``_lanes_generated.py`` holds the
output, checked in so that numba can cache it (a test regenerates it and compares).

The arithmetic is that of ``kernels._mass_entry``, ``_bias_row``, ``_force_row`` and
``_ldl_solve`` (Tzafestas eq. (6)-(10)), regrouped where that saves operations, the lanes
being bound by their count: the bias row's j-factors formed once for all rows, the torque
and gravity terms (``forces_<n>_<k>``) once per held torque rather than per derivative, the
pivot update as one multiply-subtract. Lanes agree with the scalar kernel to rounding (FMA
contraction and the regrouping round differently; tests/test_lanes.py: 1e-13).

Regenerate with ``python -m bipedlab.dynamics.lanes_codegen > src/bipedlab/dynamics/_lanes_generated.py``.
The same statements in C, for the C lane loop (``_csrc/lanes.c``, D40 (clanes)), with the lane
layout and the lane plant's and loop's constants: ``python -m bipedlab.dynamics.lanes_codegen --c``
writes ``_csrc/lanes_generated.h`` (:func:`c_header`; a test regenerates and compares).
"""

from __future__ import annotations

import re

from .layout import HEADER

#: Robots per kernel call (one 512-bit or two 256-bit vectors of float64).
LANES = 8
#: Model sizes (links, inputs) generated: the catalogue's 5-link and 3-link bipeds.
SIZES = ((5, 4), (3, 3))
#: Pairs (i, j), i > j, whose mass-matrix entry vanishes identically: in absolute angles the
#: torso and the swing leg hang from the hip and move no common body, so M_ij = 0 for any
#: parameters (Tzafestas eq. (7); Featherstone's branch-induced sparsity). Links are ordered
#: stance leg from the foot up, torso, swing leg from the hip down (layout.py). The kernels
#: leave these terms out; :func:`tree_zeros_hold` checks a packed array has them.
ZERO_PAIRS = {5: ((3, 2), (4, 2)), 3: ((2, 1),)}
#: Elimination order of the lanes' LDL^T solve: the kinematic tree's leaves first (torso,
#: swing tibia, swing femur, stance femur, stance tibia), so that the factor keeps the zeros
#: (no fill-in) and the solve skips their terms.
ORDER = {5: (2, 4, 3, 1, 0), 3: (1, 2, 0)}


def tree_zeros_hold(P) -> bool:
    """True if the packed array ``P`` (one model, one stance) has exact zeros at
    :data:`ZERO_PAIRS` in the upper triangle of M (the triangle the kernels read)."""
    n = int(P[0])
    oM = HEADER + 2 * n
    return all(P[oM + j * n + i] == 0.0 for i, j in ZERO_PAIRS.get(n, ()))


def used_parameters(n: int, k: int) -> list:
    """Indices of the packed array ``P`` the derivative reads, in the lane block's row order."""
    osx = HEADER
    osy, oM = osx + n, osx + 2 * n
    omu = oM + n * n
    oE = omu + 3 * n
    rows = [1] + [osx + i for i in range(n)] + [osy + i for i in range(n)]
    rows += [oM + i * n + j for i in range(n) for j in range(i, n)]
    rows += [omu + i for i in range(n)] + [oE + i * k + j for i in range(n) for j in range(k)]
    return rows


def layout(n: int, k: int) -> dict:
    """Row offsets of the lane buffer: parameters, state, sin, cos, tau, derivative, ok, and
    the force rows ``f`` = E tau and ``q`` = -g mu that ``forces_<n>_<k>`` derives from the
    parameters and torques (constant while the torques are held: written once per call, read
    by every derivative)."""
    npar = len(used_parameters(n, k))
    o = {"par": 0, "x": npar}
    o["s"] = o["x"] + 2 * n
    o["c"] = o["s"] + n
    o["tau"] = o["c"] + n
    o["dx"] = o["tau"] + k
    o["ok"] = o["dx"] + 2 * n
    o["f"] = o["ok"] + 1
    o["q"] = o["f"] + n
    o["rows"] = o["q"] + n
    return o


def _forces_body(n: int, k: int) -> list:
    """Statements of the force rows: f_i = (E tau)_i (kernels._force_row), q_i = -g mu_i."""
    omu = HEADER + 2 * n + n * n
    oE = omu + 3 * n
    out = []
    for i in range(n):
        out.append("f = 0.0")
        for j in range(k):
            out.append(f"f += p{oE + i * k + j} * t{j}")
        out.append(f"f{i} = f")
        out.append(f"q{i} = -p1 * p{omu + i}")
    return out


def _body(n: int, k: int) -> list:
    """Straight-line statements of one lane's derivative (locals p<i> are P[i], f<i> and q<i>
    the force rows of :func:`_forces_body`)."""
    osx = HEADER
    osy, oM = osx + n, osx + 2 * n
    out = []
    e = out.append
    for i in range(n):
        e(f"ax{i} = p{osx + i} * c{i}")
        e(f"by{i} = p{osy + i} * s{i}")
    zero = set(ZERO_PAIRS[n])
    # D's diagonal and lower triangle (kernels._mass_lower / _mass_entry(P, s, c, n, j, i)),
    # the identically zero entries left out.
    for i in range(n):
        for j in range(i):
            if (i, j) not in zero:
                cross = f"ax{j} * (p{osx + i} * c{i}) + by{j} * (p{osy + i} * s{i})"
                e(f"a{i}{j} = p{oM + j * n + i} * ({cross})")
        e(f"a{i}{i} = p{oM + i * n + i}")
    # E tau - (h + G), row by row (kernels._force_row, _bias_row). The bias row's terms
    # M_ij (by_i sy_j c_j - ax_i sx_j s_j) w_j^2 share their j-factors across the rows i:
    # with u_j = sy_j c_j w_j^2 and v_j = sx_j s_j w_j^2 formed once,
    # (h + G)_i = by_i (sum_j M_ij u_j - g mu_i) - ax_i sum_j M_ij v_j (the same sum, about
    # half the operations), and with f = E tau and q = -g mu from the force rows,
    # b_i = f_i + ax_i sum_j M_ij v_j - by_i (q_i + sum_j M_ij u_j). Rounded in another order
    # than the scalar kernel's: lanes agree with it to rounding.
    for j in range(n):
        e(f"ww{j} = w{j} * w{j}")
        e(f"u{j} = (p{osy + j} * c{j}) * ww{j}")
        e(f"v{j} = (p{osx + j} * s{j}) * ww{j}")
    for i in range(n):
        e(f"gu = q{i}")
        first = True
        for j in range(n):
            if j != i and (max(i, j), min(i, j)) not in zero:
                m = oM + min(i, j) * n + max(i, j)
                e(f"gu += p{m} * u{j}")
                e(f"gv {'=' if first else '+='} p{m} * v{j}")
                first = False
        e(f"b{i} = f{i} + ax{i} * gv - by{i} * gu")
    out += _solve_lines(n, ORDER[n], zero)
    return out


def _solve_lines(n: int, order: tuple, zero: set) -> list:
    """LDL^T of D with forward substitution, then the back substitution (kernels._ldl_solve,
    _ldl_back), in the elimination ``order``, leaving out every product with a known zero.

    Position i of the permuted system is link ``order[i]``: its entries ``m<i><j>`` start as
    D's (``a<..>``), its right-hand side ``z<i>`` as b's. An entry is known zero when D's is
    (``zero``) and no update fills it in; with the tree's leaves first none does, so the
    factor keeps D's zeros. A symmetric permutation leaves positive definiteness (every pivot
    > 0) unchanged. The solution goes back into ``b<link>``.
    """
    out = []
    e = out.append

    def entry(i, j):  # D's name for positions i > j
        a, b = order[i], order[j]
        return None if (max(a, b), min(a, b)) in zero else f"a{max(a, b)}{min(a, b)}"

    nz = set()  # positions (i, j), i > j, of the factor's nonzero entries
    for i in range(n):
        for j in range(i):
            if entry(i, j) is not None or any((i, q) in nz and (j, q) in nz for q in range(j)):
                nz.add((i, j))
    for i in range(n):
        e(f"y = b{order[i]}")
        e(f"d = a{order[i]}{order[i]}")
        for j in range(i):
            if (i, j) not in nz:
                continue  # stays zero: nothing to eliminate
            start = entry(i, j)
            terms = [q for q in range(j) if (i, q) in nz and (j, q) in nz]
            if start is None:
                q = terms.pop(0)
                e(f"v = -(m{q}{i} * m{j}{q})")
            else:
                e(f"v = {start}")
            for q in terms:
                e(f"v -= m{q}{i} * m{j}{q}")  # W_iq L_jq
            if any((i, r) in nz and (r, j) in nz for r in range(j + 1, i)):
                e(f"m{j}{i} = v")  # W_ij, read by the later columns of row i
            e(f"lij = v * m{j}{j}")
            e(f"m{i}{j} = lij")
            e(f"y -= lij * z{j}")
            # W_ij L_ij: one multiply-subtract (the scalar kernel's (W_ij W_ij) / d_j form is
            # for latency; the lanes are bound by throughput).
            e("d -= v * lij")
        e("ok = ok and d > 0.0")
        e(f"m{i}{i} = 1.0 / d")
        e(f"z{i} = y")
    for i in range(n - 1, -1, -1):
        e(f"v = z{i} * m{i}{i}")
        for q in range(n - 1, i, -1):
            if (q, i) in nz:
                e(f"v -= m{q}{i} * z{q}")
        e(f"z{i} = v")
    for i in range(n):
        e(f"b{order[i]} = z{i}")
    return out


def _reads(lines: list) -> set:
    """The names a block of statements uses (to load only the parameters it reads)."""
    return set(re.findall(r"\b[a-z]+\d+\b", " ".join(line.split("=", 1)[1] for line in lines if "=" in line)))


def _parameter_loads(n: int, k: int, used: set, lanes: int, ind: str) -> list:
    """The statements ``p<i> = B[...]`` loading the parameters in ``used`` from their rows."""
    par = layout(n, k)["par"]
    return [
        f"{ind}p{idx} = B[{(par + row) * lanes} + r]"
        for row, idx in enumerate(used_parameters(n, k))
        if f"p{idx}" in used
    ]


def forces_source(n: int, k: int, lanes: int = LANES) -> str:
    """Source of ``forces_<n>_<k>(B)``: the force rows f = E tau, q = -g mu of B's lanes."""
    o = layout(n, k)
    L = lanes
    body = _forces_body(n, k)
    used = _reads(body)
    src = [
        "@njit(**_VEC)",
        f"def forces_{n}_{k}(B):",
        f'    """The force rows f = E tau and q = -g mu of {L} {n}-link robots in the lane buffer B."""',
        f"    for r in range({L}):",
    ]
    ind = "        "
    src += _parameter_loads(n, k, used, L, ind)
    for j in range(k):
        src.append(f"{ind}t{j} = B[{(o['tau'] + j) * L} + r]")
    src += [ind + line for line in body]
    for i in range(n):
        src.append(f"{ind}B[{(o['f'] + i) * L} + r] = f{i}")
        src.append(f"{ind}B[{(o['q'] + i) * L} + r] = q{i}")
    return "\n".join(src) + "\n"


def function_source(n: int, k: int, lanes: int = LANES) -> str:
    """Source of ``derivative_<n>_<k>(B)``: the derivative of ``lanes`` robots in buffer B,
    whose force rows ``forces_<n>_<k>`` has written for the torques held."""
    o = layout(n, k)
    L = lanes
    body = _body(n, k)
    used = _reads(body)
    src = [
        "@njit(**_VEC)",
        f"def derivative_{n}_{k}(B):",
        f'    """dx = (dtheta, theta_ddot) of {L} {n}-link robots, in place in the lane buffer B',
        f'    (its force rows written by forces_{n}_{k})."""',
        f"    for r in range({L}):",
    ]
    ind = "        "
    src += _parameter_loads(n, k, used, L, ind)
    for i in range(n):
        src.append(f"{ind}w{i} = B[{(o['x'] + n + i) * L} + r]")
        src.append(f"{ind}s{i} = B[{(o['s'] + i) * L} + r]")
        src.append(f"{ind}c{i} = B[{(o['c'] + i) * L} + r]")
        src.append(f"{ind}f{i} = B[{(o['f'] + i) * L} + r]")
        src.append(f"{ind}q{i} = B[{(o['q'] + i) * L} + r]")
    src.append(f"{ind}ok = True")
    src += [ind + line for line in body]
    for i in range(n):
        src.append(f"{ind}B[{(o['dx'] + i) * L} + r] = w{i}")
        src.append(f"{ind}B[{(o['dx'] + n + i) * L} + r] = b{i}")
    src.append(f"{ind}B[{o['ok'] * L} + r] = 1.0 if ok else 0.0")
    return "\n".join(src) + "\n"


def module_source() -> str:
    """The whole ``_lanes_generated.py``."""
    head = [
        '"""GENERATED by ``python -m bipedlab.dynamics.lanes_codegen``: do not edit.',
        "",
        "Lane-vectorised state derivatives; see :mod:`bipedlab.dynamics.lanes_codegen`.",
        '"""',
        "",
        "from .._jit import njit",
        "",
        "# FMA contraction as the scalar integrator's kernel; no other fast-math liberty.",
        '_VEC = dict(cache=True, nogil=True, error_model="numpy", _nrt=False, fastmath={"contract"})',
        f"LANES = {LANES}",
        "",
    ]
    parts = ["\n".join(head)]
    for n, k in SIZES:
        parts.append("\n" + forces_source(n, k))
        parts.append("\n" + function_source(n, k))
    return "\n".join(parts)


# -- the same kernels in C (_csrc/lanes_generated.h, for the C lane loop _csrc/lanes.c) ----------

#: The C header the generator writes (``python -m bipedlab.dynamics.lanes_codegen --c``).
C_HEADER = "lanes_generated.h"


def _hex(v: float) -> str:
    """A double exactly, as a C hex literal (parenthesised when negative, for any context)."""
    h = float(v).hex()
    return f"({h})" if h.startswith("-") else h


def _c_statement(line: str, declared: set) -> str:
    """One generated Python statement as C: ``x = e`` declares x (a double) the first time;
    ``ok = ok and t`` becomes ``ok &= (t)`` (ok an int). The expressions are the same text:
    the generator writes only products, sums, negations and comparisons, whose C reading is
    Python's (left to right, the same parentheses), so the arithmetic is the same."""
    name, op, expr = re.match(r"(\w+) ([-+]?=) (.*)", line).groups()
    if name == "ok":
        assert expr.startswith("ok and "), line
        return f"ok &= ({expr[len('ok and '):]});"
    if op == "=" and name not in declared:
        declared.add(name)
        return f"double {name} = {expr};"
    return f"{name} {op} {expr};"


def _c_loads(n: int, k: int, used: set, lanes: int, ind: str, declared: set) -> list:
    par = layout(n, k)["par"]
    out = []
    for row, idx in enumerate(used_parameters(n, k)):
        if f"p{idx}" in used:
            declared.add(f"p{idx}")
            out.append(f"{ind}const double p{idx} = B[{(par + row) * lanes} + r];")
    return out


def c_forces_source(n: int, k: int, lanes: int = LANES) -> str:
    """C of ``bl_lane_forces_<n>_<k>(B)``: :func:`forces_source`'s statements, lane loop innermost."""
    o = layout(n, k)
    L = lanes
    body = _forces_body(n, k)
    declared: set = set()
    src = [
        f"/* forces_{n}_{k}: the force rows f = E tau and q = -g mu of {L} {n}-link robots in B. */",
        f"static inline void bl_lane_forces_{n}_{k}(double *restrict B) {{",
        f"    for (int r = 0; r < {L}; r++) {{",
    ]
    ind = "        "
    src += _c_loads(n, k, _reads(body), L, ind, declared)
    for j in range(k):
        declared.add(f"t{j}")
        src.append(f"{ind}const double t{j} = B[{(o['tau'] + j) * L} + r];")
    src += [ind + _c_statement(line, declared) for line in body]
    for i in range(n):
        src.append(f"{ind}B[{(o['f'] + i) * L} + r] = f{i};")
        src.append(f"{ind}B[{(o['q'] + i) * L} + r] = q{i};")
    src += ["    }", "}"]
    return "\n".join(src) + "\n"


def c_function_source(n: int, k: int, lanes: int = LANES) -> str:
    """C of ``bl_lane_derivative_<n>_<k>(B)``: :func:`function_source`'s statements."""
    o = layout(n, k)
    L = lanes
    body = _body(n, k)
    declared: set = set()
    src = [
        f"/* derivative_{n}_{k}: dx = (dtheta, theta_ddot) of {L} {n}-link robots, in place in B (its",
        f" * force rows written by bl_lane_forces_{n}_{k}); the ok row 1.0 where D was positive definite. */",
        f"static inline void bl_lane_derivative_{n}_{k}(double *restrict B) {{",
        f"    for (int r = 0; r < {L}; r++) {{",
    ]
    ind = "        "
    src += _c_loads(n, k, _reads(body), L, ind, declared)
    for i in range(n):
        for name, row in (("w", o["x"] + n + i), ("s", o["s"] + i), ("c", o["c"] + i), ("f", o["f"] + i),
                          ("q", o["q"] + i)):  # fmt: skip
            declared.add(f"{name}{i}")
            src.append(f"{ind}double {name}{i} = B[{row * L} + r];")
    src.append(f"{ind}int ok = 1;")
    src += [ind + _c_statement(line, declared) for line in body]
    for i in range(n):
        src.append(f"{ind}B[{(o['dx'] + i) * L} + r] = w{i};")
        src.append(f"{ind}B[{(o['dx'] + n + i) * L} + r] = b{i};")
    src.append(f"{ind}B[{o['ok'] * L} + r] = ok ? 1.0 : 0.0;")
    src += ["    }", "}"]
    return "\n".join(src) + "\n"


def c_header() -> str:
    """The whole ``_csrc/lanes_generated.h``: the lane buffer's layout and the used-parameter
    rows of each size, the lane kernels, and the constants of the lane plant and loop
    (:mod:`bipedlab.dynamics.lanes`, :mod:`bipedlab.sim._lanes_loop`), so that the C side
    writes none of them by hand. The state's slots come from ``schema.h``."""
    import math

    from ..sim import _core as C
    from ..sim import _lanes_loop as LL
    from . import kernels as K
    from . import lanes as LN

    if LL.X_NO_SCREEN != C.X_SPARE:
        raise ValueError("_lanes_loop.X_NO_SCREEN is no longer X_SPARE: update c_header")
    out = [
        "/* GENERATED by ``python -m bipedlab.dynamics.lanes_codegen --c`` (dynamics/lanes_codegen.py):",
        " * do not edit; tests/test_c_lanes.py regenerates it and compares. The lane-vectorised state",
        " * derivatives of dynamics/_lanes_generated.py, the same statements in C, and the lane",
        " * plant's and loop's constants (dynamics/lanes.py, sim/_lanes_loop.py). */",
        "#ifndef BIPEDLAB_LANES_GENERATED_H",
        "#define BIPEDLAB_LANES_GENERATED_H",
        "",
        "#include \"schema.h\"",
        "",
        f"#define BL_LANES {LANES}",
        "/* lanes.MAX_CHAIN, SINCOS_MAX; kernels.SHIFT_MAX */",
        f"#define BL_LANE_MAX_CHAIN {LN.MAX_CHAIN}",
        f"#define BL_LANE_SINCOS_MAX {_hex(LN.SINCOS_MAX)}",
        f"#define BL_LANE_SHIFT_MAX {_hex(K.SHIFT_MAX)}",
        "/* lanes.sincos: Cody-Waite pi/2, 2/pi, the Taylor coefficients (sine k = 1..8, cosine k = 2..9) */",
        f"#define BL_LANE_PIO2_HI {_hex(LN._PIO2_HI)}",
        f"#define BL_LANE_PIO2_MID {_hex(LN._PIO2_MID)}",
        f"#define BL_LANE_PIO2_LO {_hex(LN._PIO2_LO)}",
        f"#define BL_LANE_TWO_OVER_PI {_hex(2.0 / math.pi)}",
    ]
    for i, v in enumerate(LN._SIN, 1):
        out.append(f"#define BL_LANE_S{i} {_hex(v)}")
    for i, v in enumerate(LN._COS, 2):
        out.append(f"#define BL_LANE_C{i} {_hex(v)}")
    out.append("/* lanes._shifted's reciprocals 1/3!, 1/5!, 1/7!, 1/9!, 1/4!, 1/6!, 1/8! */")
    for name in ("_R3", "_R5", "_R7", "_R9", "_R4", "_R6", "_R8"):
        out.append(f"#define BL_LANE{name} {_hex(getattr(LN, name))}")
    out += [
        "/* _lanes_loop: the screen's slack and watched-point capacity, its scalar rows, the",
        " * state slot that turns the screen off */",
        f"#define BL_LANE_SLACK {_hex(LL.SLACK)}",
        f"#define BL_LANE_NW_MAX {LL.NW_MAX}",
    ]
    for name in ("S_MG", "S_FY", "S_HGT", "S_MU", "S_HIPMIN", "S_ARMD", "S_DIR", "S_ARMED", "S_GUARD",
                 "S_APPLIES", "S_SIZE"):  # fmt: skip
        out.append(f"#define BL_LANE_{name} {getattr(LL, name)}")
    out += ["#define BL_LANE_X_NO_SCREEN BL_X_SPARE", ""]
    for n, k in SIZES:
        o = layout(n, k)
        rows = used_parameters(n, k)
        out.append(f"/* the lane buffer of the {n}-link, {k}-input size (layout()), in rows of BL_LANES */")
        for key in ("x", "s", "c", "tau", "dx", "ok", "f", "q", "rows"):
            out.append(f"#define BL_LANE_{key.upper()}_{n}_{k} {o[key]}")
        out.append(f"#define BL_LANE_NPAR_{n}_{k} {len(rows)}")
        out.append("/* the packed-parameter index of each parameter row (used_parameters) */")
        out.append(f"static const int BL_LANE_PROW_{n}_{k}[{len(rows)}] = {{{', '.join(map(str, rows))}}};")
        out.append("")
        out.append(c_forces_source(n, k))
        out.append(c_function_source(n, k))
    out += ["#endif", ""]
    return "\n".join(out)


if __name__ == "__main__":  # pragma: no cover - the regeneration command
    import sys

    if "--c" in sys.argv[1:]:
        from pathlib import Path

        path = Path(__file__).resolve().parent.parent / "_csrc" / C_HEADER
        path.write_text(c_header())
        print(f"wrote {path}")
    else:
        print(module_source(), end="")
