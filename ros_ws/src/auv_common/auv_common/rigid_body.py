"""The rigid-body mass matrix, shared by every vehicle model (Fossen 2011 eq. 3.44)."""

from __future__ import annotations

import numpy as np

from auv_common.rotations import skew


def rigid_body_mass_matrix(
    mass: float, inertia: np.ndarray, r_g: np.ndarray, inertia_about_origin: bool = False
) -> np.ndarray:
    """M_RB about the body origin: [[m I, -m S(r_g)], [m S(r_g), I_o]].

    inertia is about the CG (moved to the origin by the parallel-axis rule, I_o = I_g - m S(r_g)^2),
    or already about the origin when inertia_about_origin is set (as the SDV listing gives it).
    """
    S = skew(r_g)
    M = np.zeros((6, 6))
    M[:3, :3] = mass * np.eye(3)
    M[:3, 3:] = -mass * S
    M[3:, :3] = mass * S
    inertia = np.asarray(inertia, dtype=float)
    M[3:, 3:] = inertia if inertia_about_origin else inertia - mass * S @ S
    return M


def is_positive_definite(matrix: np.ndarray) -> bool:
    """True when the (symmetric) matrix has a Cholesky factor."""
    try:
        np.linalg.cholesky(matrix)
    except np.linalg.LinAlgError:
        return False
    return True
