"""The short human-readable run summary printed on the terminal (bringup, report.py); JSON stays for --json."""

from __future__ import annotations

from collections.abc import Mapping

from auv_bringup.report.labels import ACTUATION_KEYS, actuator_figure, label, value_text

# keys in print order, before and after the actuation figures; a key the summary does not have is left out
HEAD = ("run", "scenario", "engine", "mode", "vehicle", "mission", "controller", "seed", "mission_status",
        "mission_completed_at", "sim_time", "wall_time", "real_time_factor", "real_time_factor_requested",
        "cross_track_rms_straight", "cross_track_max_abs", "along_track_rms", "depth_tracking_rms",
        "estimator_horizontal_rms", "estimator_depth_rms", "estimator_within_3sigma")
TAIL = ("error", "crashed_nodes", "report")


def _keys(summary: Mapping[str, object]) -> list[str]:
    """HEAD, then the thruster figures, then every per-actuator figure in the summary's order, then TAIL."""
    actuators = [key for key in summary if actuator_figure(key) is not None]
    return [key for key in (*HEAD, *ACTUATION_KEYS, *actuators, *TAIL) if key in summary]


def summary_table(summary: Mapping[str, object]) -> str:
    """Label / value lines for the figures the summary has (empty errors and crash lists left out)."""
    rows = [(label(key).text, value_text(key, summary[key])) for key in _keys(summary)
            if not (key in ("error", "crashed_nodes") and not summary[key])]
    for ns, vehicle in (summary.get("vehicles") or {}).items():  # fleet runs: one line per vehicle
        rows.append((f"  {ns}", f"{vehicle.get('mission_status')}, cross-track RMS "
                                f"{value_text('cross_track_rms_straight', vehicle.get('cross_track_rms_straight'))}"))
    events = summary.get("events")
    if isinstance(events, list):
        order = ("OK", "WARN", "ERROR")
        worst = max((e.get("level") for e in events if e.get("level") in order), key=order.index, default=None)
        total = len(events) + int(summary.get("events_not_listed") or 0)
        rows.append(("events", f"{total}" + (f" (worst {worst}; listed in summary.yaml)" if worst else "")))
    if "ok" in summary:
        rows.append(("ok", "yes" if summary["ok"] else "NO"))
    width = max(len(text) for text, _ in rows)
    return "\n".join(f"{text:<{width}}  {value}" for text, value in rows)
