"""The registry of thrust allocators: the thruster node's `allocator` parameter -> the allocator's factory.

An allocator satisfies `Allocator`: per-thruster thrust for a body wrench within the thrusters' limits,
the DOFs its columns cannot push and how often it fell back to a slow path (a speed statistic, 0 for
allocators without one). A factory takes (B, f_min, f_max, settings): the allocation matrix and the
limits of the thrusters it allocates over (the working ones only when some failed), and the node's
allocation parameters. Adding one is one file plus one registry line here (docs/swappable-parts.md);
the parameter spec's `choices` are this registry's names.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from auv_common.registry import Registry
from auv_control.allocation import ConstrainedAllocator, PseudoInverseAllocator, ReducedAllocator

N_DOF = 6


class Allocator(Protocol):
    """Body wrench τ (FRD [X, Y, Z, K, M, N]) -> per-thruster thrust f (N), τ ≈ B f within the limits."""

    fallbacks: int  # demands handed to a slower fallback path so far (0 when there is none)

    @property
    def unactuated(self) -> list[int]:
        """DOF indices the allocator's thrusters cannot push at all."""
        ...

    def thrust(self, tau: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class AllocationSettings:
    """The node's allocation parameters a factory may use (`dof_weights`, `priority_first`)."""

    dof_weights: tuple[float, ...] = (1.0,) * N_DOF
    priority_first: tuple[int, ...] = (2, 3, 4, 5)

    def priorities(self) -> list[list[int]]:
        """The priority groups: `priority_first`, then every other DOF."""
        first = [int(i) for i in self.priority_first]
        return [first, [i for i in range(N_DOF) if i not in first]]


AllocatorFactory = Callable[[np.ndarray, np.ndarray, np.ndarray, AllocationSettings], Allocator]


def _constrained(B: np.ndarray, f_min: np.ndarray, f_max: np.ndarray, settings: AllocationSettings) -> Allocator:
    return ConstrainedAllocator(B, f_min, f_max, dof_weights=np.array(settings.dof_weights, dtype=float),
                                priorities=settings.priorities())


ALLOCATORS: Registry[AllocatorFactory] = Registry("allocator", {
    "pseudo_inverse": lambda B, f_min, f_max, settings: PseudoInverseAllocator(B, f_min, f_max),
    "constrained": _constrained,
})


def make_allocator(name: str, B: np.ndarray, f_min: np.ndarray, f_max: np.ndarray,
                   settings: AllocationSettings | None = None, failed: Sequence[int] = ()) -> Allocator:
    """The allocator registered as `name` over all thrusters, or over the working ones when some `failed`
    (thruster indices; ReducedAllocator commands them 0 N). UnknownName lists the registered ones."""
    factory = ALLOCATORS.get_factory(name)
    settings = AllocationSettings() if settings is None else settings
    if not failed:
        return factory(B, f_min, f_max, settings)
    return ReducedAllocator(lambda b, lo, hi: factory(b, lo, hi, settings), B, f_min, f_max, list(failed))
