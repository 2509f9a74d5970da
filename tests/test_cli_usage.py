"""`auv` as a user meets it without a graph: --help on every verb, `auv list` equal to the catalog, bad usage
as exit 2 and one line, a closed pipe as no error, shell completion; and the verbs' pure parts (message
formatting, the rate meter, the not-found hints, the mission-state events)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import click
import pytest

from auv_bringup.catalog import KINDS, entries
from auv_bringup.cli import main
from auv_bringup.cli.app import auv

pytestmark = pytest.mark.unit

AUV = Path(sys.executable).with_name("auv")


def run(capsys, *args: str) -> tuple[int, str, str]:
    """`auv ARGS` in-process through the console script's own entry point (exit status, stdout, stderr)."""
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def verbs(group: click.Group, prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Every command path of the tree, groups included: ('list',), ('topic', 'echo'), ..."""
    out = []
    for name, command in sorted(group.commands.items()):
        out.append((*prefix, name))
        if isinstance(command, click.Group):
            out += verbs(command, (*prefix, name))
    return out


ALL_VERBS = verbs(auv)


def test_the_tree_holds_the_issue_s_verbs() -> None:
    for path in [("list",), ("topic", "list"), ("topic", "echo"), ("topic", "hz"), ("param", "list"),
                 ("param", "get"), ("param", "set"), ("param", "describe"), ("diag",), ("mission", "replace"),
                 ("mission", "pause"), ("mission", "resume"), ("mission", "abort"), ("bag", "info"),
                 ("bag", "play"), ("bench",), ("run",), ("compare",), ("campaign",)]:
        assert path in ALL_VERBS


@pytest.mark.parametrize("path", [(), *ALL_VERBS], ids=lambda p: " ".join(p) or "auv")
def test_every_verb_answers_help_with_exit_0(capsys, path: tuple[str, ...]) -> None:
    code, out, err = run(capsys, *path, "--help")
    assert code == 0, err
    assert "usage" in out.lower() and not err


def test_mission_replace_help_shows_its_options(capsys) -> None:
    code, out, _ = run(capsys, "mission", "replace", "--help")
    assert code == 0 and "--point X Y DEPTH" in out and "--mission NAME|PATH" in out and "--namespace" in out


@pytest.mark.parametrize("kind", KINDS)
def test_list_is_the_catalog(capsys, kind: str) -> None:
    shipped = entries(kind)
    code, out, _ = run(capsys, "list", kind)
    assert code == 0
    lines = out.splitlines()
    assert [line.split()[0] for line in lines] == [e.name for e in shipped]
    assert [line.split(None, 1)[1] for line in lines] == [e.description for e in shipped]
    code, out, _ = run(capsys, "list", kind, "--json")
    assert code == 0
    assert json.loads(out) == [{"name": e.name, "description": e.description,
                                "path": str(e.path) if e.path else None} for e in shipped]


@pytest.mark.parametrize("kind", ["vehicles", "missions", "campaigns"])
def test_every_packaged_file_says_what_it_is_in_a_sentence(kind: str) -> None:
    import yaml

    for e in entries(kind):
        described = yaml.safe_load(e.path.read_text()).get("description")
        assert described == e.description, f"{e.path.name}: no description field"
        assert described.endswith(".") and len(described.split()) >= 6, f"{e.path.name}: {described!r}"


@pytest.mark.parametrize("args", [
    ("list",), ("list", "robots"), ("frobnicate",), ("topic", "hz"), ("param", "get", "controller"),
    ("param", "set", "controller", "controller"), ("topic", "hz", "imu/data", "--window", "1"),
    ("mission", "replace"), ("mission", "replace", "--point", "1", "2"),
    ("mission", "replace", "--point", "0", "5", "2", "--mission", "square_small"),
    ("mission", "replace", "--mission", "no_such_mission"), ("diag", "--namespace", "9bad"),
    ("bag", "info", "/nonexistent/bag"), ("list", "laws", "--jsn"),
], ids=" ".join)
def test_bad_usage_is_exit_2_and_one_line(capsys, args: tuple[str, ...]) -> None:
    code, out, err = run(capsys, *args)
    assert code == 2, err
    assert not out and err.count("\n") == 1 and err.startswith("auv"), err
    assert "Traceback" not in err


def test_a_live_verb_without_a_domain_refuses_to_guess(capsys, monkeypatch) -> None:
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    for args in (("topic", "list"), ("param", "get", "controller", "controller"), ("diag",),
                 ("mission", "pause")):
        code, _, err = run(capsys, *args)
        assert code == 2 and "ROS_DOMAIN_ID" in err and err.count("\n") == 1, err


def test_a_bad_domain_is_named(capsys, monkeypatch) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "banana")
    code, _, err = run(capsys, "topic", "list")
    assert code == 2 and "ROS_DOMAIN_ID" in err and err.count("\n") == 1, err


@pytest.mark.parametrize("args", [("list", "laws"), ("list", "scenarios", "--json"), ("--help",),
                                  ("run", "--help"), ("bag", "info", "--help")], ids=" ".join)
def test_a_pipe_closed_before_the_output_is_not_an_error(args: tuple[str, ...]) -> None:
    """`auv list laws | head -1` for real: the reader is gone before auv writes (it takes a second to start)."""
    proc = subprocess.Popen([str(AUV), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0 and err == "", err


def test_head_sees_the_first_line() -> None:
    done = subprocess.run(f"'{AUV}' list laws | head -1; exit ${{PIPESTATUS[0]}}", shell=True,
                          executable="/bin/bash", capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stderr == ""
    assert done.stdout.split()[0] == entries("laws")[0].name


def test_shell_completion_through_the_documented_variable() -> None:
    env = {**os.environ, "_AUV_COMPLETE": "bash_source"}
    source = subprocess.run([str(AUV)], env=env, capture_output=True, text=True, timeout=120)
    assert source.returncode == 0 and "_auv_completion" in source.stdout
    env = {**os.environ, "_AUV_COMPLETE": "bash_complete", "COMP_WORDS": "auv list mi", "COMP_CWORD": "2"}
    words = subprocess.run([str(AUV)], env=env, capture_output=True, text=True, timeout=120)
    assert words.returncode == 0 and "plain,missions" in words.stdout.splitlines()
    env = {**env, "COMP_WORDS": "auv to", "COMP_CWORD": "1"}
    words = subprocess.run([str(AUV)], env=env, capture_output=True, text=True, timeout=120)
    assert words.stdout.splitlines() == ["plain,topic"]
    code = subprocess.run([str(AUV), "--help"], capture_output=True, text=True, timeout=120)
    assert "_AUV_COMPLETE=bash_source auv" in code.stdout


# ---------------------------------------------------------------------------- the verbs' pure parts


def test_messages_print_as_yaml_in_field_order() -> None:
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from nav_msgs.msg import Odometry

    from auv_bringup.cli.topic import format_yaml, message_to_plain

    odom = Odometry()
    odom.header.stamp.sec, odom.header.frame_id = 12, "map"
    odom.pose.pose.position.x = 1.5
    plain = message_to_plain(odom)
    assert list(plain) == ["header", "child_frame_id", "pose", "twist"]
    assert plain["pose"]["covariance"] == [0.0] * 36 and plain["header"]["stamp"] == {"sec": 12, "nanosec": 0}
    text = format_yaml(plain)
    assert "  covariance: [0.0, 0.0," in text and "    position:\n      x: 1.5\n" in text
    diag = DiagnosticArray(status=[DiagnosticStatus(level=DiagnosticStatus.WARN, name="thrusters", message="T3",
                                                    values=[KeyValue(key="k", value="v")])])
    status = message_to_plain(diag)["status"][0]
    assert status["level"] == 1 and status["values"] == [{"key": "k", "value": "v"}]
    assert "- level: 1" in format_yaml(message_to_plain(diag))


def test_rate_meter_takes_the_stamps_in_order_and_once() -> None:
    from auv_bringup.cli.topic import RateMeter

    meter = RateMeter(window=20)
    stamps = [k * 20_000_000 for k in range(30)]  # 50 Hz
    for t in stamps[10:] + stamps[:10]:  # a burst out of order (a late-joining transient-local history)
        meter.add(("header stamps", t))
        meter.add(("header stamps", t))  # a re-delivery is not a message more
    report = meter.report()
    assert report["window"] == 20 and report["rate_hz"] == pytest.approx(50.0)
    assert report["min_s"] == pytest.approx(0.02) and report["std_s"] == pytest.approx(0.0, abs=1e-12)
    assert RateMeter(5).report() is None


def test_not_found_names_what_runs() -> None:
    from auv_bringup.cli.live import full_node_name, not_found_message
    from auv_bringup.cli.topic import topic_not_found

    assert full_node_name("controller", "auv") == "/auv/controller"
    assert full_node_name("/auv2/controller", "auv") == "/auv2/controller"
    line = not_found_message("/auv/controller", ["/auv1/controller", "/auv1/planner", "/auv2/controller"], "21")
    assert line == ("node '/auv/controller' not found; running: /auv1/controller, /auv2/controller — "
                    "pass --namespace or the full name")
    assert "ROS_DOMAIN_ID=21" in not_found_message("/auv/controller", [], "21")
    assert "did you mean /auv/imu/data?" in topic_not_found("/auv/imu", ["/auv/imu/data", "/clock"])
    assert "/auv1/imu/data" in topic_not_found("/auv/imu/data", ["/auv1/imu/data", "/auv2/imu/data"])


def test_mission_states_are_events_only_when_they_change() -> None:
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    from auv_bringup.cli.diag import MissionStates

    def status(sec: int, state: str, level: bytes = DiagnosticStatus.OK) -> DiagnosticArray:
        msg = DiagnosticArray(status=[DiagnosticStatus(level=level, name="mission", message=state)])
        msg.header.stamp.sec = sec
        return msg

    states = MissionStates()
    lines = [e.line() for k, s in enumerate(["active"] * 5 + ["paused"] * 3 + ["active", "completed"])
             for e in states.offer(status(k, s))]
    assert lines == ["[    0.000 s] OK    mission: state active", "[    5.000 s] OK    mission: state active -> paused",
                     "[    8.000 s] OK    mission: state paused -> active",
                     "[    9.000 s] OK    mission: state active -> completed"]


def test_diag_colours_by_level_only_when_asked() -> None:
    from auv_bringup.cli.diag import styled
    from auv_common.events import Event

    warn, ok = Event(30.0, "thrusters", "WARN", "failed thrusters: T3"), Event(1.0, "controller", "OK", "law")
    assert styled(warn, colour=False) == "[   30.000 s] WARN  thrusters: failed thrusters: T3"
    assert styled(warn, colour=True) == "\033[33m[   30.000 s] WARN  thrusters: failed thrusters: T3\033[0m"
    assert styled(ok, colour=True).startswith("\033[32m") and styled(ok, colour=False) == ok.line()
