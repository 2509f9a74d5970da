"""Vehicle description: the iBubble file is the thesis's vehicle, and bad files fail loudly."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_common.actuators import actuated_dofs, allocation_matrix, max_pure_wrench
from auv_common.config import ConfigError
from auv_common.vehicle import VEHICLE_DIR, VehicleParams, load_vehicle, vehicle_file

pytestmark = pytest.mark.unit

IBUBBLE = VEHICLE_DIR / "ibubble.yaml"

# Thesis constants (eq. 2.15/2.16), independent of the YAML file.
ALPHA = math.radians(30.0)
LA, LB, LC, LX, LY = 0.150, 0.259, 0.300, 0.450, 0.350


@pytest.fixture(scope="module")
def ibubble() -> VehicleParams:
    return load_vehicle("ibubble")


def test_ibubble_file_loads_with_thesis_facts(ibubble: VehicleParams) -> None:
    assert ibubble.name == "ibubble" and ibubble.model == "fossen"
    assert ibubble.mass == 24.0
    # cuboid inertia m/12 (b²+h², l²+h², b²+l²) of Table 2.1's 0.8 x 0.6 x 0.4 m
    l, b, h = ibubble.length, ibubble.width, ibubble.height
    expected = 24.0 / 12.0 * np.array([b * b + h * h, l * l + h * h, b * b + l * l])
    np.testing.assert_allclose(np.diag(ibubble.inertia), expected, rtol=1e-12)
    assert len(ibubble.thrusters) == 7
    assert [t.name for t in ibubble.thrusters] == [f"T{i}" for i in range(1, 8)]
    for t in ibubble.thrusters:
        assert t.dc_gain == pytest.approx(75.55 / 77.34, rel=1e-12)
        assert t.min_thrust < 0.0 < t.max_thrust


def test_ibubble_is_trimmed_half_a_newton_buoyant(ibubble: VehicleParams) -> None:
    assert ibubble.weight == pytest.approx(24.0 * 9.81, rel=1e-12)
    assert ibubble.buoyancy - ibubble.weight == pytest.approx(0.5, abs=1e-9)
    assert ibubble.r_b[2] < ibubble.r_g[2]  # CB above CG (z down): passively stable


def test_mass_matrix_is_symmetric_positive_definite(ibubble: VehicleParams) -> None:
    M = ibubble.mass_matrix
    np.testing.assert_allclose(M, M.T, atol=0.0)
    assert np.min(np.linalg.eigvalsh(M)) > 0.0
    np.testing.assert_allclose(M - ibubble.rigid_body_mass_matrix, ibubble.added_mass, atol=1e-15)


@settings(max_examples=50, deadline=None)
@given(
    r_g=st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3),
    nu=st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6),
)
def test_rigid_body_mass_matrix_gives_the_kinetic_energy_about_the_cg(
    ibubble: VehicleParams, r_g: list[float], nu: list[float]
) -> None:
    """½ νᵀ M_RB ν = ½ m |v_G|² + ½ ωᵀ I_G ω, v_G = v + ω × r_g (parallel-axis and coupling blocks)."""
    params = dataclasses.replace(ibubble, r_g=np.array(r_g))
    nu_a = np.array(nu)
    v, w = nu_a[:3], nu_a[3:]
    v_g = v + np.cross(w, params.r_g)
    expected = 0.5 * params.mass * v_g @ v_g + 0.5 * w @ params.inertia @ w
    assert 0.5 * nu_a @ params.rigid_body_mass_matrix @ nu_a == pytest.approx(expected, rel=1e-10, abs=1e-12)


def test_allocation_matrix_reproduces_thesis_eq_2_16(ibubble: VehicleParams) -> None:
    c, s = math.cos(ALPHA), math.sin(ALPHA)
    C = LX * s + LY * c
    assert abs(C - 0.52811) < 1e-5  # the value printed in the notes
    expected = np.array(
        [
            [c, c, c, c, 0, 0, 0],
            [-s, s, -s, s, 0, 0, 0],
            [0, 0, 0, 0, 1, 1, 1],
            [0, 0, 0, 0, LB, -LB, 0],
            [0, 0, 0, 0, -LA, -LA, LC],
            [-C, C, C, -C, 0, 0, 0],
        ]
    )
    np.testing.assert_allclose(allocation_matrix(ibubble.thrusters), expected, rtol=0.0, atol=1e-12)


def test_all_six_dofs_are_actuated(ibubble: VehicleParams) -> None:
    B = allocation_matrix(ibubble.thrusters)
    assert np.linalg.matrix_rank(B) == 6
    assert actuated_dofs(B) == [True] * 6


def test_horizontal_thrusters_alone_leave_heave_roll_pitch_unactuated(ibubble: VehicleParams) -> None:
    B = allocation_matrix(ibubble.thrusters[:4])
    assert actuated_dofs(B) == [True, True, False, False, False, True]


def test_max_pure_wrench_sway_is_limited_by_reverse_thrust(ibubble: VehicleParams) -> None:
    B = allocation_matrix(ibubble.thrusters)
    lower = [t.min_thrust for t in ibubble.thrusters]
    upper = [t.max_thrust for t in ibubble.thrusters]
    s, thrust = max_pure_wrench(B, lower, upper, [0, 1, 0, 0, 0, 0])
    assert s == pytest.approx(4.0 * math.sin(ALPHA) * 28.4, rel=1e-9)
    np.testing.assert_allclose(B @ thrust, [0, s, 0, 0, 0, 0], atol=1e-9)
    s_surge, _ = max_pure_wrench(B, lower, upper, [1, 0, 0, 0, 0, 0])
    assert s_surge == pytest.approx(4.0 * math.cos(ALPHA) * 36.3, rel=1e-9)


def test_vehicle_file_resolves_names_and_paths(tmp_path: Path) -> None:
    assert vehicle_file("ibubble") == IBUBBLE
    assert IBUBBLE.parent == Path(__file__).resolve().parents[1] / "ros_ws/src/auv_common/config/vehicles"
    copy = tmp_path / "other.yaml"
    copy.write_text(IBUBBLE.read_text())
    assert vehicle_file(copy) == copy
    assert load_vehicle(copy).mass == 24.0
    with pytest.raises(ConfigError, match="no_such_vehicle"):
        vehicle_file("no_such_vehicle")


def test_sensors_pass_through_and_optional_sections_default(ibubble: VehicleParams, tmp_path: Path) -> None:
    assert ibubble.sensors["dvl"] == {"rate": 5.0, "noise": 0.003}
    assert ibubble.sensors["gps"]["max_depth"] == 0.15
    assert set(ibubble.sensors) == {"imu", "dvl", "dvl_water", "pressure", "usbl", "gps"}
    assert ibubble.geodetic_origin == (48.3904, -4.4861)
    text = _cut(IBUBBLE.read_text(), r"\nsensors:\n(  .*\n)+")
    text = _cut(text, r"\ngeodetic_origin: .*\n")
    path = tmp_path / "bare.yaml"
    path.write_text(text)
    bare = load_vehicle(path)
    assert bare.sensors == {}
    assert bare.geodetic_origin == (48.3904, -4.4861)


def test_a_thruster_entry_overrides_the_defaults(tmp_path: Path) -> None:
    text = _sub(IBUBBLE.read_text(), r"\{name: T7, ", "{name: T7, max_thrust: 10.0, ")
    path = tmp_path / "override.yaml"
    path.write_text(text)
    t = load_vehicle(path).thrusters
    assert t[6].max_thrust == 10.0 and t[5].max_thrust == 36.3


def test_inertia_as_full_matrix_equals_diagonal_form(tmp_path: Path) -> None:
    text = _sub(IBUBBLE.read_text(), r"inertia: \[1.04, 1.60, 2.00\]",
                "inertia: [[1.04, 0, 0], [0, 1.60, 0], [0, 0, 2.00]]")
    path = tmp_path / "full.yaml"
    path.write_text(text)
    np.testing.assert_array_equal(load_vehicle(path).inertia, np.diag([1.04, 1.60, 2.00]))


# (name, regex on the original file, replacement, dotted field the error must name)
BAD_FILES = [
    ("missing_mass", r"  mass: 24.0 .*\n", "", "rigid_body.mass"),
    ("negative_mass", r"mass: 24.0", "mass: -3", "rigid_body.mass"),
    ("nan_mass", r"mass: 24.0", "mass: .nan", "rigid_body.mass"),
    ("text_mass", r"mass: 24.0", "mass: heavy", "rigid_body.mass"),
    ("subnormal_mass", r"mass: 24.0", "mass: 1.0e-300", "rigid_body.mass"),  # was accepted
    ("milligram_mass", r"mass: 24.0", "mass: 1.0e-4", "rigid_body.mass"),  # below 1 g
    ("huge_integer_mass", r"mass: 24.0", "mass: " + "9" * 5000, "rigid_body.mass"),  # was ValueError
    ("no_thrusters", r"thrusters:\n(?:  - .*\n)+", "thrusters: []\n", "thrusters"),  # no actuator
    ("tiny_inertia", r"inertia: \[1.04, 1.60, 2.00\]", "inertia: [1.0e-12, 1.0e-12, 1.0e-12]", "rigid_body.inertia"),
    ("needle_inertia", r"inertia: \[1.04, 1.60, 2.00\]", "inertia: [1.0e-8, 1.0, 1.0]", "rigid_body.inertia"),
    ("indefinite_inertia", r"inertia: \[1.04, 1.60, 2.00\]", "inertia: [1.04, -1.60, 2.00]", "rigid_body.inertia"),
    ("indefinite_full_inertia", r"inertia: \[1.04, 1.60, 2.00\]", "inertia: [[1, 2, 0], [2, 1, 0], [0, 0, 1]]",
     "rigid_body.inertia"),
    ("asymmetric_inertia", r"inertia: \[1.04, 1.60, 2.00\]", "inertia: [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]",
     "rigid_body.inertia"),
    ("impossible_inertia", r"inertia: \[1.04, 1.60, 2.00\]", "inertia: [0.1, 0.1, 2.0]", "rigid_body.inertia"),
    ("unknown_model", r"model: fossen", "model: navier_stokes", "model"),
    ("zero_direction", r"(name: T3, position: \[-0.45, -0.35, 0.0\], direction: )\[[^\]]*\]", r"\1[0, 0, 0]",
     "thrusters[2].direction"),
    ("improper_motor", r"motor: \{num: \[0.618, 75.55\]", "motor: {num: [1.0, 0.618, 75.55]",
     "thruster_defaults.motor.num"),
    ("motor_den_leading_zero", r"den: \[1.0, 77.34\]", "den: [0.0, 77.34]", "thruster_defaults.motor.den"),
    ("unstable_motor", r"den: \[1.0, 77.34\]", "den: [1.0, -77.34]", "thruster_defaults.motor.den"),
    ("improper_motor_override", r"\{name: T5, ", "{name: T5, motor: {num: [1, 2, 3], den: [1, 4]}, ",
     "thrusters[4].motor.num"),
    ("negative_damping", r"quadratic_damping: \[175.28, 591.25", "quadratic_damping: [175.28, -591.25",
     "hydrodynamics.quadratic_damping[1]"),
    ("fossen_sign_added_mass", r"added_mass: \[12.0,", "added_mass: [-12.0,", "hydrodynamics.added_mass"),
    ("duplicate_thruster", r"name: T2,", "name: T1,", "thrusters[1].name"),
    ("zero_volume", r"volume: 0.0234\d*", "volume: 0", "hydrostatics.volume"),
    ("negative_rho", r"rho: 1025.0", "rho: -1025.0", "hydrostatics.rho"),
    ("positive_reverse_limit", r"min_thrust: -28.4", "min_thrust: 28.4", "thruster_defaults.min_thrust"),
    ("missing_limit", r"  max_thrust: 36.3 .*\n", "", "thrusters[0].max_thrust"),
    ("typo_key", r"quadratic_damping:", "quadratic_dampng:", "hydrodynamics.quadratic_dampng"),
    ("short_vector", r"r_b: \[0.0, 0.0, -0.02\]", "r_b: [0.0, -0.02]", "hydrostatics.r_b"),
]


@pytest.mark.parametrize(("label", "pattern", "replacement", "field"), BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_file_raises_config_error_naming_file_and_field(
    tmp_path: Path, label: str, pattern: str, replacement: str, field: str
) -> None:
    path = tmp_path / f"bad_{label}.yaml"
    path.write_text(_sub(IBUBBLE.read_text(), pattern, replacement))
    with pytest.raises(ConfigError) as info:
        load_vehicle(path)
    assert info.value.field == field
    assert path.name in str(info.value)
    assert f"'{field}'" in str(info.value)


def _sub(text: str, pattern: str, replacement: str) -> str:
    """Exactly one substitution, so a test cannot silently stop testing when the file changes."""
    new, count = re.subn(pattern, replacement, text, count=1)
    assert count == 1, f"pattern {pattern!r} not found in ibubble.yaml"
    return new


def _cut(text: str, pattern: str) -> str:
    return _sub(text, pattern, "\n")
