"""The seeds' closed-loop results F2-F16 and the guidance stand-off, as cases flown through the graph.

Published values and tolerances are those of the notes (shared/reference/notes/seed_00N_notes.md)
and of the pure-core tests that reproduce them (tests/test_sdv_*.py, test_control_rov_laws.py,
test_control_pid.py, test_sdv_heading_guidance.py); where a seed gives only a qualitative result
the check is that statement made measurable, as those tests make it. Every number is computed
from the flight's bag (ground truth, planner status and reference, actuator commands).
"""

from __future__ import annotations

import math

import numpy as np

from auv_bringup.reproduce import figures as fig
from auv_bringup.reproduce.flight import Flight
from auv_bringup.reproduce.model import Case, Measure, Plot, Run, above, below, within

FT = 0.3048
L = 17.4 * FT  # m: the SDV's length, Chism's unit of distance
U = 6.0 * FT  # m/s
A_S = math.asin(1.4142 / 6.0)  # the crab angle of v_c = 1.4142 ft/s at 6 ft/s


def _on_leg(f: Flight, leg: int) -> np.ndarray:
    """Steps flown on `leg` while the mission is active."""
    return np.array([lg == leg and s == "active" for lg, s in zip(f.leg, f.state, strict=True)], dtype=bool)


def _cross_track(f: Flight, leg: int, mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    m = _on_leg(f, leg) if mask is None else mask
    e = np.array([f.legs[leg].cross_track(p) for p in f.position[m]])
    return f.t[m], e


def _rudder(f: Flight) -> tuple[np.ndarray, np.ndarray]:
    return f.command_t, (f.command_position[:, 0] if f.command_position.size else np.zeros(0))


def _switch(f: Flight, leg: int) -> tuple[float, str]:
    """Along-track distance to go on leg-1 (m) at the first step on `leg`, and the switch reason."""
    i = f.first_index_of_leg(leg)
    if i is None:
        return math.nan, ""
    return float(f.legs[leg - 1].to_go(f.position[i])), f.switch_reason[i]


def _new_leg_overshoot(f: Flight, leg: int) -> float:
    """Furthest excursion (m) beyond `leg` on the side opposite the one it was approached from."""
    side = f.legs[leg].cross_track(f.legs[leg - 1].start)
    return fig.overshoot_beyond(_cross_track(f, leg)[1], side)


def _y_plot(title: str, flights: dict[str, Flight], labels: dict[str, str], leg: int = 0,
            levels: tuple[tuple[str, float], ...] = ()) -> Plot:
    plot = Plot(title, "t (s)", "cross-track y (L)", hlines=list(levels))
    for key, label in labels.items():
        t, e = _cross_track(flights[key], leg)
        plot.series.append((label, list(t), list(e / L)))
    return plot


def _plan_plot(title: str, flights: dict[str, Flight], labels: dict[str, str]) -> Plot:
    plot = Plot(title, "east (L)", "north (L)", equal_axes=True)
    first = flights[next(iter(labels))]
    points = np.array([first.legs[0].start] + [leg.end for leg in first.legs])
    plot.paper.append(("track (way-points)", list(points[:, 1] / L), list(points[:, 0] / L)))
    for key, label in labels.items():
        f = flights[key]
        plot.series.append((label, list(f.position[:, 1] / L), list(f.position[:, 0] / L)))
    return plot


# ---------------------------------------------------------------------------- Chism 1990

def _law_sway(f: Flight, late: np.ndarray) -> tuple[float, bool]:
    """(mean sway v the law was given on the `late` steps, ft/s; True when through the water).

    With the estimator's current in the bag (a water-track DVL; the controller joins it) the SDV laws
    fly the EKF's velocity minus that current in body axes; without, the EKF's velocity over ground."""
    v = f.estimate_velocity[late, 1]
    if f.current_estimate.shape[0] != f.t.shape[0] or not np.any(np.isfinite(f.current_estimate[late, 0])):
        return float(np.nanmean(v)) / FT, False
    c = f.current_estimate[late]
    c_body_y = -np.sin(f.yaw[late]) * c[:, 0] + np.cos(f.yaw[late]) * c[:, 1]
    return float(np.nanmean(v - c_body_y)) / FT, True


def _sway_cause(f: Flight, window: float = 50.0, k_n: float | None = None) -> str:
    """What the cross-track laws' sway v is in a current, beside the thesis's (through the water).

    With k_n (the plain law), eq. 3.12 redone with that v in the law gives the offset it implies:
    δ_s = 0 = k1ψ_s + k2 v + k_n σ_s/φ, σ_s = s1ψ_s + s2 v + s4 y_s, ψ_s = −A_s."""
    late = f.t >= f.t[-1] - window
    c_body_y = -np.sin(f.yaw[late]) * f.current_ned[0] + np.cos(f.yaw[late]) * f.current_ned[1]
    law_v, through_water = _law_sway(f, late)
    water_v = float(np.mean(f.velocity[late, 1] - c_body_y)) / FT
    given = ("the EKF's velocity minus the estimated current (through the water)" if through_water else
             "the EKF's velocity over ground (bottom-track DVL; no current estimate flown)")
    text = (f"the law's sway v is {given}: {law_v:.2f} ft/s on the steady leg, where the thesis's (and the 6-DOF "
            f"core's) v through the water is {water_v:.2f} ft/s")
    if k_n is None:
        return text + ("" if through_water else "; k2·v then biases the rudder and the sliding surface")
    from auv_common.vehicle import load_vehicle
    from auv_control.laws.sliding_mode_design import design_gains, design_model

    g = design_gains(design_model(load_vehicle("sdv")), 6.0, [-0.35, -0.36, -0.37])
    k1, k2, s1, s2, s4 = g.k[0], g.k[1], g.s[0], g.s[1], g.s[3]
    y_s = (-(-k1 * A_S + k2 * law_v) * 0.5 / k_n + s1 * A_S - s2 * law_v) / s4 / 17.4
    return text + f"; eq. 3.12 redone with that v in the law gives y_s = {y_s:.3f} L"


def _steady_y(f: Flight, window: float = 50.0) -> float:
    t, e = _cross_track(f, 0)
    return abs(fig.steady_value(t, e, window)) / L


def f2(flights: dict[str, Flight]):
    y = _steady_y(flights["kn2"])
    t, e = _cross_track(flights["kn02"], 0)
    late, earlier = fig.drift_rate(t, e / FT, 40.0)
    measures = [
        Measure("plain k_n = 2: steady offset y_s", y, "0.6291 L (eq. 3.12; 6-DOF core 0.6291 L)", "±5 %",
                within(0.6291, rel=0.05), f"{y:.4f} L",
                why=_sway_cause(flights["kn2"], k_n=2.0)),
        Measure("plain k_n = 0.2 < k_crit: drift rate", abs(late), "0.1675 ft/s (eq. 5.4, linear drift)", "±5 %",
                within(0.1675, rel=0.05), f"{abs(late):.4f} ft/s (window before {abs(earlier):.4f})",
                why=_sway_cause(flights["kn02"])),
    ]
    return measures, [_y_plot("F2 plain law in V_c = 2 ft/s", flights, {"kn2": "k_n = 2", "kn02": "k_n = 0.2"},
                              levels=(("eq. 3.12: 0.6291 L", 0.6291),))]


def f3(flights: dict[str, Flight]):
    y = _steady_y(flights["kn02"])
    t, e = _cross_track(flights["kn2"], 0)
    end = abs(fig.steady_value(t, e, 50.0)) / L
    over = fig.settle_overshoot(e) / L
    measures = [
        Measure("integral k_n = 0.2: steady offset y_s", y, "0.7765 L (Fig. 11, eq. 4.7)", "±5 %",
                within(0.7765, rel=0.05), f"{y:.4f} L", why=_sway_cause(flights["kn02"])),
        Measure("integral k_n = 2: |y| settled", end, "y → 0 (Fig. 10)", "< 0.005 L", below(0.005), f"{end:.4f} L",
                why=_sway_cause(flights["kn2"])),
        Measure("integral k_n = 2: overshoot", over, "“with some overshoot” (Fig. 10)", "> 0.01 L", above(0.01),
                f"{over:.3f} L"),
    ]
    return measures, [_y_plot("F3 integral law in V_c = 2 ft/s", flights, {"kn02": "k_n = 0.2", "kn2": "k_n = 2"},
                              levels=(("Fig. 11: 0.7765 L", 0.7765),))]


def _dec_residual(f: Flight, window: float = 50.0) -> str:
    """Why the DEC law's settled |y| is not zero: what it was given (estimated position, current, sway)."""
    late = f.t >= f.t[-1] - window
    on = _on_leg(f, 0) & late
    est = float(np.mean([f.legs[0].cross_track(p) for p in f.estimate[on]])) / L if np.any(on) else math.nan
    truth = float(np.mean([f.legs[0].cross_track(p) for p in f.position[on]])) / L if np.any(on) else math.nan
    law_v, through_water = _law_sway(f, late)
    if not through_water:
        return _sway_cause(f) + "; the observer takes that v for the vehicle's own"
    c = np.nanmean(f.current_estimate[late], axis=0)
    course = f.legs[0].course
    across = (-(c[0] - f.current_ned[0]) * math.sin(course) + (c[1] - f.current_ned[1]) * math.cos(course)) / FT
    return (f"the truth settles {truth:+.4f} L off the leg and the estimate {est:+.4f} L: the law holds its estimated "
            f"position off the line, fed the estimator's current ({across:+.4f} ft/s across the leg against the "
            f"truth: as an uncompensated current, at eq. 3.12's 0.6291 L per 1.4142 ft/s, "
            f"{abs(across) * 0.6291 / 1.4142:.4f} L) and its sway through the water ({law_v:+.4f} ft/s); the "
            f"servo-lagged φ = 0.5 rudder limit-cycles on the leg ({_limit_cycle(f, 0)}), where the core, on true "
            f"velocities through the water with or without the fin servo, is below 0.001 L by then")


def f4(flights: dict[str, Flight]):
    t, e = _cross_track(flights["dec"], 0)
    end = abs(fig.steady_value(t, e, 50.0)) / L
    over = fig.settle_overshoot(e) / L
    y = _steady_y(flights["mdec"])
    measures = [
        Measure("DEC k_n = 2: |y| settled", end, "y → 0 (Fig. 20, ≈ Fig. 17)", "< 0.005 L", below(0.005),
                f"{end:.4f} L", why=_dec_residual(flights["dec"])),
        Measure("DEC k_n = 2: overshoot", over, "no overshoot (Fig. 17/20)", "< 0.01 L", below(0.01), f"{over:.3f} L",
                why=_sway_cause(flights["dec"])),
        Measure("modified DEC ξ = 0.5, k_n = 0.2: steady y_s", y, "0.627 L (Fig. 25; notes §4.7 [D])", "±5 %",
                within(0.627, rel=0.05), f"{y:.4f} L", why=_sway_cause(flights["mdec"])),
    ]
    return measures, [_y_plot("F4 DEC and modified DEC in V_c = 2 ft/s", flights,
                              {"dec": "DEC k_n = 2", "mdec": "modified DEC ξ = 0.5, k_n = 0.2"},
                              levels=(("notes: 0.627 L", 0.627),))]


def f5(flights: dict[str, Flight]):
    over, rudder, wrong = {}, {}, {}
    for key in ("d05", "d2", "d7"):
        f = flights[key]
        over[key] = max(_new_leg_overshoot(f, j) for j in range(1, len(f.legs))) / L
        t, d = _rudder(f)
        done = f.completed_at() or float(f.t[-1])
        inside = t <= done
        rudder[key] = float(np.sum(np.abs(d[inside])) * (t[1] - t[0])) if t.size > 1 else math.nan
        short = f.position[:, 1] / L < 5.0 - 0.1
        wrong[key] = math.degrees(-float(np.min(np.where(short, f.yaw, 0.0))))
    shown = "/".join(f"{over[k]:.3f}" for k in ("d05", "d2", "d7"))
    shown_r = "/".join(f"{rudder[k]:.1f}" for k in ("d05", "d2", "d7"))
    measures = [
        Measure("overshoot d = 0.5 / 2 / 7 L: 2 L least", over["d2"] - min(over["d05"], over["d7"]),
                "0.5 L overshoots, 2 L minimal (Figs. 6-8)", "d = 2 L ≤ both others", lambda v: v <= 0.0,
                f"{shown} L"),
        Measure("overshoot d = 0.5 L: significant", over["d05"], "“overshoots the desired track” (Fig. 6)",
                "> 0.2 L", above(0.2), f"{over['d05']:.3f} L"),
        Measure("rudder use ∫|δ|dt d = 0.5 / 2 / 7 L", rudder["d2"] - min(rudder["d05"], rudder["d7"]),
                "2 L minimal rudder (Figs. 6-8)", "d = 2 L < both others", lambda v: v < 0.0, f"{shown_r} rad·s"),
        Measure("wrong-way heading d = 7 L", wrong["d7"], "“turns in the wrong direction” (Fig. 8)", "> 10°",
                above(10.0), f"{wrong['d7']:.1f}° (d = 2 L: {wrong['d2']:.1f}°)"),
    ]
    return measures, [_plan_plot("F5 lane change, fixed target distance", flights,
                                 {"d05": "d = 0.5 L", "d2": "d = 2 L", "d7": "d = 7 L"})]


def _monitor_replay(f: Flight, topic: str) -> float:
    """Appendix B's monitor replayed on the bag's `topic` states along leg 0: where it would switch (L to go)."""
    from auv_common.bag import read_messages
    from auv_common.ros.conversions import odometry_to_nav_state
    from auv_common.stamps import header_ns
    from auv_common.vehicle import load_vehicle
    from auv_guidance.leading_track import LeadingTrackMonitor

    monitor = LeadingTrackMonitor(f.mission.monitor_law, f.mission.monitor_params, load_vehicle("sdv"))
    for m in sorted(read_messages(f.run_dir / "bag", [topic])[topic], key=header_ns):
        state = odometry_to_nav_state(m)
        if monitor.decide(state, f.legs[0], f.legs[1]) is not None:
            return f.legs[0].to_go(state.position_ned) / L
        monitor.follow(header_ns(m) / 1e9, state, f.legs[0], 0)
    return math.nan


def _limit_cycle(f: Flight, leg: int) -> str:
    """The straight-leg rudder limit cycle the graph's fin servo makes (reversals through ±1°, yaw swing)."""
    t, d = _rudder(f)
    on = _on_leg(f, leg)
    if not np.any(on):
        return ""
    t0, t1 = f.t[on][0], f.t[on][-1]
    inside = (t >= t0) & (t <= t1)
    return f"{fig.reversals(d[inside], F7_BAND)} rudder reversals through ±1° in {t1 - t0:.0f} s on leg {leg}"


TURN_MODEL = {"t5": (5, 2.62, "2 L"), "t45": (45, 2.93, "2-3 L"), "t90": (90, 4.14, "4 L")}


def f6(flights: dict[str, Flight]):
    measures, plots = [], []
    for key, (angle, model, best) in TURN_MODEL.items():
        if key not in flights:
            continue
        f = flights[key]
        d, reason = _switch(f, 1)
        d /= L
        why = ""
        if reason != "leading_track":
            why = f"the switch was '{reason}', not the monitor's"
        elif abs(d - model) > 0.1 * model:
            truth = _monitor_replay(f, "/auv/ground_truth/odometry")
            why = (f"Appendix B's monitor replayed on the bag's ground truth switches at {truth:.2f} L too (on the "
                   f"estimate {_monitor_replay(f, '/auv/odometry/filtered'):.2f} L): not the EKF's noise; the fin "
                   f"servo makes the φ = 0.5 rudder limit-cycle on the straight ({_limit_cycle(f, 0)}), and the "
                   f"small turn's monitored rudder, near zero, changes sign with it soon after monitoring opens at "
                   f"half the leg ({0.5 * f.legs[0].length / L:.1f} L)")
        measures.append(Measure(f"{angle}° turn: leading-track switch distance", d,
                                f"{model:.2f} L (6-DOF core; thesis best fixed d {best})", "±10 %",
                                within(model, rel=0.10), f"{d:.2f} L ({reason or 'no switch'})", why=why))
        over = _new_leg_overshoot(f, 1) / L
        measures.append(Measure(f"{angle}° turn: overshoot", over, "no overshoot (Figs. 29/31/33)", "< 0.01 L",
                                below(0.01), f"{over:.3f} L",
                                why="the fin servo's lag (0.5 s, 0.5 rad/s), absent from the thesis's plant, in "
                                    "the hard turn: the 6-DOF core with the graph's servo overshoots the corner "
                                    "about as much (tests/test_sdv_graph_model.py prints both)" if angle == 90 else
                                    f"the straight-leg limit cycle of the servo-lagged φ = 0.5 rudder carries on "
                                    f"on the new leg ({_limit_cycle(f, 1)})"))
    turns = {k: f"{TURN_MODEL[k][0]}°" for k in TURN_MODEL if k in flights}
    if turns:
        plots.append(_plan_plot("F6 leading-track turns", flights, turns))
    if "lane" in flights:
        f = flights["lane"]
        worst = max(_new_leg_overshoot(f, j) for j in range(1, len(f.legs))) / L
        measures.append(Measure("lane change in 2 ft/s current: overshoot", worst, "no overshoot (Figs. 35-37)",
                                "< 0.01 L", below(0.01), f"{worst:.4f} L",
                                why=f"{_sway_cause(f)}; and the servo-lagged φ = 0.5 rudder limit-cycles on the legs "
                                    f"({_limit_cycle(f, 2)})"))
        plots.append(_plan_plot("F6 lane change, 2 ft/s current", flights, {"lane": "leading track"}))
    return measures, plots


F7_BAND = math.radians(1.0)


def f7(flights: dict[str, Flight]):
    counts = {}
    plot = Plot("F7 rudder command, last 100 s", "t (s)", "rudder (deg)")
    for key, label in (("phi05", "φ = 0.5"), ("phi5", "φ = 5"), ("tr05", "T_r = 0.5 s")):
        t, d = _rudder(flights[key])
        late = t >= t[-1] - 100.0
        counts[key] = fig.reversals(d[late], F7_BAND)
        plot.series.append((label, list(t[late]), list(np.degrees(d[late]))))
    c = counts["phi05"]
    measures = [
        Measure("φ = 0.5: rudder reversals through ±1° in 100 s", c,
                "chatters: “cannot be accepted” (Fig. 46)", "> 200 (2 swings/s)", above(200), f"{c}",
                why="" if c > 200 else "about one swing a second: the servo-lagged φ = 0.5 rudder's limit cycle "
                                        "(as on F6's straights), not noise chatter; the graph's noise is its own "
                                        "sensors through the EKF, not Chism's σ (0.1°, 0.01°/s, 0.1 ft) on the law's "
                                        "inputs, so the count measures another thing"),
        Measure("φ = 5: reversals", counts["phi5"], "chatter “significantly reduced” (Fig. 47)",
                "< 25 % of φ = 0.5's", lambda v: v < 0.25 * c, f"{counts['phi5']}"),
        Measure("T_r = 0.5 s: reversals", counts["tr05"], "“good noise attenuation” (Fig. 49)",
                "< 25 % of φ = 0.5's", lambda v: v < 0.25 * c, f"{counts['tr05']}"),
    ]
    return measures, [plot]


# ---------------------------------------------------------------------------- ROV laws (seeds 001-004)

def f8(flights: dict[str, Flight]):
    f = flights["roc"]
    target = f.mission.waypoints[0].position_ned
    plot = Plot("F8 ROC exact model: error per DOF", "t (s)", "e / e0")
    measures = []
    t = f.t - f.t[0]
    ideal = (1.0 + 2.0 * t) * np.exp(-2.0 * t)
    plot.paper.append(("e0 (1 + 2t) e^-2t", list(t), list(ideal)))
    ok = np.isfinite(f.estimate[:, 0])
    for i, axis in enumerate(("north", "east", "depth")):
        e = f.position[:, i] - target[i]
        dev = fig.critically_damped_deviation(t, e, e[0])
        plot.series.append((axis, list(t), list(e / e[0])))
        start_error = float(f.estimate[ok][0, i] - f.position[ok][0, i])
        on_estimate = fig.critically_damped_deviation(t[ok], f.estimate[ok, i] - target[i],
                                                      float(f.estimate[ok][0, i] - target[i]))
        why = (f"ROC drives the EKF estimate, not the truth, to the set-point: the estimate starts "
               f"{start_error:+.3f} m off the truth ({100 * abs(start_error / e[0]):.0f} % of e0; first USBL fix) "
               f"and wanders with the fixes; on the estimate's own error the deviation is {100 * on_estimate:.1f} %")
        measures.append(Measure(f"{axis}: max |e − e0(1+2t)e^-2t| / e0", 100.0 * dev,
                                "0 (ë + 4ė + 4e = 0, notes §6.2; core ≤ 0.33 %)", "< 2 % of e0", below(2.0),
                                f"{100 * dev:.2f} %", why=why))
    return measures, [plot]


def _tracking_error(f: Flight) -> tuple[np.ndarray, np.ndarray]:
    ok = np.isfinite(f.reference[:, 0]) & np.array([s == "active" for s in f.state])
    return f.t[ok], np.linalg.norm(f.position[ok] - f.reference[ok, :3], axis=1)


def f9(flights: dict[str, Flight]):
    rms = {}
    plot = Plot("F9 lawn mower under |sin| payload variation", "t (s)", "|p − p_ref| (m)")
    for key in ("roc", "tdc"):
        t, e = _tracking_error(flights[key])
        rms[key] = fig.rms(e)
        plot.series.append((key.upper(), list(t), list(e)))
    ratio = rms["roc"] / rms["tdc"]
    return [Measure("RMS position error ROC / TDC", ratio, "ROC better than TDC (Figs. 5-8, qualitative)", "< 1",
                    below(1.0), f"{ratio:.3f} (ROC {rms['roc']:.4f} m, TDC {rms['tdc']:.4f} m)",
                    why="not verified: both errors are ~15x the core test's (0.0064/0.0078 m), so what separates the "
                        "laws there (the model error) is likely below what both share here (way-point legs without "
                        "the lawn mower's feed-forward, corners, the EKF estimate)")], [plot]


def f10(flights: dict[str, Flight]):
    f = flights["roc"]
    ok = np.isfinite(f.estimate[:, 0])
    est = fig.rms(np.linalg.norm(f.estimate[ok, :2] - f.position[ok, :2], axis=1))
    truth_at = np.column_stack([np.interp(f.usbl_t, f.t, f.position[:, i]) for i in range(2)])
    raw = fig.rms(np.linalg.norm(f.usbl[:, :2] - truth_at, axis=1)) if f.usbl_t.size else math.nan
    ratio = est / raw
    plot = Plot("F10 horizontal position error", "t (s)", "error (m)")
    plot.series.append(("fused estimate", list(f.t[ok]), list(np.linalg.norm(f.estimate[ok, :2] - f.position[ok, :2],
                                                                             axis=1))))
    plot.series.append(("raw USBL fix", list(f.usbl_t), list(np.linalg.norm(f.usbl[:, :2] - truth_at, axis=1))))
    return [Measure("fused / raw position error (RMS)", ratio, "σ3/σ1 = 0.0894/0.1 = 0.894 < 1 (eq. 35)", "< 1",
                    below(1.0), f"{ratio:.3f} (fused {est:.3f} m, raw USBL {raw:.3f} m)",
                    why="EKF (IMU, DVL, depth, USBL) against the raw fixes it fuses, not Roy's static "
                        "two-sensor weighting")], [plot]


F11_PAPER = (("north", 0, 251.0), ("east", 1, 251.4), ("depth", 2, 251.5))


def _f11_measures(f: Flight, label: str, why: str) -> tuple[list[Measure], Plot]:
    target = f.mission.waypoints[0].position_ned
    t = f.t - f.t[0]
    plot = Plot(f"F11 station keeping ({label})", "t (s)", "e / e0")
    measures = []
    for axis, i, paper in F11_PAPER:
        e0 = target[i] - f.position[0, i]
        settle = fig.settling_time(t, f.position[:, i], target[i], 0.01 * abs(e0))
        plot.series.append((axis, list(t), list((target[i] - f.position[:, i]) / e0)))
        left = abs(target[i] - f.position[-1, i])
        shown = f"{settle:.1f} s" if math.isfinite(settle) else f"not within 1 % by {t[-1]:.0f} s ({left:.3f} m off)"
        measures.append(Measure(f"{label}: {axis} 1 % settling", settle, f"{paper} s (notes §5; core 251.0)",
                                "±5 %", within(paper, rel=0.05), shown, "s",
                                why="" if abs(settle - paper) <= 0.05 * paper else why))
    plot.vlines.append(("paper 251 s", 251.0))
    held = f.mission.waypoints[0].yaw
    e = np.angle(np.exp(1j * (f.yaw - held)))
    settle = fig.settling_time(t, e, 0.0, 0.01 * abs(e[0]))
    plot.series.append(("yaw", list(t), list(e / e[0])))
    plot.vlines.append(("paper yaw 23.5 s", 23.5))
    measures.append(Measure(f"{label}: yaw 1 % settling", settle, "23.5 s (notes §5; core 23.4)", "±5 %",
                            within(23.5, rel=0.05), f"{settle:.1f} s",
                            why="" if abs(settle - 23.5) <= 0.05 * 23.5 else why))
    return measures, plot


def f11(flights: dict[str, Flight]):
    f = flights["station"]
    ref = f.reference[np.isfinite(f.reference[:, 0])]
    target = (*f.mission.waypoints[0].position_ned, f.mission.waypoints[0].yaw)
    step = bool(ref.size) and np.allclose(ref, target, atol=1e-9)
    why = ("measured on the paper's step (the reference is the set-point at every step): the graph's own plant "
           "and sensors (noise, EKF, thrusters) against the paper's perfect-sensor loop" if step else
           "the planner's reference is not the set-point at every step: not the paper's step")
    measures, plot = _f11_measures(f, "station step (shipped)", why)
    return measures, [plot]


def _nn_saturation(f: Flight) -> str:
    """Where the NN law's thrust goes on the leg: surge asked vs delivered, the yaw torque's swing (wrench topics)."""
    from auv_common.bag import read_messages
    from auv_common.stamps import header_ns

    topics = ("/auv/control/wrench", "/auv/control/wrench_achieved")
    data = read_messages(f.run_dir / "bag", topics)
    active = {round(t * 1e9) for t, s in zip(f.t, f.state, strict=True) if s == "active"}
    demand, achieved = (np.array([[m.wrench.force.x, m.wrench.torque.z] for m in data[t] if header_ns(m) in active])
                        for t in topics)
    from auv_common.vehicle import load_vehicle

    yaw = demand[:, 1]
    span = (f.t[-1] - f.t[0]) * len(yaw) / max(len(f.t), 1)
    flips = int(np.sum(np.diff(np.sign(yaw)) != 0))
    m11 = float(load_vehicle("ibubble").mass_matrix[0, 0])
    return (f"the law saturates for the whole leg: its surge demand averages {np.mean(demand[:, 0]):.0f} N against "
            f"{np.mean(achieved[:, 0]):.0f} N delivered, and its yaw torque swings (RMS "
            f"{math.sqrt(np.mean(yaw ** 2)):.0f} N·m, {flips / max(span, 1e-9):.0f} sign changes/s) on the thrusters "
            f"surge shares; k2 m̂11 = 120 1/s × {m11:.0f} kg asks {120.0 * m11 / 1000.0:.1f} kN per m/s of speed "
            "shortfall, so the adaptation (frozen while saturated) never runs")


def _nn_error_meaning(f: Flight, level: float) -> str:
    """Why the position error is not Xu's ρ∞: what the graph's reference is."""
    side = "below" if level < 0.1 else "above"
    return (f"{level:.3f} m is {side} r1 = 0.1 m because the graph's reference is the closest point of the leg, abeam "
            "the vehicle: the error is the cross-track and depth alone, and the point-ahead term of "
            "z1 = Rᵀ(η1 − η1d) + [ρ, 0, 0] stays ρ, where Xu's moving reference point settles ρ∞ = r1 ahead of the "
            "vehicle; " + _nn_saturation(f))


def f13(flights: dict[str, Flight]):
    f = flights["nn"]
    t, e = _tracking_error(f)
    active = np.array([s == "active" for s in f.state])
    sat_t = f.t[f.saturated & active] - f.t[0]
    last = float(sat_t[-1]) if sat_t.size else 0.0
    share = float(np.mean(f.saturated[active])) if np.any(active) else math.nan
    late = t - f.t[0] > 15.0
    level = float(np.median(e[late])) if np.any(late) else math.nan
    done = f.completed_at()
    plot = Plot("F13 NN backstepping at 200 Hz", "t (s)", "|p − p_ref| (m)", hlines=[("r1 = 0.1 m", 0.1)])
    plot.series.append(("error", list(t - f.t[0]), list(e)))
    return [
        Measure("mission completed", 1.0 if done is not None else 0.0, "tracks the path (§5)", "completes",
                above(0.5), f"at {done:.1f} s" if done is not None else "not completed"),
        Measure("position error after 15 s (median)", level, "ρ∞ = r1 = 0.1 m (core: 0.100 m)", "±0.01 m",
                within(0.1, abs_=0.01), f"{level:.3f} m",
                why="" if abs(level - 0.1) <= 0.01 else _nn_error_meaning(f, level)),
        Measure("last saturated step on the leg", last, "saturation only in the initial transient (§5)", "< 10 s",
                below(10.0), f"{last:.1f} s ({100 * share:.0f} % of the leg's steps)",
                why="" if last < 10.0 else _nn_saturation(f)),
    ], [plot]


T3D = (0.0546, 18.75)  # Mehdi 2017 §2.4.4: Z -> D, K / (s (τ s + 1))


def t3d_step(dt: float = 0.01, horizon: float = 150.0) -> tuple[np.ndarray, np.ndarray]:
    """The notes' depth cascade (A_p 0.1, PI 70/10, ZOH) on the identified T3D: the thesis's curve."""
    from scipy.linalg import expm

    k, tau = T3D
    e = np.zeros((3, 3))
    e[:2, :2] = [[0.0, 1.0], [0.0, -1.0 / tau]]
    e[1, 2] = k / tau
    x_exp = expm(e * dt)
    phi, gamma = x_exp[:2, :2], x_exp[:2, 2]
    x, integral = np.zeros(2), 0.0
    n = round(horizon / dt)
    z = np.zeros(n + 1)
    for i in range(n):
        err = 0.1 * (1.0 - x[0]) - x[1]
        integral += 10.0 * err * dt
        x = phi @ x + gamma * (70.0 * err + integral)
        z[i + 1] = x[0]
    return np.arange(n + 1) * dt, z


def f16(flights: dict[str, Flight]):
    f = flights["depth"]
    target = f.mission.waypoints[0].depth
    t = f.t - f.t[0]
    z = f.position[:, 2] - f.position[0, 2]
    step = target - f.position[0, 2]
    r = fig.step_response(t, z / step, 1.0, 0.02)
    why = ("the iBubble file's heave (buoyancy, quadratic drag, thruster lag, 10 Hz on the EKF depth) is not the "
           "thesis's identified T3D = 0.0546/(s(18.75 s + 1)) the figures come from")
    tp, zp = t3d_step()
    plot = Plot("F16 depth cascade, 1 m step", "t (s)", "depth change (m)")
    plot.series.append(("graph (iBubble)", list(t), list(z)))
    plot.paper.append(("thesis T3D (notes)", list(tp), list(zp)))
    return [
        Measure("overshoot", r["overshoot_percent"], "1.38 % (notes §5 V7)", "±0.2 %", within(1.38, abs_=0.2),
                f"{r['overshoot_percent']:.2f} %", why=why),
        Measure("2 % settling", r["settling_time"], "46.9 s", "±1.5 s", within(46.9, abs_=1.5),
                f"{r['settling_time']:.1f} s", why=why),
        Measure("peak descent rate", r["peak_rate"] * step, "0.0765 m/s", "±0.001 m/s", within(0.0765, abs_=0.001),
                f"{r['peak_rate'] * step:.4f} m/s", why=why),
    ], [plot]


# ---------------------------------------------------------------------------- guidance

def guidance(flights: dict[str, Flight]):
    predicted = fig.kinematic_los_offset(2 * L, 2 * FT, U)
    measures = []
    plot = Plot("Guidance: cross-track on the 60 L beam leg", "along-track (L)", "cross-track (m)",
                hlines=[("Δ tan(asin(V_c/U)) = 3.750 m", predicted)])
    for key in ("los", "ilos", "alos"):
        if key not in flights:
            continue
        f = flights[key]
        steady = []
        for leg in (0,):
            mask = _on_leg(f, leg)
            p = f.position[mask]
            to_go = np.array([f.legs[leg].to_go(q) for q in p])
            e = np.array([f.legs[leg].cross_track(q) for q in p])
            last = to_go <= 20 * L
            steady.append(e[last])
            along = np.array([f.legs[leg].along_track(q) for q in p])
            plot.series.append((f"{key.upper()} leg {leg}", list(along / L), list(e)))
        if key == "los":
            value = float(np.mean([np.mean(np.abs(s)) for s in steady]))
            mask = _on_leg(f, 0)
            late = mask.copy()
            late[mask] = np.array([f.legs[0].to_go(q) <= 20 * L for q in f.position[mask]])
            yaw, (cn, ce) = f.yaw[late], f.current_ned[:2]
            water = f.velocity[late, :2] - np.column_stack([np.cos(yaw) * cn + np.sin(yaw) * ce,
                                                            -np.sin(yaw) * cn + np.cos(yaw) * ce])
            u_water = float(np.mean(np.hypot(water[:, 0], water[:, 1])))
            own = fig.kinematic_los_offset(2 * L, 2 * FT, u_water) if u_water > 2 * FT else math.nan
            heading_offset = math.degrees(float(np.mean(np.angle(np.exp(1j * (f.yaw[late] - f.reference[late, 3]))))))
            shifted = 2 * L * math.tan(math.asin(2 * FT / u_water) + math.radians(abs(heading_offset)))
            measures.append(Measure("LOS: steady stand-off on the beam leg (last 20 L)", value,
                                    f"Δ tan(asin(V_c/U)) = {predicted:.3f} m (kinematic; 6-DOF core 3.750 m)",
                                    "±5 %", within(predicted, rel=0.05), f"{value:.3f} m",
                                    why=f"{_sway_cause(f)}, here in sdv_heading's [ψ − ψ_d, v, r] state: the heading "
                                        f"settles {heading_offset:+.2f}° off ψ_d, so the LOS angle must make up the "
                                        f"crab angle plus that offset: Δ tan(asin(V_c/U) + offset) = {shifted:.3f} m "
                                        f"(through the water {u_water / FT:.2f} ft/s, for which the plain stand-off is "
                                        f"{own:.3f} m)"))
        else:
            value = float(max(np.max(np.abs(s)) for s in steady))
            measures.append(Measure(f"{key.upper()}: max |cross-track| on the beam leg (last 20 L)", value,
                                    "0 (crab angle learnt; 6-DOF core ≤ 0.008 m)", "< 0.05 m", below(0.05),
                                    f"{value:.3f} m"))
    return measures, [plot]


CASES: tuple[Case, ...] = (
    Case("F2", "Plain cross-track law: steady offset and drift in a 2 ft/s current",
         "Chism 1990 §4.1, §5 (eq. 3.12, 5.4)",
         (Run("kn2", "repro_f2_plain_kn2"), Run("kn02", "repro_f2_plain_kn02")), f2),
    Case("F3", "Integral law: offset at k_n = 0.2, convergence at k_n = 2", "Chism 1990 §4.3 (Figs. 10-11, eq. 4.7)",
         (Run("kn02", "repro_f3_integral_kn02"), Run("kn2", "repro_f3_integral_kn2")), f3),
    Case("F4", "DEC and modified DEC in a 2 ft/s current", "Chism 1990 §4.6-4.7 (Figs. 20, 25)",
         (Run("dec", "repro_f4_dec_kn2"), Run("mdec", "repro_f4_modified_dec")), f4),
    Case("F5", "Lane change with fixed target distances 0.5 / 2 / 7 L", "Chism 1990 §4.2 (Figs. 6-8)",
         (Run("d05", "repro_f5_lane_change_d05"), Run("d2", "repro_f5_lane_change_d2"),
          Run("d7", "repro_f5_lane_change_d7")), f5),
    Case("F6", "Leading-track monitoring: 5/45/90° turns, lane change in current", "Chism 1990 §6.3 (Figs. 29-37)",
         (Run("t5", "sdv_turn_5", sim_time=75.0), Run("t45", "sdv_turn_45", sim_time=75.0),
          Run("t90", "sdv_turn_90", sim_time=75.0), Run("lane", "sdv_lane_change_current", sim_time=110.0)), f6,
         partial=True),
    Case("F7", "Chapter VII: noise (φ, T_r) and slow navigation updates", "Chism 1990 §4.9 (Figs. 45-62)",
         (Run("phi05", "repro_f7_noise_phi05"), Run("phi5", "repro_f7_noise_phi5"),
          Run("tr05", "repro_f7_noise_tr05")), f7,
         not_flown=(("y updated every 30 steps: φ = 0.5 unstable, φ = 5 stable", "Figs. 58/60",
                     "the graph's y is the EKF estimate, propagated between fixes by the IMU and DVL; no input "
                     "holds the navigation for N steps"),)),
    Case("F8", "ROC with the exact model: critically damped error dynamics", "Roy et al. 2013 §6.2",
         (Run("roc", "repro_f8_roc_exact"),), f8),
    Case("F9", "ROC vs TDC on the lawn mower under |sin| payload variation", "Roy et al. 2013 §5.2",
         (Run("roc", "repro_f9_lawn_mower_roc"), Run("tdc", "repro_f9_lawn_mower_tdc")), f9),
    Case("F10", "Sensor fusion: fused position error below the raw sensor's", "Roy et al. 2013 §3, §5.3",
         (Run("roc", "repro_f10_roc_survey"),), f10,
         not_flown=(("ROC path error with vs without fusion", "with fusion lower (Fig. 10)",
                     "the controller always flies the EKF estimate; the graph has no raw-sensor path to it"),)),
    Case("F11", "Robust filter station keeping (JHUROV, eq. 39 disturbance)", "Song & Arshad 2016 §3.1, §4-5",
         (Run("station", "song2016_station_keeping", sim_time=280.0),), f11),
    Case("F12", "Robust filter on the helix", "Song & Arshad 2016 §3.2, §5",
         not_flown=(("helix: max x error / heading error", "0.0558 m / ≤ 0.005 rad (notes §5)",
                     "the planner gives straight way-point legs only; the helix is a time-parameterised reference "
                     "(ψ_d = 0.04 t − 0.1, z_d = 2.5 ψ_d/π) that no mission can express"),)),
    Case("F13", "NN backstepping at its required 200 Hz", "Xu et al. 2020 §5-6",
         (Run("nn", "repro_f13_nn_line"),), f13),
    Case("F16", "Mehdi 2017 depth cascade (P over PI), 1 m step", "Mehdi 2017 §2.2, §5 V7",
         (Run("depth", "repro_f16_depth_cascade"),), f16),
    Case("G1", "Guidance: LOS stand-off vs ILOS/ALOS in a 2 ft/s beam current (SDV, sdv_heading)",
         "README 'Guidance laws'; Fossen LOS/ILOS/ALOS",
         (Run("los", "repro_guidance_los"), Run("ilos", "repro_guidance_ilos"), Run("alos", "repro_guidance_alos")),
         guidance, partial=True),
)


def case_by_id() -> dict[str, Case]:
    return {c.id: c for c in CASES}
