"""Files the repository generates from code (JSON schemas, the parameter reference): written, or checked
to be current, the same way by every export script (scripts/export_*.py), so a test can fail while one
is stale."""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping
from pathlib import Path


def write_or_check(files: Mapping[Path, str], check: bool, root: Path, script: str) -> int:
    """Write every file (text as given, UTF-8), or with `check` compare each with what is shipped; 1 and a
    line naming the stale ones (paths from `root`) and the script to run, else 0."""
    stale = []
    for path, text in files.items():
        if check:
            if not path.is_file() or path.read_text(encoding="utf-8") != text:
                stale.append(str(path.relative_to(root)))
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        print(f"wrote {path.relative_to(root)}")
    if stale:
        print(f"stale generated files (run {script}): {stale}", file=sys.stderr)
        return 1
    return 0


def update_or_check(path: Path, update: Callable[[str], str], check: bool, root: Path, script: str) -> int:
    """A file holding generated blocks (the README's table, the docs' schema tables): `update` maps its text
    to the current one (ValueError: a marker is missing, exit 2 with one line), then as write_or_check."""
    try:
        text = update(path.read_text(encoding="utf-8"))
    except ValueError as exc:
        print(f"{script}: {exc}", file=sys.stderr)
        return 2
    return write_or_check({path: text}, check, root, script)
