"""What people read for each figure of a run: its name, its unit, and whether it is a share shown in %.

metrics.json keeps the numbers as computed (SI or the unit its key names; shares as fractions 0..1);
the terminal summary (table.py) and the report page (page.py) show them through `label` and
`value_text`, so both say the same thing with the unit on every dimensional figure. A per-actuator
figure (report/actuation.py) is named from the actuator's own name and the figure's suffix.
"""

from __future__ import annotations

from dataclasses import dataclass

from auv_bringup.report.actuation import AT_STOPS, DEFLECTION_RMS, REVERSALS, RPM_MEAN, RPM_RMS


@dataclass(frozen=True)
class Label:
    """text: what the figure is; unit: shown after the value ('' = a count or a word); share: a fraction
    0..1 shown in %."""

    text: str
    unit: str = ""
    share: bool = False


LABELS: dict[str, Label] = {
    "run": Label("run"), "scenario": Label("scenario"), "engine": Label("engine"), "mode": Label("mode"),
    "vehicle": Label("vehicle"), "mission": Label("mission"), "controller": Label("controller"),
    "seed": Label("seed"), "mission_status": Label("mission status"), "legs": Label("legs"),
    "mission_completed_at": Label("completed at", "s"), "sim_time": Label("sim time", "s"),
    "wall_time": Label("wall time", "s"), "real_time_factor": Label("real-time factor", "x"),
    "real_time_factor_requested": Label("real-time factor requested", "x"),
    "cross_track_rms_straight": Label("cross-track RMS (straight legs)", "m"),
    "cross_track_max_abs": Label("cross-track max |e|", "m"), "along_track_rms": Label("along-track RMS", "m"),
    "depth_tracking_rms": Label("depth tracking RMS", "m"),
    "estimator_horizontal_rms": Label("estimator horizontal RMS", "m"),
    "estimator_depth_rms": Label("estimator depth RMS", "m"),
    "estimator_within_3sigma": Label("estimator samples within 3 sigma", share=True),
    "saturation_fraction": Label("steps with a thruster saturated", share=True),
    "wrench_force_error_rms": Label("wrench force error RMS", "N"),
    "wrench_torque_error_rms": Label("wrench torque error RMS", "N m"),
    "mean_abs_thrust": Label("mean |thrust| per thruster", "N"),
    "events_not_listed": Label("events not listed"), "error": Label("error"),
    "crashed_nodes": Label("crashed nodes"), "report": Label("report"),
}
# Thruster figures, then each actuator's own (actuation.py), in this order on the terminal
ACTUATION_KEYS = ("saturation_fraction", "wrench_force_error_rms", "wrench_torque_error_rms", "mean_abs_thrust")
PER_ACTUATOR: dict[str, Label] = {
    DEFLECTION_RMS: Label("deflection RMS", "deg"),
    REVERSALS: Label("sign reversals", "/min"),
    AT_STOPS: Label("steps commanded to the stops", share=True),
    RPM_MEAN: Label("mean shaft speed", "rpm"),
    RPM_RMS: Label("shaft speed RMS", "rpm"),
}


def actuator_figure(key: str) -> tuple[str, Label] | None:
    """(actuator name, the figure's label) of a per-actuator key such as 'rudder_deflection_rms_deg'."""
    for suffix, label in PER_ACTUATOR.items():
        if key.endswith(suffix) and len(key) > len(suffix):
            return key[: -len(suffix)], label
    return None


def label(key: str) -> Label | None:
    """The label of a figure's key, or None for a key people are not shown by name."""
    if key in LABELS:
        return LABELS[key]
    found = actuator_figure(key)
    if found is None:
        return None
    name, figure = found
    return Label(f"{name.replace('_', ' ')} {figure.text}", figure.unit, figure.share)


def value_text(key: str, value: object) -> str:
    """The value as shown: a share in % (one decimal place more than whole), a number to 4 significant
    figures with its unit, '-' for none."""
    if value is None:
        return "-"
    found = label(key)
    unit = found.unit if found else ""
    if found is not None and found.share and isinstance(value, int | float) and not isinstance(value, bool):
        return f"{100.0 * value:.4g} %"
    text = f"{value:.4g}" if isinstance(value, float) else f"{value}"
    return text + ("" if not unit else unit if unit in ("x", "/min") else f" {unit}")
