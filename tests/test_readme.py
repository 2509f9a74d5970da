"""The README's table of what ships is the one scripts/readme_table.py generates from auv_bringup.catalog.

The catalog is what `auv list` prints, so README, command line and packaged files cannot disagree:
a shipped file added, removed or re-described without regenerating the README fails here.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from auv_bringup import catalog

pytestmark = pytest.mark.unit

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
MAX_README_LINES = 250  # the README is a front door; reference lives in docs/


def _table_script():
    spec = importlib.util.spec_from_file_location("readme_table", REPO / "scripts" / "readme_table.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_readme_table_is_the_generated_one():
    table = _table_script()
    assert table.current_block(README.read_text()) == table.render(), (
        "README.md's table of what ships is stale: run .venv/bin/python scripts/readme_table.py")


def test_generated_table_lists_every_shipped_entry_once():
    block = _table_script().render()
    summarised = 0
    for kind in catalog.KINDS:
        entries = catalog.entries(kind, reproduction=False)
        assert entries, f"catalog kind {kind} is empty"
        for entry in entries:
            assert block.count(f"| `{entry.name}` |") >= 1, f"{kind} {entry.name} missing from the table"
        cases = len(catalog.entries(kind)) - len(entries)
        if cases:  # the reproduction scenarios/missions: one row with their count
            summarised += 1
            assert f"| `{catalog.REPRODUCTION_PREFIX}*` ({cases}) |" in block, f"{kind}: no row for the {cases} cases"
    rows = [line for line in block.splitlines() if line.startswith("| `")]
    assert len(rows) == sum(len(catalog.entries(kind, reproduction=False)) for kind in catalog.KINDS) + summarised


def test_check_mode_flags_a_stale_block(tmp_path, monkeypatch):
    table = _table_script()
    stale = README.read_text().replace("| `default` |", "| `no_such_scenario` |", 1)
    assert table.updated(stale) == README.read_text()  # regenerating repairs it
    copy = tmp_path / "README.md"
    copy.write_text(stale)
    monkeypatch.setattr(table, "README", copy)
    assert table.main(["--check"]) == 1
    assert table.main([]) == 0 and table.main(["--check"]) == 0


def test_readme_is_a_front_door():
    lines = README.read_text().splitlines()
    assert len(lines) <= MAX_README_LINES, f"README.md has {len(lines)} lines, at most {MAX_README_LINES}"


def test_readme_quotes_the_two_commands_as_the_scripts_are():
    text = README.read_text()
    for script in ("scripts/run_mission.sh", "scripts/test.sh"):
        assert (REPO / script).is_file()
        assert f"\n{script} " in text, f"README does not give the command {script}"
