"""The reproduce table: one row per published figure, from every seed's measure of it."""

from __future__ import annotations

import math
from dataclasses import dataclass

from auv_bringup.reproduce.model import Measure

PASS, FAIL, NOT_FLOWN = "pass", "FAIL", "not flown"


@dataclass
class Row:
    case: str
    quantity: str
    measured: str
    published: str
    tolerance: str
    result: str
    why: str = ""
    values: tuple[float, ...] = ()  # the checked value of each seed (what a test can recompute)


def measured_row(case: str, per_seed: list[Measure]) -> Row:
    """The row of one figure over the seeds: seed 1's value as printed, every seed's value, all must pass."""
    first = per_seed[0]
    passed = all(m.passed for m in per_seed)
    shown = first.text()
    values = tuple(float(m.value) for m in per_seed)
    if len(per_seed) > 1:
        shown += "; seeds: " + " / ".join(f"{v:.4g}" if math.isfinite(v) else "n/a" for v in values)
    why = "" if passed else next((m.why for m in per_seed if not m.passed and m.why), "")
    return Row(case, first.quantity, shown, first.published, first.tolerance, PASS if passed else FAIL, why, values)


def markdown(rows: list[Row]) -> str:
    head = "| case | figure | measured (graph, from the bag) | published | tolerance | result | why |"
    lines = [head, "|---|---|---|---|---|---|---|"]
    for r in rows:
        cells = (r.case, r.quantity, r.measured, r.published, r.tolerance, r.result, r.why)
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines)


def parse_markdown(text: str) -> list[dict[str, str]]:
    """The rows of a table `markdown` printed (for tests and tools reading the command's output)."""
    keys = ("case", "figure", "measured", "published", "tolerance", "result", "why")
    rows = []
    for line in text.splitlines():
        if not line.startswith("| ") or line.startswith("| case |"):
            continue
        cells = [c.strip().replace("\\|", "|") for c in line.strip()[2:-2].split(" | ")]
        if len(cells) == len(keys):
            rows.append(dict(zip(keys, cells, strict=True)))
    return rows
