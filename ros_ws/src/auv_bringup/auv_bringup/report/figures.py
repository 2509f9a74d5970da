"""The report's figures as PNG bytes, drawn with matplotlib's Agg canvas (no display, no pyplot state).

Each function takes the run's series and returns one PNG; `all_figures` gives them in report order
with their titles. Axes follow the data's frames: plan view east (x) / north (y) in the map frame,
depth positive down, attitude NED/FRD Euler angles, wrenches base_link FLU as recorded.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from auv_bringup.report.figures_of_merit import estimator_errors, tracking
from auv_bringup.report.series import RunSeries
from auv_common.actuation import FIN, PROPELLER, THRUSTER, Actuator, of_kind
from auv_common.gc_pause import gc_paused
from auv_guidance.track import Leg

DPI = 100
PNG_COMPRESS_LEVEL = 3
TRUTH, ESTIMATE, REFERENCE = "tab:blue", "tab:orange", "tab:green"


EVENT_COLOURS = {"WARN": "tab:orange", "ERROR": "tab:red"}


def _mark_events(fig: Figure, events: Sequence[dict]) -> None:
    """A thin vertical line on every time axis at each WARN / ERROR event (the page's event table lists them)."""
    for ax in fig.axes:
        for event in events:
            colour = EVENT_COLOURS.get(str(event.get("level")))
            if colour is not None:
                ax.axvline(float(event["t"]), color=colour, lw=0.9, alpha=0.6)


def _png(fig: Figure, events: Sequence[dict] = ()) -> bytes:
    """Lay the figure out (tight), render it once on the Agg canvas, and encode the pixels as an RGB PNG.
    `events` (time plots only) are marked first.

    Figure.savefig would lay it out again and draw it twice (tight_layout leaves a placeholder layout
    engine behind, for which print_figure makes a dry-run draw first), then encode RGBA at zlib level 6.
    The figure is opaque, so dropping the alpha channel keeps every pixel; level 3 encodes RGB about
    40 % faster than that, into a slightly smaller file.
    """
    _mark_events(fig, events)
    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(DPI)
    fig.tight_layout()
    canvas.draw()
    size = canvas.get_width_height(physical=True)
    image = Image.frombuffer("RGBA", size, canvas.buffer_rgba(), "raw", "RGBA", 0, 1).convert("RGB")
    buffer = io.BytesIO()
    image.save(buffer, format="png", compress_level=PNG_COMPRESS_LEVEL, dpi=(DPI, DPI))
    return buffer.getvalue()


def leg_switches(series: RunSeries) -> list[tuple[float, int]]:
    """(time, new leg) at every step where the planner's active leg changed."""
    legs = series.status.leg
    return [(float(series.status.t[i]), int(legs[i])) for i in range(1, len(legs)) if legs[i] != legs[i - 1]]


def _mark_switches(ax, series: RunSeries) -> None:
    for t, _leg in leg_switches(series):
        ax.axvline(t, color="0.6", lw=0.8, ls=":")


def plan_view(series: RunSeries, legs: Sequence[Leg]) -> bytes:
    fig = Figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot()
    if legs:
        points = np.array([legs[0].start] + [leg.end for leg in legs])
        ax.plot(points[:, 1], points[:, 0], "--", color="0.4", lw=1.2, label="path")
        ax.plot(points[1:, 1], points[1:, 0], "s", color="k", ms=7, mfc="none", label="way-points")
        for i, p in enumerate(points[1:], start=1):
            ax.annotate(f"WP{i}", (p[1], p[0]), textcoords="offset points", xytext=(6, 6), fontsize=8)
    ax.plot(series.truth.position[:, 1], series.truth.position[:, 0], color=TRUTH, lw=1.5, label="true track")
    ax.plot(series.estimate.position[:, 1], series.estimate.position[:, 0], color=ESTIMATE, lw=1.0,
            label="estimated track")
    index = {round(t * 1e9): i for i, t in enumerate(series.truth.t)}
    switches = [series.truth.position[index[round(t * 1e9)]] for t, _ in leg_switches(series)
                if round(t * 1e9) in index]
    if switches:
        s = np.array(switches)
        ax.plot(s[:, 1], s[:, 0], "^", color="tab:red", ms=8, label="leg switches")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("plan view (map frame)")
    return _png(fig)


def depth(series: RunSeries, events: Sequence[dict] = ()) -> bytes:
    fig = Figure(figsize=(9, 3.5))
    ax = fig.add_subplot()
    ax.plot(series.reference.t, series.reference.position[:, 2], color=REFERENCE, lw=1.0, ls="--", label="reference")
    ax.plot(series.truth.t, series.truth.position[:, 2], color=TRUTH, lw=1.5, label="true")
    ax.plot(series.estimate.t, series.estimate.position[:, 2], color=ESTIMATE, lw=1.0, label="estimated")
    _mark_switches(ax, series)
    ax.invert_yaxis()
    ax.set_xlabel("sim time (s)")
    ax.set_ylabel("depth (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return _png(fig, events)


def track_errors(series: RunSeries, legs: Sequence[Leg], events: Sequence[dict] = ()) -> bytes:
    err = tracking(series, legs)
    fig = Figure(figsize=(9, 5))
    for row, (values, label) in enumerate(((err.cross, "cross-track (m, + right)"),
                                           (err.along, "along-track, reference ahead (m)"))):
        ax = fig.add_subplot(2, 1, row + 1)
        ax.plot(err.t, values, ".", ms=2, color=TRUTH)
        ax.axhline(0.0, color="k", lw=0.6)
        _mark_switches(ax, series)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
    ax.set_xlabel("sim time (s)")
    return _png(fig, events)


def estimator(series: RunSeries, events: Sequence[dict] = ()) -> bytes:
    t, error, sigma = estimator_errors(series)
    fig = Figure(figsize=(9, 6.5))
    for axis, label in enumerate(("north", "east", "down")):
        ax = fig.add_subplot(3, 1, axis + 1)
        ax.fill_between(t, -3 * sigma[:, axis], 3 * sigma[:, axis], color=ESTIMATE, alpha=0.25, label="±3σ")
        ax.plot(t, error[:, axis], color=ESTIMATE, lw=1.0, label="estimate - truth")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel(f"{label} error (m)", fontsize=8)
        ax.grid(True, alpha=0.3)
        if axis == 0:
            ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel("sim time (s)")
    return _png(fig, events)


def attitude(series: RunSeries, events: Sequence[dict] = ()) -> bytes:
    fig = Figure(figsize=(9, 6.5))
    for axis, label in enumerate(("roll", "pitch", "yaw (NED)")):
        ax = fig.add_subplot(3, 1, axis + 1)
        ax.plot(series.truth.t, np.degrees(series.truth.euler[:, axis]), color=TRUTH, lw=1.5, label="true")
        ax.plot(series.estimate.t, np.degrees(series.estimate.euler[:, axis]), color=ESTIMATE, lw=1.0,
                label="estimated")
        if axis == 2:
            ax.plot(series.reference.t, np.degrees(series.reference.euler[:, axis]), color=REFERENCE, lw=1.0,
                    ls="--", label="reference")
        ax.set_ylabel(f"{label} (deg)", fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel("sim time (s)")
    return _png(fig, events)


def wrench(series: RunSeries, events: Sequence[dict] = ()) -> bytes:
    fig = Figure(figsize=(10, 7))
    labels = ("Fx (N)", "Fy (N)", "Fz (N)", "Mx (N m)", "My (N m)", "Mz (N m)")
    for i, label in enumerate(labels):
        ax = fig.add_subplot(3, 2, 2 * (i % 3) + i // 3 + 1)
        ax.plot(series.wrench.t, series.wrench.values[:, i], color="tab:purple", lw=1.0, label="commanded")
        ax.plot(series.wrench_achieved.t, series.wrench_achieved.values[:, i], color="tab:cyan", lw=1.0,
                ls="--", label="achieved")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(loc="upper right", fontsize=8)
    fig.suptitle("wrench, base_link (FLU)")
    return _png(fig, events)


def thrusters(series: RunSeries, events: Sequence[dict] = (), names: Sequence[str] | None = None) -> bytes:
    """Command, delivered thrust and saturation of each thruster (`names`: the description's thrusters)."""
    names = list(names) if names is not None else (series.command.names or series.delivered.names)
    rows = max(len(names), 1)
    fig = Figure(figsize=(9, 1.6 * rows + 0.8))
    for i, name in enumerate(names):
        ax = fig.add_subplot(rows, 1, i + 1)
        flags = series.saturation.values(name, THRUSTER)
        if flags.size:
            ax.fill_between(series.saturation.t, 0.0, 1.0, where=flags > 0.5, color="tab:red", alpha=0.2,
                            transform=ax.get_xaxis_transform(), step="mid", label="saturated")
        ax.plot(series.command.t, series.command.values(name, THRUSTER), color="tab:purple", lw=1.0, label="command")
        ax.plot(series.delivered.t, series.delivered.values(name, THRUSTER), color="tab:cyan", lw=1.0, ls="--",
                label="delivered")
        ax.set_ylabel(f"{name} (N)", fontsize=8)
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(loc="upper right", fontsize=8, ncol=3)
    ax.set_xlabel("sim time (s)")
    return _png(fig, events)


def fins_and_propellers(series: RunSeries, actuators: Sequence[Actuator], events: Sequence[dict] = ()) -> bytes:
    """Each fin's commanded and delivered deflection (deg) against its stops, each propeller's shaft speed (rpm)."""
    shown = [a for a in actuators if a.kind in (FIN, PROPELLER)]
    fig = Figure(figsize=(9, 1.8 * max(len(shown), 1) + 0.8))
    for i, actuator in enumerate(shown):
        ax = fig.add_subplot(len(shown), 1, i + 1)
        scale, unit = (math.degrees(1.0), "deg") if actuator.kind == FIN else (1.0, "rpm")
        for stop in (actuator.low, actuator.high):
            ax.axhline(stop * scale, color="tab:red", lw=0.8, ls=":")
        ax.plot(series.command.t, series.command.values(actuator.name, actuator.kind) * scale, color="tab:purple",
                lw=1.0, label="command")
        ax.plot(series.delivered.t, series.delivered.values(actuator.name, actuator.kind) * scale, color="tab:cyan",
                lw=1.0, ls="--", label="delivered")
        ax.set_ylabel(f"{actuator.name.replace('_', ' ')} ({unit})", fontsize=8)
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(loc="upper right", fontsize=8, ncol=2)
    ax.set_xlabel("sim time (s)")
    fig.suptitle("fins and propeller (dotted: the stops)")
    return _png(fig, events)


def actuation_figures(series: RunSeries, actuators: Sequence[Actuator],
                      events: Sequence[dict]) -> list[tuple[str, str, bytes]]:
    """The figures of each kind of actuator the vehicle has: wrench and thrusters for thrusters, deflections
    and shaft speeds for fins and propellers."""
    out = []
    thruster_names = [a.name for a in of_kind(actuators, THRUSTER)]
    if thruster_names:
        out += [("wrench", "Commanded vs achieved wrench", wrench(series, events)),
                ("thrusters", "Thrusters: command, delivered thrust, saturation",
                 thrusters(series, events, thruster_names))]
    if of_kind(actuators, FIN) or of_kind(actuators, PROPELLER):
        out.append(("fins_propeller", "Fins and propeller: deflection against the stops, shaft speed",
                    fins_and_propellers(series, actuators, events)))
    return out


def all_figures(series: RunSeries, legs: Sequence[Leg], events: Sequence[dict] = (),
                actuators: Sequence[Actuator] = ()) -> list[tuple[str, str, bytes]]:
    """(file stem, title, PNG) of every figure, in report order; WARN / ERROR `events` marked on the time plots.
    The actuation figures are those of the kinds of `actuators` (the vehicle description's)."""
    with gc_paused():
        return [
            ("plan_view", "Plan view: path, way-points, leg switches, true and estimated tracks",
             plan_view(series, legs)),
            ("depth", "Depth vs time", depth(series, events)),
            ("track_errors", "Cross-track and along-track error (ground truth vs active leg)",
             track_errors(series, legs, events)),
            ("estimator_error", "Estimator position error with its ±3σ bound", estimator(series, events)),
            ("attitude", "Attitude", attitude(series, events)),
            *actuation_figures(series, actuators, events),
        ]
