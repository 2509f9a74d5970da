"""The static report page: one self-contained HTML file (figures inlined as base64 PNG, no script, no link
outside the file), so it opens offline, from a mail attachment or a CI artefact alike."""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Mapping, Sequence

from auv_bringup.report.labels import label, value_text

STYLE = """
body { font-family: sans-serif; margin: 2em auto; max-width: 1000px; color: #222; }
table { border-collapse: collapse; margin-bottom: 1.5em; }
td, th { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; font-size: 0.9em; }
th { background: #f2f2f2; }
figure { margin: 1.5em 0; }
img { max-width: 100%; }
.ok { color: #1a7f37; font-weight: bold; } .bad { color: #b42318; font-weight: bold; }
tr.warn td { background: #fff6dd; } tr.error td { background: #fde7e7; }
"""


def _cell(value: object) -> str:
    if isinstance(value, dict | list):
        return html.escape(json.dumps(value, sort_keys=True))
    return html.escape("—" if value is None else str(value))


def _metric_row(key: str, value: object) -> str:
    """figure (its label, or the key) | value with its unit, shares in % | the metrics.json key."""
    named = label(key)
    shown = _cell(value) if named is None or isinstance(value, dict | list) else html.escape(value_text(key, value))
    return (f"<tr><th>{html.escape(named.text if named else key)}</th><td>{shown}</td>"
            f"<td><code>{html.escape(key)}</code></td></tr>")


def metrics_table(metrics: Mapping[str, object]) -> str:
    rows = "".join(_metric_row(key, value) for key, value in metrics.items() if key not in ("message_counts", "events"))
    return f"<table><tr><th>figure</th><th>value</th><th>metrics.json key</th></tr>{rows}</table>"


def events_table(events: Sequence[Mapping[str, object]]) -> str:
    """The run's events (auv_common.events): sim time, level, node, what happened."""
    if not events:
        return "<p>No event: no fault, swap, pause, trip, timeout or refused input.</p>"
    rows = "".join(
        f'<tr class="{html.escape(str(e.get("level", "")).lower())}"><td>{float(e["t"]):.3f}</td>'
        f'<td>{html.escape(str(e.get("level")))}</td><td>{html.escape(str(e.get("node")))}</td>'
        f'<td>{html.escape(str(e.get("message")))}'
        + (f' (x{int(e["count"])})' if int(e.get("count", 1)) > 1 else "") + "</td></tr>"
        for e in events)
    return f"<table><tr><th>t [s]</th><th>level</th><th>node</th><th>event</th></tr>{rows}</table>"


def counts_table(counts: Mapping[str, int]) -> str:
    rows = "".join(f"<tr><td>{html.escape(topic)}</td><td>{count}</td></tr>" for topic, count in sorted(counts.items()))
    return f"<table><tr><th>topic</th><th>messages</th></tr>{rows}</table>"


def render(title: str, metrics: Mapping[str, object], figures: Sequence[tuple[str, str, bytes]]) -> str:
    """The page: verdict, metrics table, the run's events, every figure, the bag's message counts."""
    status = metrics.get("mission_status")
    verdict_class = "ok" if status == "completed" else "bad"
    blocks = "".join(
        f'<figure id="{html.escape(stem)}"><figcaption><h3>{html.escape(caption)}</h3></figcaption>'
        f'<img alt="{html.escape(caption)}" src="data:image/png;base64,{base64.b64encode(png).decode("ascii")}">'
        f"</figure>"
        for stem, caption, png in figures)
    counts = metrics.get("message_counts")
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>{html.escape(title)}</title><style>{STYLE}</style></head><body>"
        f"<h1>{html.escape(title)}</h1>"
        f'<p>mission: <span class="{verdict_class}">{html.escape(str(status))}</span></p>'
        f"<h2>Figures of merit</h2>{metrics_table(metrics)}"
        + (f"<h2>Events</h2>{events_table(metrics['events'])}" if isinstance(metrics.get("events"), list) else "")
        + f"<h2>Figures</h2>{blocks}"
        + (f"<h2>Bag</h2>{counts_table(counts)}" if isinstance(counts, dict) else "")
        + "</body></html>\n"
    )
