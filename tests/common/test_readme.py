"""The README and docs/ show what the code computes, not a copy that has drifted, and
stay inside the repository."""

import re
import subprocess

import pytest
from conftest import ROOT
from ship_motion_pkg.table2_comparison import comparison_markdown, table2_comparison

CONFTEST, THIS = "tests/conftest.py", "tests/common/test_readme.py"
DOCS = (
    "interfaces",
    "ship_motion",
    "arm_dynamics",
    "controllers",
    "recording",
    "performance",
    "validation",
    "campaigns",
)


@pytest.mark.slow
def test_the_validation_table2_is_the_current_comparison():
    assert comparison_markdown(table2_comparison()).strip() in (ROOT / "docs" / "validation.md").read_text()


def test_readme_names_every_node_with_a_venv_command():
    from workspace_layout import node_executables

    readme = (ROOT / "README.md").read_text()
    for package, exe in node_executables():
        assert f"shipsim-run {package} {exe}" in readme, f"README has no venv command for {package}/{exe}"


def test_readme_is_short_and_links_every_document():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 175
    for name in DOCS:
        assert f"(docs/{name}.md)" in readme and (ROOT / "docs" / f"{name}.md").is_file(), name


def test_readme_and_docs_have_no_template_placeholders_left():
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        left = re.findall(r"\{[a-z][a-z0-9_]*\}", path.read_text())
        assert not left, f"{path.name} still has placeholders: {left}"


def test_project_files_point_at_nothing_outside_the_repository():
    # tests/conftest.py names the one outside fixture folder.
    files = subprocess.run(
        ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    pattern = re.compile(r"\.\./shared|ARCHITECTURE\.md|ROADMAP|\bissues?\b", re.IGNORECASE)
    found = []
    for name in files:
        if name in (CONFTEST, THIS) or not name.endswith(
            (".py", ".md", ".yaml", ".toml", ".ini", ".txt", ".in")
        ):
            continue
        path = ROOT / name
        if path.is_file():
            found += [
                f"{name}: {line.strip()}"
                for line in path.read_text(errors="replace").splitlines()
                if pattern.search(line)
            ]
    assert not found, "\n".join(found)
