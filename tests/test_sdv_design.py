"""Start-up gain design of the SDV laws against the thesis's printed gains (Chism 1990 notes §3.2, §3.3, §8 V17/V18).

Two checks each: from the thesis's own printed design coefficients (a11 … b2 of the listing) the
design must give the published digits (±half a unit in the last printed place); from the vehicle
file (which rebuilds a11 … b2 to 4–5 significant figures, notes §1.9) the same within 1e-4 relative.
"""

from __future__ import annotations

import numpy as np
import pytest

from auv_common.nps_auv2_params import FT
from auv_common.vehicle import load_vehicle
from auv_control.laws import make_control_law
from auv_control.laws.sliding_mode_design import DesignModel, design_gains, design_model

pytestmark = pytest.mark.unit

LISTING = DesignModel(a11=-0.04538, a12=-0.35119, a21=-0.002795, a22=-0.09568, b1=0.011432, b2=-0.004273)
V17 = {"poles": [-0.35, -0.36, -0.37], "k": [0.9556, -0.1085, 1.2286, 0.0], "s": [2.9805, 0.2199, 3.4445, 0.0700]}
V18 = {"poles": [-0.35, -0.36, -0.37, -0.05], "k": [1.2948, -0.0834, 1.6206, 0.0080, 0.0],
       "s": [3.3118, 0.2635, 3.5612, 0.0948, 0.0035]}


@pytest.fixture(scope="module")
def sdv():
    return load_vehicle("sdv")


def test_design_model_rebuilds_the_listing_coefficients(sdv) -> None:
    model = design_model(sdv)
    for name in ("a11", "a12", "a21", "a22", "b1", "b2"):
        assert getattr(model, name) == pytest.approx(getattr(LISTING, name), rel=2e-4), name


@pytest.mark.parametrize("case", [V17, V18], ids=["V17", "V18"])
def test_printed_gains_from_the_printed_model(case) -> None:
    gains = design_gains(LISTING, 6.0, case["poles"])
    np.testing.assert_allclose(gains.k, case["k"], rtol=0, atol=5e-5)
    np.testing.assert_allclose(gains.s, case["s"], rtol=0, atol=5e-5)
    # The normalisation the thesis used: sᵀb = −‖b‖ (notes §7 item 3); the zero pole is kept.
    assert gains.s @ gains.b == pytest.approx(-np.linalg.norm(gains.b), rel=1e-12)
    A, b = LISTING.matrices(6.0, integral=len(case["poles"]) == 4)
    closed = A + np.outer(b, gains.k)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(closed).real), np.sort([0.0, *case["poles"]]), atol=1e-9)
    np.testing.assert_allclose(gains.s @ closed, 0.0, atol=1e-12)


@pytest.mark.parametrize("case", [V17, V18], ids=["V17", "V18"])
def test_printed_gains_from_the_vehicle_file(sdv, case) -> None:
    gains = design_gains(design_model(sdv), 6.0, case["poles"])
    np.testing.assert_allclose(gains.k, case["k"], rtol=1e-4, atol=5e-5)
    np.testing.assert_allclose(gains.s, case["s"], rtol=1e-4, atol=5e-5)


def test_the_law_designs_at_its_speed_parameter(sdv) -> None:
    """The registered law computes its gains at start-up from the file and design.speed (m/s)."""
    law = make_control_law("sdv_integral", {"design.speed": 6.0 * FT}, sdv)
    np.testing.assert_allclose(law.steering.gains.k, V18["k"], rtol=1e-4, atol=5e-5)
    slower = make_control_law("sdv_plain", {"design.speed": 3.0 * FT}, sdv)
    assert slower.steering.gains.speed == pytest.approx(3.0)
    assert not np.allclose(slower.steering.gains.k, V17["k"], atol=1e-3)  # gains follow the speed


def test_bad_designs_are_named_errors(sdv) -> None:
    model = design_model(sdv)
    with pytest.raises(ValueError, match="singular"):
        design_gains(model, 0.0, V17["poles"])
    with pytest.raises(ValueError, match="must be finite and < 0"):
        design_gains(model, 6.0, [-0.35, 0.1, -0.37])
    rudderless = DesignModel(model.a11, model.a12, model.a21, model.a22, 0.0, 0.0)
    with pytest.raises(ValueError, match="cannot be placed"):
        design_gains(rudderless, 6.0, V17["poles"])
    with pytest.raises(ValueError, match="need 3 poles"):
        design_gains(model, 6.0, [-0.3, -0.4])
    with pytest.raises(ValueError, match="design.pole2"):
        make_control_law("sdv_dec", {"design.pole2": 0.5}, sdv)
    with pytest.raises(ValueError, match="design.speed"):
        make_control_law("sdv_dec", {"design.speed": 0.0}, sdv)


def test_laws_refuse_the_wrong_kind_of_vehicle(sdv) -> None:
    with pytest.raises(ValueError, match="fin-and-propeller"):
        make_control_law("sdv_dec", {}, load_vehicle("ibubble"))
    with pytest.raises(ValueError, match="fin-and-propeller"):
        make_control_law("sdv_plain", {}, None)
    with pytest.raises(ValueError, match="needs a thruster vehicle"):
        make_control_law("pid", {}, sdv)
