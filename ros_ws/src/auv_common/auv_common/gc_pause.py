"""No cyclic garbage collection while a burst of long-lived acyclic objects is made (a bag decoded, figures
drawn): each allocation burst would trigger collections that traverse the whole heap again, a fifth of a
report's time. Reference counting still frees everything; cycles wait for the next collection."""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterator


@contextlib.contextmanager
def gc_paused() -> Iterator[None]:
    """Cyclic collection off for the block (restored to what it was)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
