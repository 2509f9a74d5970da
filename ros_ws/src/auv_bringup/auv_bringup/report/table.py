"""The short human-readable run summary printed on the terminal (bringup, report.py); JSON stays for --json."""

from __future__ import annotations

from collections.abc import Mapping

# (label, key, unit) in print order; a key the summary does not have is left out
ROWS = (
    ("run", "run", ""), ("scenario", "scenario", ""), ("engine", "engine", ""), ("mode", "mode", ""),
    ("vehicle", "vehicle", ""), ("mission", "mission", ""), ("controller", "controller", ""),
    ("seed", "seed", ""), ("mission status", "mission_status", ""), ("completed at", "mission_completed_at", " s"),
    ("sim time", "sim_time", " s"), ("wall time", "wall_time", " s"), ("real-time factor", "real_time_factor", "x"),
    ("real-time factor requested", "real_time_factor_requested", "x"),
    ("cross-track RMS (straight legs)", "cross_track_rms_straight", " m"),
    ("cross-track max |e|", "cross_track_max_abs", " m"), ("along-track RMS", "along_track_rms", " m"),
    ("depth tracking RMS", "depth_tracking_rms", " m"),
    ("estimator horizontal RMS", "estimator_horizontal_rms", " m"),
    ("estimator depth RMS", "estimator_depth_rms", " m"), ("estimator within 3 sigma", "estimator_within_3sigma", ""),
    ("steps with a saturated thruster", "saturation_fraction", ""),
    ("wrench force error RMS", "wrench_force_error_rms", " N"),
    ("wrench torque error RMS", "wrench_torque_error_rms", " N m"), ("mean |thrust|", "mean_abs_thrust", " N"),
    ("error", "error", ""), ("crashed nodes", "crashed_nodes", ""), ("report", "report", ""),
)


def _text(value: object, unit: str) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.4g}{unit}"
    return f"{value}{unit}"


def summary_table(summary: Mapping[str, object]) -> str:
    """Label / value lines for the figures the summary has (empty errors and crash lists left out)."""
    rows = [(label, _text(summary[key], unit)) for label, key, unit in ROWS
            if key in summary and not (key in ("error", "crashed_nodes") and not summary[key])]
    for ns, vehicle in (summary.get("vehicles") or {}).items():  # fleet runs: one line per vehicle
        rows.append((f"  {ns}", f"{vehicle.get('mission_status')}, cross-track RMS "
                                f"{_text(vehicle.get('cross_track_rms_straight'), ' m')}"))
    events = summary.get("events")
    if isinstance(events, list):
        order = ("OK", "WARN", "ERROR")
        worst = max((e.get("level") for e in events if e.get("level") in order), key=order.index, default=None)
        total = len(events) + int(summary.get("events_not_listed") or 0)
        rows.append(("events", f"{total}" + (f" (worst {worst}; listed in summary.yaml)" if worst else "")))
    if "ok" in summary:
        rows.append(("ok", "yes" if summary["ok"] else "NO"))
    width = max(len(label) for label, _ in rows)
    return "\n".join(f"{label:<{width}}  {value}" for label, value in rows)
