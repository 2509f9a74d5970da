"""Payload variation 1 + k|sin ωt| (Roy et al. 2013) and coefficient mismatch (Xu et al. 2020) on the plant."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_common.rotations import quaternion_from_euler
from auv_common.vehicle import VehicleParams, load_vehicle
from auv_dynamics.fossen import FossenModel
from auv_dynamics.plant_variation import ModelMismatch, ParameterVariation, apply_mismatch, scale_mass

pytestmark = pytest.mark.unit


@pytest.fixture(scope="module")
def ibubble() -> VehicleParams:
    # an offset CG makes M_RB coupled and the restoring arm non-trivial: the hard case for scaling
    return dataclasses.replace(load_vehicle("ibubble"), r_g=np.array([0.02, -0.01, 0.03]))


STATE = np.concatenate([[1.0, 2.0, 3.0], quaternion_from_euler(0.2, -0.1, 0.7), [0.4, -0.1, 0.05, 0.1, -0.05, 0.2]])
TAU = np.array([10.0, -4.0, 3.0, 1.0, -2.0, 0.5])


@pytest.mark.parametrize(
    ("t", "shape"),
    [(0.0, 0.0), (math.pi / 0.4, 1.0), (math.pi / 0.2, 0.0), (3.0 * math.pi / 0.4, 1.0), (1.0, abs(math.sin(0.2)))],
)
def test_factors_at_known_times(t: float, shape: float) -> None:
    """ω = 0.2 rad/s: |sin| peaks at t = π/(2ω) = 7.85 s and returns to 0 at π/ω = 15.7 s."""
    variation = ParameterVariation(mass_gain=0.3, inertia_gain=0.2, added_mass_gain=0.1, omega=0.2)
    m, i, a = variation.scales(t)
    assert m == pytest.approx(1.0 + 0.3 * shape, abs=1e-12)
    assert i == pytest.approx(1.0 + 0.2 * shape, abs=1e-12)
    assert a == pytest.approx(1.0 + 0.1 * shape, abs=1e-12)


def test_varied_model_has_the_scaled_mass_matrix_and_the_same_trim(ibubble) -> None:
    variation = ParameterVariation(mass_gain=0.5, inertia_gain=0.25, added_mass_gain=1.0, omega=0.2)
    base = FossenModel(ibubble)
    t = math.pi / 0.4  # factors 1.5, 1.25, 2
    model = variation.apply(base, t)
    p = ibubble
    assert model.M[0, 0] == pytest.approx(1.5 * p.mass + 2.0 * p.added_mass[0, 0])
    assert model.M[5, 5] == pytest.approx(1.25 * p.inertia[2, 2] + 1.5 * p.mass * (0.02**2 + 0.01**2)
                                          + 2.0 * p.added_mass[5, 5])
    np.testing.assert_allclose(model.M_inv @ model.M, np.eye(6), atol=1e-12)
    # a neutral payload: at rest, level, the restoring wrench is the nominal one
    level = np.concatenate([np.zeros(3), [1.0, 0, 0, 0], np.zeros(6)])
    np.testing.assert_allclose(model.M @ model.acceleration(level, np.zeros(6)),
                               base.M @ base.acceleration(level, np.zeros(6)), atol=1e-12)
    # the model is a copy: the nominal one is untouched
    np.testing.assert_array_equal(base.M, p.mass_matrix)


def test_params_at_is_the_same_plant_as_the_scaled_model(ibubble) -> None:
    """FossenModel(params_at(t)) and base.with_mass_scale(scales(t)) give the same ẋ (payload trimmed neutral)."""
    variation = ParameterVariation(mass_gain=0.4, inertia_gain=0.3, added_mass_gain=0.2, omega=0.7, phase=0.3)
    base = FossenModel(ibubble)
    for t in (0.0, 1.3, 4.0):
        params = variation.params_at(ibubble, t)
        assert params.weight - params.buoyancy == pytest.approx(ibubble.weight - ibubble.buoyancy, abs=1e-9)
        np.testing.assert_allclose(params.weight * params.r_g - params.buoyancy * params.r_b,
                                   ibubble.weight * ibubble.r_g - ibubble.buoyancy * ibubble.r_b, atol=1e-9)
        np.testing.assert_allclose(FossenModel(params).derivative(STATE, TAU, [0.1, 0.2, 0.0]),
                                   variation.apply(base, t).derivative(STATE, TAU, [0.1, 0.2, 0.0]),
                                   rtol=1e-10, atol=1e-12)


def test_heavier_payload_accelerates_less() -> None:
    """Surge from rest: u̇ = F/(m·f + M_A,u): the payload adds to the rigid-body mass only."""
    p = load_vehicle("ibubble")
    base = FossenModel(p)
    x = np.concatenate([np.zeros(3), [1.0, 0, 0, 0], np.zeros(6)])
    tau = np.array([10.0, 0, -0.5, 0, 0, 0])  # cancel the 0.5 N buoyancy
    heavy = base.with_mass_scale(mass=1.2)
    assert heavy.acceleration(x, tau)[0] == pytest.approx(10.0 / (1.2 * p.mass + p.added_mass[0, 0]))
    assert base.acceleration(x, tau)[0] == pytest.approx(10.0 / (p.mass + p.added_mass[0, 0]))


def test_locked_dofs_survive_mass_scaling() -> None:
    jhurov = FossenModel(load_vehicle("jhurov")).with_mass_scale(1.3, 1.3, 1.3)
    nu_dot = jhurov.acceleration(STATE, TAU)
    assert nu_dot[3] == 0.0 and nu_dot[4] == 0.0


@pytest.mark.parametrize("factor", [0.8, 1.25])
def test_mismatch_scales_each_named_coefficient(ibubble, factor: float) -> None:
    plant = apply_mismatch(ibubble, factor)
    np.testing.assert_allclose(plant.added_mass, factor * ibubble.added_mass, rtol=1e-15)
    np.testing.assert_allclose(plant.linear_damping, factor * ibubble.linear_damping, rtol=1e-15)
    np.testing.assert_allclose(plant.quadratic_damping, factor * ibubble.quadratic_damping, rtol=1e-15)
    assert plant.mass == ibubble.mass and plant.volume == ibubble.volume
    np.testing.assert_array_equal(plant.inertia, ibubble.inertia)
    assert ibubble.linear_damping[0] == 5.0  # the file's params are untouched


def test_xu2020_every_coefficient_twenty_percent_off(ibubble) -> None:
    """Nominal = 0.8 × real (Xu et al. 2020): the plant behind a file is file / 0.8 in every mass and damping term."""
    plant = ModelMismatch(1.0 / 0.8, ("mass", "inertia", "added_mass", "linear_damping", "quadratic_damping")).apply(
        ibubble)
    nominal = FossenModel(ibubble)
    real = FossenModel(plant)
    np.testing.assert_allclose(0.8 * real.M, nominal.M, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(0.8 * plant.quadratic_damping, ibubble.quadratic_damping, rtol=1e-15)
    assert plant.weight - plant.buoyancy == pytest.approx(ibubble.weight - ibubble.buoyancy, abs=1e-9)


def test_mass_scale_identity_and_bad_inputs(ibubble) -> None:
    same = scale_mass(ibubble)
    assert same.volume == ibubble.volume
    np.testing.assert_array_equal(same.r_b, ibubble.r_b)
    with pytest.raises(ValueError, match="fields"):
        apply_mismatch(ibubble, 1.2, ("added_mass", "drag"))
    with pytest.raises(ValueError, match="factor"):
        ModelMismatch(-1.0)
    with pytest.raises(ValueError, match="mass"):
        FossenModel(ibubble).with_mass_scale(mass=0.0)
    with pytest.raises(ValueError, match="mass_gain"):
        ParameterVariation(mass_gain=-1.5)
