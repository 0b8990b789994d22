"""The README and the user guide say what is true: their examples run, the Quick start is the
two commands CI runs, the gallery and links exist, the lists match the registries."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).parents[1]
README = (ROOT / "README.md").read_text()
GUIDE = sorted((ROOT / "docs" / "guide").glob("*.md"))
EXAMPLES = [p for p in GUIDE if "```python" in p.read_text()]


def _python_blocks(text: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", text, re.S)


def _section(title: str) -> str:
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", README, re.S | re.M)
    assert match, f"README has no section {title!r}"
    return match.group(1)


@pytest.mark.usefixtures("restore_registries")
def test_readme_python_blocks_run():
    blocks = _python_blocks(README)
    assert len(blocks) >= 2
    namespace: dict = {}
    exec(compile("\n".join(blocks), "README.md", "exec"), namespace)  # noqa: S102
    assert namespace["r"].status.name == "COMPLETED_STEPS"


def test_quick_start_is_two_commands_the_first_is_the_walk():
    commands = re.findall(r"```bash\n(.*?)```", _section("Quick start"), re.S)
    assert [c.strip() for c in commands] == [
        "python3 -m venv .venv && .venv/bin/pip install -e . && .venv/bin/bipedlab walk",
        'python3 -m venv .venv && .venv/bin/pip install --no-compile -e ".[test]"'
        " && .venv/bin/pytest -n auto",
    ]
    ci = (ROOT / ".ci" / "run").read_text()
    assert ".venv/bin/bipedlab walk" in ci and 'pip install -q --no-compile -e ".[test]"' in ci
    assert re.search(r"^\.venv/bin/pytest -n auto$", ci, re.M)  # the README's tests, as written
    # The install line is the README's, quiet (D61: --no-compile in both)
    assert re.search(r'^\.venv/bin/pip install -q --no-compile -e "\.\[test\]"$', ci, re.M)


def test_gallery_images_and_links_exist():
    targets = re.findall(r"\]\(([^)#]+)\)", README)
    assert any(t.endswith(".gif") for t in targets) and any(t.endswith(".png") for t in targets)
    for target in targets:
        assert (ROOT / target).is_file(), target
    for page in [*GUIDE, ROOT / "docs" / "index.md"]:
        for target in re.findall(r"\]\(([^)#:]+)\)", page.read_text()):
            path = page.parent / target
            if path.parent == ROOT / "docs" / "notebooks":  # the site's copy of examples/notebooks/
                path = ROOT / "examples" / "notebooks" / path.name
            assert path.is_file(), f"{page.name}: {target}"


def test_readme_lists_every_model_controller_and_study():
    # In a fresh interpreter: the tests register toy studies and controllers of their own.
    code = (
        "import json; from bipedlab import models, scenario, studies; "
        "print(json.dumps(models.names() + scenario.controller_names() + studies.names()))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    listed = _section("What is in it")
    for name in json.loads(out.stdout):
        assert f"`{name}`" in listed, name


def test_the_worked_examples_are_there():
    assert {p.name for p in EXAMPLES} >= {"concepts.md", "your-own-controller.md", "adding-a-model.md"}


@pytest.mark.usefixtures("restore_registries")
@pytest.mark.parametrize("page", EXAMPLES, ids=lambda p: p.name)
def test_guide_examples_run(page):
    blocks = _python_blocks(page.read_text())
    namespace: dict = {}
    exec(compile("\n".join(blocks), str(page), "exec"), namespace)  # noqa: S102
