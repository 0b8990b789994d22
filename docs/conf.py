"""Sphinx configuration: the API reference from the numpydoc docstrings, plus the Markdown guides.

Build it with ``python -m sphinx -W -b html docs docs/_build/html`` (README, "Documentation").
Why Sphinx with numpydoc and the PyData theme rather than MkDocs: docs/decisions.md, D21.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
# The notebooks walk the bipeds; numba must not start a thread pool per build process. Only
# before numba is imported: a process that has numba running already (a test loading this file)
# would have its next compile raise "Cannot set NUMBA_NUM_THREADS to a different value once the
# threads have been launched" (D133).
if "numba" not in sys.modules:
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import bipedlab  # noqa: E402

# The notebooks live in examples/notebooks (where a user finds them); the site renders copies.
_NOTEBOOKS = Path(__file__).resolve().parent / "notebooks"
_NOTEBOOKS.mkdir(exist_ok=True)
for _nb in sorted((ROOT / "examples" / "notebooks").glob("*.ipynb")):
    (_NOTEBOOKS / _nb.name).write_bytes(_nb.read_bytes())

project = "bipedlab"
author = "the bipedlab developers"
copyright = "2026, the bipedlab developers"
release = bipedlab.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_nb",
]

# Markdown (the guides, the reproductions, the decisions) through MyST; notebooks through
# MyST-NB, executed at every build so that a broken notebook fails the build (and CI).
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 600
nb_execution_show_tb = True

root_doc = "index"
exclude_patterns = ["_build", "**/.ipynb_checkpoints"]
suppress_warnings = ["myst.xref_missing"] if os.environ.get("BIPEDLAB_DOCS_LENIENT") else []

autodoc_typehints = "none"  # the numpydoc "Parameters" sections carry the types
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

html_theme = "pydata_sphinx_theme"
html_title = "bipedlab"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
}
# An explicit mode: opened from file:// (no stored preference) the theme would otherwise log
# "invalid theme mode" as a console error.
html_context = {"default_mode": "light"}
html_static_path = []


def _plain_text_pipes(app, what, name, obj, options, lines):
    """Docstrings write absolute values and norms as |x| (plain text for a reader at a prompt);
    in reStructuredText ``|x|`` is a substitution, so the pipes are escaped here. No docstring
    of bipedlab uses a substitution or a grid table."""
    for i, line in enumerate(lines):
        if "|" in line:
            lines[i] = line.replace("\\|", "|").replace("|", "\\|")


def _numpydoc_template_once():
    """numpydoc's ``get_doc_object``, its docstring template compiled once per builder.

    numpydoc (1.11) makes a new template loader and jinja environment for every docstring it
    formats and compiles ``numpydoc_docstring.rst`` again there: ~700 compiles a build of this
    site, ~2 s of the build's ~40 s of CPU (measured: D126). The template is a
    list of the sections' names and reads nothing of the object, so one compiled copy renders
    the same text; what follows the template's compile is numpydoc's own call, unchanged.

    Guarded (D131 (review8)): the rest of that call is written out here as numpydoc 1.11 has it, so
    another numpydoc (pyproject allows >= 1.6) is left as it is, numpydoc's own call for every
    docstring (the same pages, ~2 s slower), as is one whose call leaves no ``config["template"]``."""
    import numpydoc
    from numpydoc import docscrape, docscrape_sphinx
    from numpydoc import numpydoc as nd

    if numpydoc.__version__.split(".")[:2] != ["1", "11"]:  # the version whose call was read
        return
    original = docscrape_sphinx.get_doc_object
    compiled = {}

    def get_doc_object(obj, what=None, doc=None, config=None, builder=None):
        config = {} if config is None else config
        key = id(builder)
        if compiled.get(key, True) is None:  # numpydoc's call made no template to keep: its own each time
            return original(obj, what=what, doc=doc, config=config, builder=builder)
        if key not in compiled:  # numpydoc's own call makes the template the first time
            result = original(obj, what=what, doc=doc, config=config, builder=builder)
            compiled[key] = config.get("template")
            return result
        config["template"] = compiled[key]
        return docscrape.get_doc_object(obj, what=what, doc=doc, config=config,
                                        class_doc=docscrape_sphinx.SphinxClassDoc,
                                        func_doc=docscrape_sphinx.SphinxFunctionDoc,
                                        obj_doc=docscrape_sphinx.SphinxObjDoc)  # fmt: skip

    nd.get_doc_object = get_doc_object  # the name numpydoc's docstring hook calls


def setup(app):
    app.connect("autodoc-process-docstring", _plain_text_pipes)
    _numpydoc_template_once()
