"""Noise seeds derived from a run's seed: one rule, shared by the fleet file reader and the fleet simulator."""

from __future__ import annotations

import hashlib

from auv_common import topics

SEED_MODULUS = 2**32  # numpy's SeedSequence takes any int; 32 bits keep the seeds readable in a bag's metadata


def vehicle_seed(seed: int, namespace: str) -> int:
    """The noise seed of one vehicle of a fleet, derived deterministically from (seed, namespace).

    Distinct namespaces get independent streams; the same (seed, namespace) always the same seed.
    """
    digest = hashlib.sha256(f"{int(seed)}/{topics.check_namespace(namespace)}".encode()).digest()
    return int.from_bytes(digest[:8], "big") % SEED_MODULUS
