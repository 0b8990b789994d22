"""The compiled core's declared interface to Python: the ctypes signatures generated from the
C headers (``_csig.py``, by ``bipedlab._build``), the build's flags per compiler, and the typed
stub of ``simulate`` generated from the options table."""

from __future__ import annotations

import ctypes

import pytest

from bipedlab import _build, _ccore, _csig
from c_leaf import prototypes as leaf_prototypes  # the tests' own header parser (tests/c_leaf.py)

_LETTER = {ctypes.c_void_p: "p", ctypes.c_int: "i", ctypes.c_double: "d", None: ""}


def test_the_signatures_file_is_what_the_generator_writes_from_the_headers():
    assert _build.SIGNATURES.read_text() == _build.signatures_source(), (
        "src/bipedlab/_csig.py is stale: run `python -m bipedlab._build`"
    )
    assert _csig.SIGNATURES == _build.prototypes()
    assert {"bl_drive", "bl_split_log", "bl_mass_matrix_into", "bl_control_law"} <= set(_csig.SIGNATURES)


def test_the_signatures_agree_with_an_independent_parse_of_the_leaf_headers():
    leaf = leaf_prototypes()
    assert len(leaf) > 50
    for name, (ret, args) in leaf.items():
        assert _csig.SIGNATURES[name] == (_LETTER[ret], "".join(_LETTER[a] for a in args)), name


@pytest.mark.skipif(_ccore.load() is None, reason="the compiled core is not built")
def test_every_declared_function_is_in_the_library_with_its_declared_types():
    lib = _ccore.load()
    for name, (ret, args) in _csig.SIGNATURES.items():
        f = getattr(lib, name)
        assert _LETTER[f.restype] == ret and "".join(_LETTER[a] for a in f.argtypes) == args, name


def test_the_generator_refuses_an_unknown_type_and_a_conflicting_redeclaration(tmp_path, monkeypatch):
    monkeypatch.setattr(_build, "CSRC", tmp_path)
    header = "/* bl_ignored(float x); */\nint bl_ok(const double *x, int n,\n double h);\n"
    (tmp_path / "a.h").write_text(header)
    assert _build.prototypes() == {"bl_ok": ("i", "pid")}
    (tmp_path / "b.h").write_text("void bl_bad(float x);\n")
    with pytest.raises(ValueError, match="bl_bad"):
        _build.prototypes()
    (tmp_path / "b.h").write_text("int bl_ok(const double *x, int n, int h);\n")
    with pytest.raises(ValueError, match="declared twice"):
        _build.prototypes()


# -- the typed stub of simulate ---------------------------------------------------------------------
def _stub_functions() -> dict:
    import ast

    from bipedlab.sim import _gen_stub

    tree = ast.parse(_gen_stub.STUB.read_text())
    return {node.name: node for node in tree.body if isinstance(node, ast.FunctionDef | ast.ClassDef)}


def test_the_stub_is_what_the_generator_writes_from_the_options_table():
    from bipedlab.sim import _gen_stub

    assert _gen_stub.STUB.read_text() == _gen_stub.generate(), (
        "src/bipedlab/sim/simulate.pyi is stale: run `python -m bipedlab.sim._gen_stub`"
    )


def test_the_stub_declares_every_option_with_its_annotation_and_default_and_every_public_name():
    import ast
    import importlib
    import inspect

    from bipedlab.sim import options

    sim = importlib.import_module("bipedlab.sim.simulate")
    defs = _stub_functions()
    assert set(sim.__all__) - {"MIN_PERIOD", "MAX_LOG_BYTES"} <= set(defs)
    fields = [f.target.id for f in defs["SimOptions"].body if isinstance(f, ast.AnnAssign)]
    assert fields == list(options.NAMES)  # the record's fields, in the table's order
    for name in ("simulate", "prepare"):
        args = defs[name].args
        runtime = inspect.signature(getattr(sim, name)).parameters
        assert [a.arg for a in args.args] == ["model", "controller"]
        assert [a.arg for a in args.kwonlyargs] == [p for p in runtime if p not in ("model", "controller")]
        for arg, default in zip(args.kwonlyargs, args.kw_defaults, strict=True):
            if arg.arg in options.BY_NAME:
                o = options.BY_NAME[arg.arg]
                hint = ast.unparse(ast.parse(o.annotation, mode="eval").body)
                assert ast.unparse(arg.annotation) == hint, o.name
                assert ast.literal_eval(default) == o.default, o.name
                assert runtime[arg.arg].annotation == o.annotation and runtime[arg.arg].default == o.default


def test_help_and_inspect_still_show_every_option():
    import inspect
    import pydoc

    from bipedlab import simulate
    from bipedlab.sim import options

    text = pydoc.render_doc(simulate, renderer=pydoc.plaintext)
    params = inspect.signature(simulate).parameters
    for o in options.OPTIONS:
        assert params[o.name].default == o.default
        assert f"{o.name}: {o.annotation!r} = {o.default!r}" in text.replace("\n", ""), o.name
        assert f"{o.name} : {o.type}" in text  # its numpydoc entry
