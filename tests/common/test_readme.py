"""README shows what the code computes, not a copy that has drifted."""

import pytest
from conftest import ROOT
from ship_motion_pkg.table2_comparison import comparison_markdown, table2_comparison


@pytest.mark.slow
def test_readme_table2_is_the_current_comparison():
    assert comparison_markdown(table2_comparison()).strip() in (ROOT / "README.md").read_text()


def test_readme_names_every_node_with_a_venv_command():
    from workspace_layout import node_executables

    readme = (ROOT / "README.md").read_text()
    for package, exe in node_executables():
        assert f"shipsim-run {package} {exe}" in readme, f"README has no venv command for {package}/{exe}"


def test_readme_has_no_template_placeholders_left():
    import re

    readme = (ROOT / "README.md").read_text()
    left = re.findall(r"\{[a-z][a-z0-9_]*\}", readme)
    assert not left, f"README still has placeholders: {left}"
