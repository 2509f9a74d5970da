"""The reproduce page: index.html in the output folder, the table and one section per case with its figures
(our curves from the bags, the paper's where the notes give values), PNGs inlined so it opens offline."""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

from auv_bringup.reproduce.model import Case, Plot
from auv_bringup.reproduce.table import FAIL, PASS, Row


def draw(plot: Plot) -> bytes:
    """One Plot as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 3.6), dpi=110)
    for label, x, y in plot.series:
        ax.plot(x, y, linewidth=1.0, label=label)
    for label, x, y in plot.paper:
        ax.plot(x, y, "k--", linewidth=1.0, label=label)
    for label, y in plot.hlines:
        ax.axhline(y, color="0.3", linestyle=":", linewidth=1.0, label=label or None)
    for label, x in plot.vlines:
        ax.axvline(x, color="0.3", linestyle="-.", linewidth=1.0, label=label or None)
    if plot.equal_axes:
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(plot.title, fontsize=10)
    ax.set_xlabel(plot.xlabel)
    ax.set_ylabel(plot.ylabel)
    ax.grid(linewidth=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()


def _table(rows: list[Row]) -> str:
    head = "".join(f"<th>{h}</th>" for h in ("case", "figure", "measured (graph)", "published", "tolerance",
                                             "result", "why"))
    body = []
    for r in rows:
        colour = {PASS: "#dfd", FAIL: "#fdd"}.get(r.result, "#eee")
        cells = (r.case, r.quantity, r.measured, r.published, r.tolerance, r.result, r.why)
        body.append(f'<tr style="background:{colour}">' + "".join(f"<td>{html.escape(c)}</td>" for c in cells)
                    + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def write_page(out: Path, rows: list[Row], cases: list[Case], plots: dict[str, list[Plot]],
               commands: dict[str, list[str]], header: str) -> Path:
    sections = []
    for case in cases:
        mine = [r for r in rows if r.case == case.id]
        images = "".join(f'<img alt="{html.escape(p.title)}" src="data:image/png;base64,'
                         f'{base64.b64encode(draw(p)).decode()}">' for p in plots.get(case.id, []))
        flown = "".join(f"<li><code>{html.escape(c)}</code></li>" for c in commands.get(case.id, []))
        sections.append(f"<h2>{case.id}: {html.escape(case.title)}</h2><p>Source: {html.escape(case.source)}</p>"
                        + (f"<p>Flown (each re-flyable by hand to the same bag):</p><ul>{flown}</ul>" if flown else "")
                        + _table(mine) + images)
    style = ("body{font-family:sans-serif;margin:2em;max-width:1200px}table{border-collapse:collapse;margin:1em 0}"
             "td,th{border:1px solid #999;padding:3px 6px;font-size:13px;vertical-align:top}img{display:block;"
             "margin:0.5em 0}")
    page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>auv reproduce</title><style>{style}</style>"
            f"</head><body><h1>The seeds' published results through the graph</h1><p>{html.escape(header)}</p>"
            + _table(rows) + "".join(sections) + "</body></html>")
    path = out / "index.html"
    path.write_text(page)
    return path
