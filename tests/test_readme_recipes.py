"""The README's recipes, run as they stand, and what each must leave behind.

Every fenced block preceded by `<!-- recipe: NAME -->` in README.md is taken from the README itself
(so the README and this test cannot drift) and run with bash, in the README's order, from one fresh
folder with `.venv/bin` on the path: exit 0, then the files and lines it promises. A recipe added to
the README without checks here fails (`test_every_recipe_has_checks`), and so does a check whose
recipe is gone.
"""

from __future__ import annotations

import csv
import json
import os
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.graph

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
RECIPE = re.compile(r"<!-- recipe: ([a-z0-9-]+) -->\n```bash\n(.*?)\n```", re.S)
RECIPE_TIMEOUT = 900.0  # wall s per recipe: a busy 2-core machine


def readme_recipes() -> dict[str, str]:
    """name -> the recipe's shell text, in README order."""
    found = RECIPE.findall(README.read_text())
    names = [name for name, _ in found]
    assert len(set(names)) == len(names), f"README recipe names repeat: {names}"
    return dict(found)


def _summary(folder: Path) -> dict:
    return yaml.safe_load((folder / "summary.yaml").read_text())


def _messages(summary: dict) -> list[str]:
    return [f"{e['level']} {e['node']}: {e['message']}" for e in summary.get("events", [])]


def _check_fly(work: Path, output: str) -> None:
    run = work / "runs" / "demo"
    for name in ("summary.yaml", "metrics.json", "report.html", "bag/bag.mcap", "bag/metadata.yaml",
                 "config/vehicle.yaml", "config/mission.yaml", "config/scenario.yaml", "params.yaml"):
        assert (run / name).is_file(), f"runs/demo/{name} missing"
    summary = _summary(run)
    assert summary["mission_status"] == "completed" and summary["ok"] is True
    assert summary["engine"] == "batch" and summary["vehicle"] == "ibubble" and summary["mission"] == "default_survey"
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["cross_track_rms_straight"] == summary["cross_track_rms_straight"]
    assert "mission status" in output and "completed" in output


def _check_events(work: Path, output: str) -> None:
    run = work / "runs" / "t3"
    line = "thrusters: failed thrusters: T3"
    assert line in output, "the thruster failure was not printed while the run flew"
    events = _messages(_summary(run))
    assert any(m.startswith("WARN") and line in m for m in events), events
    assert "failed thrusters: T3" in (run / "report.html").read_text()


def _check_replay(work: Path, output: str) -> None:
    counts = dict(line.split() for line in output.splitlines() if line.startswith("/"))
    summary = _summary(work / "runs" / "demo")
    steps = round(summary["sim_time"] * 10) + 1  # one estimate and one /clock per 0.1 s control step, t = 0 included
    assert int(counts["/clock"]) == steps and int(counts["/auv/odometry/filtered"]) == steps
    assert int(counts["/auv/imu/data"]) > steps


def _check_reestimate(work: Path, output: str) -> None:
    assert re.search(r"live estimate: +horizontal RMS [0-9.]+ m", output)
    assert re.search(r"re-estimate: +horizontal RMS [0-9.]+ m", output)


def _check_rerun_law(work: Path, output: str) -> None:
    first = next(line for line in output.splitlines() if line.startswith("re-ran"))
    steps, identical = (int(x) for x in re.search(r"on (\d+) steps: (\d+) wrenches identical", first).groups())
    assert identical == steps > 0, first  # the recorded law reproduces the recorded wrench bit for bit
    with (work / "tdc_wrench.csv").open() as f:
        rows = list(csv.reader(f))
    assert len(rows) == steps + 1  # header + one row per step


def _check_compare(work: Path, output: str) -> None:
    out = work / "runs" / "cmp"
    with (out / "comparison.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert sorted(r["law"] for r in rows) == ["pid", "tdc"]
    assert (out / "comparison.md").is_file() and list(out.glob("*.png"))


def _check_campaign(work: Path, output: str) -> None:
    out = work / "runs" / "campaigns" / "short"
    with (out / "campaign.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 4 and {r["status"] for r in rows} == {"finished"}, rows
    assert {(r["law"], r["seed"]) for r in rows} == {("pid", "1"), ("pid", "2"), ("tdc", "1"), ("tdc", "2")}
    assert (out / "boxplots.png").is_file()


def _check_fleet(work: Path, output: str) -> None:
    run = work / "runs" / "fleet1"
    summary = _summary(run)
    assert sorted(summary["vehicles"]) == ["auv1", "auv2"]
    assert all(v["mission_status"] == "completed" for v in summary["vehicles"].values())
    for ns in ("auv1", "auv2"):
        assert (run / "reports" / ns / "report.html").is_file()


def _check_live(work: Path, output: str) -> None:
    summary = _summary(work / "runs" / "live")
    assert summary["mode"] == "free_running" and summary["mission_status"] == "completed"
    events = " | ".join(_messages(summary))
    assert "pid.surge.kp = 3.0 accepted" in events, events
    assert "pause" in events and "resume" in events, events


CHECKS: dict[str, Callable[[Path, str], None]] = {
    "fly": _check_fly, "events": _check_events, "replay": _check_replay, "reestimate": _check_reestimate,
    "rerun-law": _check_rerun_law, "compare": _check_compare, "campaign": _check_campaign,
    "fleet": _check_fleet, "live": _check_live,
}


def test_every_recipe_has_checks():
    assert list(readme_recipes()) == list(CHECKS), "README recipes and this test's checks differ (names or order)"


def test_recipes_use_only_the_auv_command():
    for name, text in readme_recipes().items():
        for line in text.splitlines():
            command = line.split("#")[0].strip()
            if command and not command.startswith(("auv ", "export ", "cat ", "wait")) and "<<" not in line:
                assert not command.startswith(("python", ".venv", "scripts/")), f"recipe {name}: {line}"


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("recipes")


def _environment() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "AUV_RUNS_DIR"}  # runs/ of the recipe's own folder
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return env


@pytest.mark.parametrize("name", list(CHECKS))
def test_recipe(name: str, workdir: Path):
    recipes = readme_recipes()
    assert name in recipes, f"README has no recipe '{name}'"
    script = f"source {REPO / 'scripts' / 'ros_env.sh'}\nset -eo pipefail\n{recipes[name]}\n"
    proc = subprocess.run(["bash", "-c", script], cwd=workdir, env=_environment(), capture_output=True,
                          text=True, timeout=RECIPE_TIMEOUT)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"recipe {name} exited {proc.returncode}:\n{output[-4000:]}"
    CHECKS[name](workdir, output)
