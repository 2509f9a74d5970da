"""The water-current estimate through the whole graph (batch engine): water-track DVL -> INS EKF -> `current`.

The simulator's current is known exactly (the scenario's model, realised from the run seed), so the
recorded estimate is compared with the truth at every step. Physics sets the expectation: each 5 Hz
ping gives the current through bottom track minus water track with σ = √(0.003² + 0.01²) ≈ 0.0104 m/s
per axis, so after n pings the error is about 0.0104/√n: under 0.005 m/s after a few seconds. The
target is the brief's: ≤ 0.05 m/s within 10 s, and every later step within 0.05 m/s.

iBubble in the Gauss–Markov cross current (ibubble_current, ~0.15 m/s toward the east, wandering), and
the SDV in Chism's 2 ft/s east current (sdv_single_waypoint_current, 0.61 m/s, 10 m deep).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auv_bringup.graph import GraphRun, RunOptions
from auv_common.bag import read_messages
from auv_common.ros.conversions import current_from_msg
from auv_common.stamps import header_ns
from auv_dynamics.scenario import load_scenario, scenario_file

pytestmark = pytest.mark.graph

CONVERGED = 0.05  # m/s
WITHIN_S = 10.0


def current_errors(bag: Path, scenario: str, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t s, |error| m/s, reported 1-σ m/s) of the recorded horizontal current against the scenario's."""
    truth = load_scenario(scenario_file(scenario)).environment.make_current(seed)
    msgs = read_messages(bag, ("/auv/current",))["/auv/current"]
    t = np.array([header_ns(m) / 1e9 for m in msgs])
    est = np.array([current_from_msg(m)[:2] for m in msgs])
    true = np.array([np.asarray(truth.velocity(tt), dtype=float)[:2] for tt in t])
    sigma = np.array([math.sqrt(m.twist.covariance[0] + m.twist.covariance[7]) for m in msgs])
    return t, np.hypot(*(est - true).T), sigma


def convergence_time(t: np.ndarray, error: np.ndarray, limit: float) -> float:
    """The first time after which the error never again exceeds `limit` (inf if it ends above)."""
    above = np.nonzero(error > limit)[0]
    if not len(above):
        return float(t[0])
    return math.inf if above[-1] == len(t) - 1 else float(t[above[-1] + 1])


@pytest.mark.parametrize("scenario", ["ibubble_current", "sdv_single_waypoint_current"])
def test_current_estimate_converges_through_the_graph(tmp_path: Path, scenario: str) -> None:
    s = GraphRun(RunOptions(name="current", scenario=scenario, runs_dir=tmp_path, progress=False,
                            engine="batch")).execute()
    assert s["error"] is None, s["error"]
    t, error, sigma = current_errors(Path(s["bag"]), scenario, s.get("seed", 1))
    assert len(t) >= 0.9 * 10.0 * float(t[-1])  # one current per control step
    t_conv = convergence_time(t, error, CONVERGED)
    after = error[t >= t_conv]
    settled = t >= 20.0
    print(f"\n{scenario}: current error <= {CONVERGED} m/s from {t_conv:.1f} s on; after it RMS "
          f"{math.sqrt(np.mean(after ** 2)):.4f} m/s, max {after.max():.4f} m/s; after 20 s RMS "
          f"{math.sqrt(np.mean(error[settled] ** 2)):.4f} m/s, reported sigma {np.median(sigma[settled]):.4f} m/s")
    assert t_conv <= WITHIN_S
    assert after.max() <= CONVERGED
    # the filter's own sigma is honest: the settled RMS error is of the order of the reported sigma
    assert math.sqrt(np.mean(error[settled] ** 2)) <= 3.0 * np.median(sigma[settled])


F2_MODEL = 0.6291  # L: eq. 3.12 for the plain law at k_n = 2, φ = 0.5 in V_c = 2 ft/s (6-DOF core 0.6291 L)


def _plain_offset(tmp_path: Path, name: str, extra: dict) -> float:
    """|steady cross-track| (L) of repro_f2_plain_kn2 over the last 40 s of a 120 s flight (from the bag's truth)."""
    from auv_bringup.reproduce.cases import L, _cross_track
    from auv_bringup.reproduce.figures import steady_value
    from auv_bringup.reproduce.flight import read_flight

    s = GraphRun(RunOptions(name=name, scenario="repro_f2_plain_kn2", sim_time=120.0, runs_dir=tmp_path,
                            progress=False, engine="batch", extra_parameters=extra)).execute()
    assert s["error"] is None, s["error"]
    t, e = _cross_track(read_flight(tmp_path / name), 0)
    return abs(steady_value(t, e, 40.0)) / L


def test_the_controller_takes_the_estimate_and_the_plain_law_holds_the_thesis_offset(tmp_path: Path) -> None:
    """Chism's plain law (F2) steers on v through the water. Fed the estimator's current (the controller's
    current_input, on by default with a water-track DVL) its steady offset is eq. 3.12's; with the input off it
    flies the EKF's over-ground sway, which carries the current, and the offset moves away from it."""
    with_estimate = _plain_offset(tmp_path, "with", {})
    without = _plain_offset(tmp_path, "without", {"controller": {"current_input": False}})
    print(f"\nF2 plain k_n = 2: steady offset {with_estimate:.4f} L with the estimate, {without:.4f} L without; "
          f"model {F2_MODEL} L")
    assert abs(with_estimate - F2_MODEL) < abs(without - F2_MODEL)
    assert with_estimate == pytest.approx(F2_MODEL, rel=0.05)
