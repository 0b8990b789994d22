"""Build the compiled core: every ``src/bipedlab/_csrc/*.c`` into one shared library inside
the package (``bipedlab._ccore_lib``, loaded with ctypes by :mod:`bipedlab._ccore`); how, and
with which flags: ``src/bipedlab/_build.py``. Without a C compiler the extension's build fails
softly (``optional``): bipedlab then runs on numba and says so once.
"""

import importlib.util
from pathlib import Path

from setuptools import setup

ROOT = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("_bipedlab_build", ROOT / "src" / "bipedlab" / "_build.py")
_build = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_build)

setup(ext_modules=[_build.extension(ROOT)])
