"""Shared test set-up: DDS stays on loopback and on a domain of this test run only; ROS test helpers.

Helpers for the node tests (each node runs as its own process, the test plays the rest of the graph):

* `start_node(module, name, *ros_args)`: the node as a subprocess in the graph's namespace (`/auv`,
  as bringup starts it), with the test run's ROS environment; `stop_node(proc)` stops it by its PID
  (SIGINT, then SIGKILL) and returns its output;
* `RosProbe`: a probe node with its own rclpy Context and executor, and `spin_until`;
  the `ros_probe` fixture gives one and shuts it down.

Bad input, in-process: `bringup_refusal(runs_dir, *args)` is what bringup.py says when it refuses
its command line (bringup's own parser, then GraphRun's construction, which checks everything
before any node starts), without a bringup process.

Tiers (pyproject.toml): every test file sets exactly one of `unit`, `node`, `validation`, `graph`
as a module-level `pytestmark`; collection stops naming any file that has none or several. One
pytest run takes the tiers in that order (fastest first, so a broken core fails in seconds, not
after the graph runs), each file's tests in file order. Per-test timeouts (pytest-timeout, signal
method): pyproject's `timeout` for unit and node tests, TIER_TIMEOUTS for the long tiers; a test's
own `@pytest.mark.timeout` or a `--timeout` on the command line wins. See pytest_timeout_set_timer
for why signal, and for the backstop behind it.
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


def load_script(name: str):
    """A repository script (scripts/<name>.py) as a module: the scripts are not a package and not on sys.path."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, REPO / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
from auv_common.dds import apply_dds_environment  # noqa: E402 - the environment comes before anything starts ROS

apply_dds_environment()
os.environ.setdefault("ROS_DOMAIN_ID", str(121 + os.getpid() % 80))
# pytest-xdist (scripts/test.sh runs the suite on one worker per core): each worker flies its graphs on
# its own domain, the run's domain plus the worker's index (gw0 keeps it), so two workers' graphs never
# see each other and each worker's graph lock (/tmp/auv_ros_graphs/<domain>.lock) is its own.
_WORKER = os.environ.get("PYTEST_XDIST_WORKER", "")
if _WORKER.startswith("gw") and _WORKER[2:].isdigit():
    _DOMAIN = int(os.environ["ROS_DOMAIN_ID"]) + int(_WORKER[2:])
    if not 0 <= _DOMAIN <= 232 or 100 <= _DOMAIN <= 120:  # ROS 2's range; 100-120: test_campaign's slots
        raise pytest.UsageError(f"xdist worker {_WORKER}: ROS_DOMAIN_ID {_DOMAIN} is outside 0-232 or reserved "
                                "(test_campaign's runs claim 100-120): set another ROS_DOMAIN_ID")
    os.environ["ROS_DOMAIN_ID"] = str(_DOMAIN)
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")

NAMESPACE = "auv"  # bringup's default --namespace: the nodes' public topics are /auv/...

TIERS = ("unit", "node", "validation", "graph")  # run order; markers registered in pyproject.toml
# Within the graph tier these files go first (longest first, measured): pytest-xdist hands files to its
# workers in order, so a long file left to the end would keep one worker busy while the other idles.
HEAVY_FIRST = ("test_rov_law_vehicle_defaults.py", "test_campaign.py", "test_readme_recipes.py",
               "test_graph_integration.py", "test_mission_graph.py", "test_graph_lockstep.py", "test_batch_engine.py",
               "test_free_graph.py", "test_reproduce.py", "test_fleet.py", "test_graph_law_swap.py")
TIER_TIMEOUTS = {"validation": 900.0, "graph": 1800.0}  # s per test, fixtures included; others: pyproject
BACKSTOP_GRACE = 120.0  # s after a test's timeout: room for its teardown to stop its processes
_STARTED_NODES: set[subprocess.Popen] = set()  # start_node's children not stopped yet (for the backstop)


def node_name(name: str) -> str:
    """The fully qualified name of a node started by start_node ('controller' -> '/auv/controller')."""
    return f"/{NAMESPACE}/{name}"


def start_node(module: str, name: str, *ros_args: str, namespace: str = NAMESPACE) -> subprocess.Popen:
    """`python -m module` as node `name` in the namespace, output captured; stop it with stop_node."""
    from auv_bringup.graph import ros_environment

    cmd = [sys.executable, "-m", module, "--ros-args", "-r", f"__node:={name}", "-r", f"__ns:=/{namespace}",
           *ros_args]
    proc = subprocess.Popen(cmd, env=ros_environment(), start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    _STARTED_NODES.add(proc)
    return proc


def stop_node(proc: subprocess.Popen, timeout: float = 10.0) -> str:
    """SIGINT to this child's PID (SIGKILL if it does not stop within timeout); its output."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    _STARTED_NODES.discard(proc)
    return proc.stdout.read().decode(errors="replace") if proc.stdout else ""


def spin_until(executor, condition: Callable[[], bool], timeout: float = 20.0) -> bool:
    """Spin until condition() holds (True) or timeout wall seconds pass (then condition() once more)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        executor.spin_once(timeout_sec=0.05)
    return condition()


class RosProbe:
    """A test node on its own rclpy Context and single-threaded executor (never the global context)."""

    def __init__(self, name: str = "test_probe") -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self._rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, condition: Callable[[], bool], timeout: float = 20.0) -> bool:
        return spin_until(self.executor, condition, timeout)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)


@pytest.fixture
def ros_probe():
    probe = RosProbe()
    yield probe
    probe.close()


def bringup_refusal(runs_dir: Path, *args: str) -> str:
    """The one stderr line of `bringup.py --runs-dir runs_dir --no-progress *args` refusing its input, in-process.

    The command line goes through bringup's own parser (a malformed option: its one line and exit 2),
    then through GraphRun's construction, which resolves and checks every option and file before any
    node starts (a bad one: GraphError, printed by bringup as `bringup: <message on one line>`).
    Fails if the input is accepted; asserts nothing was written under runs_dir (no node started;
    a runs_dir that is a file, a device or a folder holding something is left as it was).
    """
    import auv_bringup.bringup as bringup
    from auv_bringup.graph import GraphError, GraphRun

    def listing() -> list[str] | None:  # what runs_dir holds (None: not a folder, or not there)
        return sorted(p.name for p in Path(runs_dir).iterdir()) if Path(runs_dir).is_dir() else None

    before = listing()
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr):
        try:
            options, _as_json = bringup.parse_cli(["--runs-dir", str(runs_dir), "--no-progress", *args])
        except SystemExit as exc:
            assert exc.code == 2, f"bringup's parser exited {exc.code}: {stderr.getvalue()}"
            line = stderr.getvalue()
        else:
            with pytest.raises(GraphError) as refused:
                GraphRun(options)
            line = f"bringup: {refused.value}\n"
    assert line.startswith("bringup: ") and line.count("\n") == 1, line  # one line, nothing else
    assert listing() in (before, [] if before is None else before), "a run folder was written"
    return line.rstrip("\n")


# ---------------------------------------------------------------------------------------- tiers


def _module_tiers(item: pytest.Item) -> list[str]:
    marks = getattr(getattr(item, "module", None), "pytestmark", [])
    return [m.name for m in (marks if isinstance(marks, list) else [marks]) if m.name in TIERS]


@pytest.hookimpl(tryfirst=True)  # before -k / -m deselect: every collected file is checked
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Exactly one tier per file (module-level pytestmark), tiers in TIERS order, per-tier timeouts."""
    problems: dict[str, str] = {}
    tier_of: dict[str, str] = {}
    for item in items:
        module = _module_tiers(item)
        anywhere = sorted({m.name for m in item.iter_markers() if m.name in TIERS})
        if len(module) != 1 or anywhere != module:
            problems.setdefault(item.nodeid.split("::")[0],
                                f"module-level tiers {module or 'none'}, on {item.name}: {anywhere or 'none'}")
        else:
            tier_of[item.nodeid] = module[0]
    if problems:
        raise pytest.UsageError(
            "every test file needs exactly one tier, a module-level `pytestmark = pytest.mark.<tier>` with "
            f"<tier> one of {', '.join(TIERS)} (pyproject.toml):\n"
            + "\n".join(f"  {path}: {problem}" for path, problem in sorted(problems.items())))
    def order(item: pytest.Item) -> tuple[int, int]:  # stable: file order within a tier, heavy graph files first
        file = item.nodeid.split("::")[0].rsplit("/", 1)[-1]
        tier = tier_of[item.nodeid]
        heavy = HEAVY_FIRST.index(file) if tier == "graph" and file in HEAVY_FIRST else len(HEAVY_FIRST)
        return TIERS.index(tier), heavy

    items.sort(key=order)
    if config.getoption("timeout", None) is None:  # an explicit --timeout applies to every test
        for item in items:
            timeout = TIER_TIMEOUTS.get(tier_of[item.nodeid])
            if timeout is not None and item.get_closest_marker("timeout") is None:
                item.add_marker(pytest.mark.timeout(timeout))


@pytest.hookimpl(tryfirst=True)
def pytest_timeout_set_timer(item: pytest.Item, settings) -> bool | None:  # noqa: ANN001 - pytest-timeout's
    """pytest-timeout's signal method, plus a backstop thread.

    Signal (SIGALRM in the main thread) makes a test that runs too long fail and the run go on: the
    exception lands in the test's own wait (spin_until, Popen.wait, subprocess.run, thread.join), so
    its finally blocks and fixtures stop what it started (stop_node, GraphRun.execute's finally stops
    every child; subprocess.run kills its child). The thread method would os._exit() the whole run
    instead, leaving start_node's children (own sessions) alive on the test domain to break the next
    run. A signal handler only runs when the main thread returns to Python, so a call stuck in C
    (a DDS wait without timeout) would never see it: the backstop, BACKSTOP_GRACE later, kills
    start_node's children and does what the thread method does (captured output and every thread's
    stack on the terminal, then exit 1). GraphRun's children die with pytest (PR_SET_PDEATHSIG).
    """
    if settings.method != "signal" or threading.current_thread() is not threading.main_thread():
        return None  # pytest-timeout's own implementation
    import pytest_timeout

    def on_alarm(_signum, _frame) -> None:  # noqa: ANN001
        __tracebackhide__ = True
        pytest_timeout.timeout_sigalrm(item, settings)

    def backstop() -> None:
        for proc in list(_STARTED_NODES):
            with contextlib.suppress(OSError):
                proc.kill()
        pytest_timeout.timeout_timer(item, settings)  # dumps, then os._exit(1)

    timer = threading.Timer(settings.timeout + BACKSTOP_GRACE, backstop)
    timer.daemon = True
    timer.name = f"timeout backstop {item.nodeid}"

    def cancel() -> None:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
        timer.cancel()

    item.cancel_timeout = cancel  # pytest-timeout's pytest_timeout_cancel_timer calls it
    signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, settings.timeout)
    timer.start()
    return True
