"""F2–F4: Chism's steady states in a 2 ft/s cross current, on the linear model and on the 6-DOF SDV.

Geometry of Ch. III–V (notes §4.1): start at the origin heading north (ψ0 = 0), track at 45°
(the (20, 20) L way-point's leg, flown long enough to settle), current V_c = 2 ft/s toward east,
so v_c = 1.4142 ft/s across the track; u = 6 ft/s, φ = 0.5. Reference values: eq. 3.12–3.14
(plain), 4.4/4.7 (integral: y_s = 0.7765 L at k_n = 0.2), 5.3/5.4 (DEC below k_crit), all
evaluated with the gains the design computes, never typed in; the published k_crit = 0.2274 and
y_s = 0.7765 L are compared with them too.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sdv_closed_loop import DESIGN, FT, L, U, cross_track_ft, fixed_leg, linear_run, nonlinear_run

from auv_control.laws.sliding_mode_design import design_gains

pytestmark = pytest.mark.validation

VC = 2.0 * math.cos(math.pi / 4)  # ft/s across the 45° track: 1.4142
A_S = math.asin(VC / U)
COURSE = math.pi / 4
CURRENT = (0.0, 2.0 * FT, 0.0)  # NED m/s: 2 ft/s toward east
PLAIN = design_gains(DESIGN, U, [-0.35, -0.36, -0.37])
INTEGRAL = design_gains(DESIGN, U, [-0.35, -0.36, -0.37, -0.05])
_RUNS: dict = {}


def nonlinear(law: str, **params):
    key = (law, tuple(sorted(params.items())))
    if key not in _RUNS:
        run = nonlinear_run(law, params, fixed_leg(COURSE), 400.0, current_ned=CURRENT)
        _RUNS[key] = (run, cross_track_ft(run.position, COURSE))
    return _RUNS[key]


def drift_rate(y: np.ndarray, dt: float, window: float = 100.0) -> tuple[float, float]:
    """ẏ over the last two windows (ft/s): equal for a linear drift."""
    n = round(window / dt)
    return (y[-1] - y[-1 - n]) / window, (y[-1 - n] - y[-1 - 2 * n]) / window


def eq_3_12(k_n: float, phi: float = 0.5) -> float:
    k1, s1, s4 = PLAIN.k[0], PLAIN.s[0], PLAIN.s[3]
    return (s1 + phi * k1 / k_n) * A_S / s4


def test_critical_gains_match_the_thesis() -> None:
    assert PLAIN.k[0] * A_S == pytest.approx(0.2274, abs=5e-4)      # eq. 3.14
    assert INTEGRAL.k[0] * A_S == pytest.approx(0.3081, abs=5e-4)   # eq. 4.4


@pytest.mark.parametrize("k_n", [0.25, 2.0, 1000.0])
def test_f2_plain_law_above_k_crit_settles_at_eq_3_12(k_n: float) -> None:
    run = linear_run("plain", k_n, vc=VC, duration=500.0)
    predicted = eq_3_12(k_n)
    assert run.y[-1] == pytest.approx(predicted, rel=0.10)
    assert abs(run.y[-1] - run.y[-5001]) < 1e-3 * abs(predicted)  # settled
    print(f"F2 linear k_n={k_n:g}: y_s = {run.y[-1] / L:.4f} L, eq. 3.12 {predicted / L:.4f} L")


def test_f2_plain_law_below_k_crit_drifts_off_linearly() -> None:
    expected = VC - U * math.sin(0.2 / PLAIN.k[0])  # eq. 5.4 (ψ_s = −k_n/k1)
    for y, dt, plant in ((linear_run("plain", 0.2, vc=VC).y, 0.01, "linear"),
                         (nonlinear("sdv_plain", **{"steering.k_n": 0.2})[1], 0.1, "6-DOF")):
        late, earlier = drift_rate(y, dt)
        assert late == pytest.approx(earlier, rel=0.02)  # linear, not settling
        assert late == pytest.approx(expected, rel=0.05)
        print(f"F2 {plant} k_n=0.2: drift {late:.4f} ft/s (eq. 5.4: {expected:.4f})")


def test_f2_plain_law_on_the_6dof_sdv_matches_the_linear_offset() -> None:
    _, y = nonlinear("sdv_plain", **{"steering.k_n": 2.0})
    assert y[-1] == pytest.approx(eq_3_12(2.0), rel=0.05)
    print(f"F2 6-DOF k_n=2: y_s = {y[-1] / L:.4f} L (eq. 3.12 {eq_3_12(2.0) / L:.4f} L)")


def test_f3_integral_law_low_gain_settles_at_the_published_offset() -> None:
    run = linear_run("integral", 0.2, vc=VC, duration=600.0)
    predicted = (INTEGRAL.k[0] * A_S - 0.2) / INTEGRAL.k[3]  # eq. 4.7
    assert run.y[-1] / L == pytest.approx(0.7765, rel=0.05)
    assert run.y[-1] == pytest.approx(predicted, rel=0.01)
    _, y = nonlinear("sdv_integral", **{"steering.k_n": 0.2})
    assert y[-1] / L == pytest.approx(0.7765, rel=0.05)
    print(f"F3 integral k_n=0.2: linear {run.y[-1] / L:.4f} L, 6-DOF {y[-1] / L:.4f} L (thesis 0.7765 L)")


@pytest.mark.parametrize(("law", "params"), [
    ("sdv_integral", {"steering.k_n": 2.0}),
    ("sdv_modified_integral", {"steering.k_n": 0.2, "steering.xi": 0.1}),
    ("sdv_compensation", {"steering.k_n": 2.0, "current.east": 2.0 * FT}),
    ("sdv_dec", {"steering.k_n": 2.0}),
])
def test_f3_f4_laws_that_remove_the_offset(law: str, params: dict) -> None:
    run, y = nonlinear(law, **params)
    assert abs(y[-1]) < 0.005 * L
    assert np.max(np.abs(y[-500:])) < 0.01 * L  # stays there for the last 50 s
    if law == "sdv_dec":
        assert run.current_estimate[-1] / FT == pytest.approx(VC, rel=0.005)
    overshoot = max(0.0, float(np.max(y))) if y[np.argmax(np.abs(y))] < 0 else max(0.0, -float(np.min(y)))
    if law in ("sdv_compensation", "sdv_dec"):
        assert overshoot < 0.01 * L  # V8/V10: "no overshoot"
    else:
        assert overshoot > 0.1 * L   # V5: "y -> 0 with some overshoot"
    print(f"F3/F4 {law} {params}: |y| end {abs(y[-1]) / L:.2e} L, overshoot {overshoot / L:.3f} L, "
          f"v̂_c {run.current_estimate[-1] / FT:.4f} ft/s")


def test_f4_dec_low_gain_is_unstable_and_modified_dec_stabilises_it() -> None:
    _, y = nonlinear("sdv_dec", **{"steering.k_n": 0.2})
    late, earlier = drift_rate(y, 0.1)
    assert late == pytest.approx(VC - U * math.sin(0.2 / PLAIN.k[0]), rel=0.05)
    assert late == pytest.approx(earlier, rel=0.02)
    run, y_mod = nonlinear("sdv_modified_dec", **{"steering.k_n": 0.2, "steering.xi": 0.5})
    k1, s1, s4 = PLAIN.k[0], PLAIN.s[0], PLAIN.s[3]
    predicted = ((k1 + 0.5 * s1) * A_S - 0.2) / (0.5 * s4)  # saturated modified DEC (notes §5)
    assert abs(y_mod[-1] - y_mod[-1001]) < 0.01 * L  # bounded: settled
    assert y_mod[-1] == pytest.approx(predicted, rel=0.05)
    print(f"F4 DEC k_n=0.2 drift {late:.4f} ft/s; modified DEC ξ=0.5: y_s {y_mod[-1] / L:.4f} L "
          f"(predicted {predicted / L:.4f} L)")
