"""The report's actuation figures, chosen by what the vehicle description says moves the vehicle.

Each kind of actuator (auv_common.actuation) gets the figures that mean something for it:
  thruster   share of steps with a thruster saturated, commanded - achieved wrench error (force, torque),
             mean |delivered thrust|: an allocator maps a wrench onto thrusters, so its error is the point;
  fin        per fin: deflection RMS (deg), sign reversals per minute (chatter wears a fin's drive),
             share of the steps commanded to its stops (the law asking more than the fin has);
  propeller  per propeller: mean and RMS shaft speed (rpm).
A fin-and-propeller vehicle therefore gets no thrust or wrench figures: its autopilot steers with a
rudder and planes at the speed it has, and a wrench "error" against the allocator's own linear fin
model says little about it.

The figures come from the delivered actuator state (/actuators/state), the time at the stops from the
command (/actuators/command), each actuator read from the JointState array its kind uses. Keys of
per-actuator figures are `<actuator name><suffix>` (e.g. `rudder_deflection_rms_deg`); report/labels.py
names them for people.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from auv_bringup.report.figures_of_merit import figure as _figure
from auv_bringup.report.series import RunSeries
from auv_common.accuracy import rms
from auv_common.actuation import FIN, PROPELLER, THRUSTER, Actuator, of_kind

SATURATED = 0.5  # a saturation flag (0/1 effort) counts above this
# A fin is at a stop when its command is within this share of its travel of the limit: the actuation node
# clips the command there exactly (the margin only absorbs rounding). The command, not the delivered angle:
# the delivered one is a lag that approaches the stop and never quite reaches it.
STOP_MARGIN = 1e-6
# A sign reversal is counted when the fin crosses from one side of this band to the other (share of its
# limit): dither of a few micro-radians about zero is no reversal of the drive.
REVERSAL_BAND = 0.01

DEFLECTION_RMS, REVERSALS, AT_STOPS = "_deflection_rms_deg", "_reversals_per_min", "_at_stops_fraction"
RPM_MEAN, RPM_RMS = "_rpm_mean", "_rpm_rms"


def sign_reversals(values: np.ndarray, band: float) -> int:
    """How often the signal crosses from <= -band to >= +band or back (hysteresis: time inside the band
    keeps the side last left)."""
    side = 0
    count = 0
    for v in values:
        now = 1 if v >= band else -1 if v <= -band else 0
        if now and side and now != side:
            count += 1
        if now:
            side = now
    return count


def _paired_rows(a_t: np.ndarray, b_t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    index = {round(float(t) * 1e9): j for j, t in enumerate(b_t)}
    pairs = [(i, index[round(float(t) * 1e9)]) for i, t in enumerate(a_t) if round(float(t) * 1e9) in index]
    return np.array([i for i, _ in pairs], dtype=int), np.array([j for _, j in pairs], dtype=int)


def thruster_metrics(series: RunSeries, thrusters: Sequence[Actuator]) -> dict:
    """Saturation share, wrench error RMS (N, N m) and mean |thrust| (N) over the thrusters."""
    out: dict = {}
    flags = np.array([series.saturation.values(t.name, THRUSTER) for t in thrusters if t.name in
                      series.saturation.names]).T
    out["saturation_fraction"] = _figure(np.mean(np.any(flags > SATURATED, axis=1))) if flags.size else None
    cmd, ach = _paired_rows(series.wrench.t, series.wrench_achieved.t)
    if cmd.size:
        diff = series.wrench.values[cmd] - series.wrench_achieved.values[ach]
        out["wrench_force_error_rms"] = _figure(rms(np.linalg.norm(diff[:, :3], axis=1)))
        out["wrench_torque_error_rms"] = _figure(rms(np.linalg.norm(diff[:, 3:], axis=1)))
    else:
        out["wrench_force_error_rms"] = out["wrench_torque_error_rms"] = None
    delivered = np.array([series.delivered.values(t.name, THRUSTER) for t in thrusters
                          if t.name in series.delivered.names])
    out["mean_abs_thrust"] = _figure(np.mean(np.abs(delivered))) if delivered.size else None
    return out


def fin_metrics(series: RunSeries, fin: Actuator) -> dict:
    """Deflection RMS (deg) and sign reversals per minute of the delivered angle, and the share of the steps
    the fin is commanded to one of its stops, of one fin."""
    angle = series.delivered.values(fin.name, FIN)
    t = series.delivered.t
    limit = min(abs(fin.low), abs(fin.high))
    minutes = (float(t[-1]) - float(t[0])) / 60.0 if t.size else 0.0
    command = series.command.values(fin.name, FIN)
    margin = STOP_MARGIN * (fin.high - fin.low)
    at_stops = (command >= fin.high - margin) | (command <= fin.low + margin)
    return {
        fin.name + DEFLECTION_RMS: _figure(math.degrees(rms(angle))) if angle.size else None,
        fin.name + REVERSALS: (_figure(sign_reversals(angle, REVERSAL_BAND * limit) / minutes)
                               if angle.size and minutes > 0.0 else None),
        fin.name + AT_STOPS: _figure(np.mean(at_stops)) if command.size else None,
    }


def propeller_metrics(series: RunSeries, propeller: Actuator) -> dict:
    """Mean and RMS shaft speed (rpm) of one propeller."""
    rpm = series.delivered.values(propeller.name, PROPELLER)
    return {propeller.name + RPM_MEAN: _figure(np.mean(rpm)) if rpm.size else None,
            propeller.name + RPM_RMS: _figure(rms(rpm)) if rpm.size else None}


def actuation_metrics(series: RunSeries, actuators: Sequence[Actuator]) -> dict:
    """The figures of every kind of actuator the vehicle has (a kind it lacks gives none)."""
    out: dict = {}
    thrusters = of_kind(actuators, THRUSTER)
    if thrusters:
        out.update(thruster_metrics(series, thrusters))
    for fin in of_kind(actuators, FIN):
        out.update(fin_metrics(series, fin))
    for propeller in of_kind(actuators, PROPELLER):
        out.update(propeller_metrics(series, propeller))
    return out
