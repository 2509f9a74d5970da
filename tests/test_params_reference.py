"""The generated parameter reference (scripts/export_params.py) is current, documents every key, and each
node's commented params file is a params file the graph takes as it is.

ros_ws/src/<package>/params/<node>.yaml and docs/parameters.md must equal a fresh export of the nodes'
ParamSpec tables (as tests/test_config_schemas.py does for the JSON schemas). Each params file goes
through bringup's --params-file check (unknown node or key, type, range, the law and EKF cores) and
yields exactly the defaults its comments state; all five together fly a short batch run.
"""

from __future__ import annotations

import re

import pytest
import yaml
from conftest import load_script

from auv_bringup.graph import RUN_DESCRIPTION_PARAMETERS, GraphRun, RunOptions
from auv_bringup.parameters import graph_parameter_specs

pytestmark = pytest.mark.graph
export_params = load_script("export_params")

SPECS = graph_parameter_specs()
KEY = re.compile(r"^    (# )?([A-Za-z0-9_.]+):( |$)")
FACTS = ("type: ", "unit: ", "default: ", "accepts: ", "read-only: ")


def test_shipped_reference_equals_a_fresh_export() -> None:
    fresh = export_params.generated()
    assert set(fresh) == {export_params.params_path(n) for n in SPECS} | {export_params.DOC}
    for path, text in fresh.items():
        assert path.is_file(), f"{path} missing: run scripts/export_params.py"
        assert path.read_text(encoding="utf-8") == text, f"{path} is stale: run scripts/export_params.py"
    assert export_params.main(["--check"]) == 0


@pytest.mark.parametrize("node", sorted(SPECS))
def test_every_key_has_its_comment_block(node: str) -> None:
    lines = export_params.params_path(node).read_text(encoding="utf-8").splitlines()
    assert lines[lines.index(f"/**/{node}:") + 1] == "  ros__parameters:"
    keys = []
    for i, line in enumerate(lines):
        match = KEY.match(line)
        if not match or match.group(2) not in SPECS[node]:
            continue
        name, commented = match.group(2), bool(match.group(1))
        keys.append(name)
        block = []
        for above in reversed(lines[:i]):
            if not above.startswith("    # "):
                break
            block.insert(0, above[6:])
        text = " ".join(block)
        assert SPECS[node][name].description.split()[0] in text, f"{name}: no meaning above it"
        for fact in FACTS:
            assert fact in text, f"{name}: no '{fact.strip()}' in its comment"
        # commented out exactly when bringup owns it or it has no default to give
        assert commented == (name in RUN_DESCRIPTION_PARAMETERS or SPECS[node][name].default is None), name
    assert keys == list(SPECS[node]), "every declared parameter, in the table's order"


@pytest.mark.parametrize("node", sorted(SPECS))
def test_each_params_file_passes_the_graphs_check_with_its_stated_defaults(node: str, tmp_path) -> None:
    path = export_params.params_path(node)
    run = GraphRun(RunOptions(name="check", runs_dir=tmp_path, params_files=[path], engine="batch"))
    ((checked_path, values),) = run.checked_params_files
    assert checked_path == path
    expected = {name: spec.coerce(spec.default) for name, spec in SPECS[node].items()
                if name not in RUN_DESCRIPTION_PARAMETERS and spec.default is not None}
    assert values == {node: expected}
    # what the file says a key's default is, it is
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert data[f"/**/{node}"]["ros__parameters"] == expected


def test_all_five_params_files_fly_a_short_run(tmp_path) -> None:
    files = [export_params.params_path(node) for node in SPECS]
    summary = GraphRun(RunOptions(name="params", runs_dir=tmp_path, params_files=files, engine="batch",
                                  sim_time=2.0, progress=False)).execute()
    assert summary["error"] is None, summary["error"]
    assert summary["sim_time"] == pytest.approx(2.0) and not summary["crashed_nodes"]
