"""Compiled physics (numba) against the pure-Python reference: the same bits, not merely close.

Every comparison is of .tobytes(), so even a -0.0 for a 0.0 or one ulp anywhere fails. The random
cases cover every shipped vehicle with large and reversed attitudes, un-normalised quaternions (as
RK4 stages see them), velocity reversals and zeros (the |ν|ν kink), strong currents, actuators past
their limits and reversed, locked DOFs (JHUROV) and the absent-vs-zero current / τ_env branches.
"""

from __future__ import annotations

import copy
import dataclasses
import os
import pickle
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

numba = pytest.importorskip("numba")

from auv_common.nav_types import NavState  # noqa: E402
from auv_common.vehicle import load_vehicle, vehicle_file  # noqa: E402
from auv_dynamics import compiled_nps_auv2, physics_backend  # noqa: E402
from auv_dynamics.environment import (  # noqa: E402
    DisturbanceWrench,
    GaussMarkovCurrent,
    GaussMarkovCurrentConfig,
    GaussMarkovProcess,
    Signal,
    Sinusoid,
)
from auv_dynamics.faults import FaultSchedule, ThrusterFault  # noqa: E402
from auv_dynamics.integrator import step_vehicle  # noqa: E402
from auv_dynamics.models import make_vehicle_model  # noqa: E402
from auv_dynamics.nps_auv2 import NpsAuv2Model  # noqa: E402
from auv_dynamics.plant_variation import ParameterVariation  # noqa: E402
from auv_dynamics.simulator import Disturbances, SimClock, Simulator  # noqa: E402

pytestmark = pytest.mark.unit

REPO = Path(__file__).resolve().parent.parent
VEHICLES = sorted(p.stem for p in (REPO / "ros_ws/src/auv_common/config/vehicles").glob("*.yaml"))
CASES = 300


def test_every_shipped_vehicle_is_covered() -> None:
    assert VEHICLES == ["ibubble", "jhurov", "jhurov_alt_drag", "sdv"]


@pytest.fixture(scope="module", params=VEHICLES)
def pair(request):
    """(name, reference model, compiled model) of one shipped vehicle."""
    params = load_vehicle(vehicle_file(request.param))
    return request.param, make_vehicle_model(params, "python"), make_vehicle_model(params, "compiled")


def random_case(rng: np.random.Generator, i: int, n_actuators: int, sdv: bool) -> tuple:
    """(x, u, current or None, τ_env or None, dt): a state anywhere on (or near) the state space."""
    x = np.empty(13)
    x[:3] = rng.uniform(-500.0, 500.0, 3)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    x[3:7] = q * (1.0 + rng.uniform(-1e-2, 1e-2)) if i % 2 else q  # RK4 stages are off the unit sphere
    if i % 10 == 0:
        x[3:7] = [1.0, 0.0, 0.0, 0.0] if i % 20 else [0.0, 1.0, 0.0, 0.0]  # level, and upside down
    scale = [3.0, 1.5, 1.5, 2.0, 2.0, 2.0] if i % 3 else [0.2, 0.1, 0.1, 0.1, 0.1, 0.1]
    x[7:] = rng.normal(size=6) * scale
    if i % 7 == 0:
        x[7 + rng.integers(0, 6, 2)] = 0.0  # exact zeros: |ν| has its kink there
    if i % 11 == 0:
        x[7:] = -x[7:]  # going backwards
    if sdv:  # fins past ±0.4 rad and rpm past ±500 (clipped inside), reversed shaft, near-zero surge
        u = np.array([*rng.uniform(-0.7, 0.7, 3), rng.uniform(-800.0, 800.0)])
        if i % 5 == 0:
            x[7] = rng.choice([0.0, 1e-4, -0.05, 0.3])
    else:
        u = rng.uniform(-120.0, 120.0, n_actuators) * (rng.random(n_actuators) < 0.8)
        if i % 4 == 0:
            u = -u  # thrust reversal
    current = None if i % 5 == 1 else rng.normal(size=3) * (2.5 if i % 2 else 0.3)
    if i % 13 == 0:
        current = np.zeros(3)  # present but zero: a different branch from None
    tau_env = None if i % 3 == 2 else rng.normal(size=6) * 30.0
    dt = (0.01, 0.05, 0.002, 0.1)[i % 4]
    return x, u, current, tau_env, dt


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype == np.float64 and a.shape == b.shape and a.tobytes() == b.tobytes()


def test_paths_are_what_they_say(pair) -> None:
    _, reference, compiled = pair
    assert reference.physics == "python"
    assert compiled.physics == "compiled"


def test_random_states_give_identical_bits(pair) -> None:
    name, reference, compiled = pair
    rng = np.random.default_rng(20240917)
    n = len(reference.actuator_names)
    differing = []
    for i in range(CASES):
        x, u, current, tau_env, dt = random_case(rng, i, n, name == "sdv")
        for what in ("derivative", "acceleration"):
            expected = getattr(reference, what)(x, u, current, tau_env)
            if not _same(expected, getattr(compiled, what)(x, u, current, tau_env)):
                differing.append((i, what))
        expected = step_vehicle(reference, x, u, dt, current, tau_env)
        if not _same(expected, step_vehicle(compiled, x, u, dt, current, tau_env)):
            differing.append((i, "step"))
    assert differing == []


def test_inputs_as_lists_and_read_only_arrays(pair) -> None:
    """The public API takes sequences too; read-only arrays (ConstantCurrent keeps one) give the same bits."""
    name, reference, compiled = pair
    rng = np.random.default_rng(5)
    x, u, current, tau_env, dt = random_case(rng, 3, len(reference.actuator_names), name == "sdv")
    frozen = current.copy()
    frozen.flags.writeable = False
    for args in ((x.tolist(), u.tolist(), current.tolist(), tau_env.tolist()), (x, u, frozen, tau_env)):
        assert _same(reference.derivative(*args), compiled.derivative(*args))
        assert _same(step_vehicle(reference, args[0], args[1], dt, *args[2:]),
                     step_vehicle(compiled, args[0], args[1], dt, *args[2:]))


def test_locked_dofs_read_as_zero_in_both_paths() -> None:
    """JHUROV holds roll and pitch: a state carrying p, q != 0 must still give the same bits, and 0 for ṗ, q̇."""
    params = load_vehicle(vehicle_file("jhurov"))
    assert params.locked_dofs == (3, 4)
    reference, compiled = make_vehicle_model(params, "python"), make_vehicle_model(params, "compiled")
    x = np.array([0, 0, 3.0, 0.9, 0.1, -0.2, 0.3, 0.5, -0.2, 0.1, 0.7, -0.6, 0.4])
    u = np.linspace(-40.0, 40.0, len(reference.actuator_names))
    a_ref, a_cmp = reference.acceleration(x, u, [0.5, 0.2, 0.0]), compiled.acceleration(x, u, [0.5, 0.2, 0.0])
    assert _same(a_ref, a_cmp)
    assert a_cmp[3] == 0.0 and a_cmp[4] == 0.0 and a_cmp[5] != 0.0


def test_mass_scaled_copies_repack_the_kernel_constants(pair) -> None:
    """with_mass_scale (the payload variation, every physics step) must reach the compiled path's constants."""
    name, reference, compiled = pair
    if not hasattr(reference, "with_mass_scale"):
        pytest.skip(f"{name} has no mass scaling")
    rng = np.random.default_rng(9)
    x, u, current, tau_env, _ = random_case(rng, 3, len(reference.actuator_names), False)
    heavy_ref, heavy_cmp = reference.with_mass_scale(1.3, 1.2, 1.1), compiled.with_mass_scale(1.3, 1.2, 1.1)
    assert _same(heavy_ref.acceleration(x, u, current, tau_env), heavy_cmp.acceleration(x, u, current, tau_env))
    assert not _same(heavy_cmp.acceleration(x, u, current, tau_env), compiled.acceleration(x, u, current, tau_env))


def test_compiled_models_deep_copy_and_pickle(pair) -> None:
    """A compiled model holds numba dispatchers, not a module: it copies and pickles wherever the reference does
    (the NPS AUV II's parameters hold a mappingproxy, so neither of its models pickles)."""
    name, reference, compiled = pair
    x, u, current, tau_env, dt = random_case(np.random.default_rng(8), 3, len(reference.actuator_names), name == "sdv")
    checked = 0
    for clone_of in (copy.deepcopy, lambda model: pickle.loads(pickle.dumps(model))):
        try:
            clone_of(reference)
        except TypeError:
            continue
        clone = clone_of(compiled)
        assert clone.physics == "compiled"
        expected = step_vehicle(reference, x, u, dt, current, tau_env)
        assert _same(step_vehicle(clone, x, u, dt, current, tau_env), expected)
        checked += 1
    assert checked == (0 if name == "sdv" else 2)


def test_propeller_law_calls_the_same_pow_as_python() -> None:
    """(Re - Re0) ** 2 is libm's pow(x, 2.0), which is not always x*x: the kernel must not square."""
    model = NpsAuv2Model(load_vehicle(vehicle_file("sdv")), physics="compiled")
    p = model.params
    speeds = np.random.default_rng(2).uniform(-3.0, 3.0, 20000).tolist()
    unlike_square = 0
    for u_r in speeds:
        d = (u_r if abs(u_r) >= p.min_speed else p.min_speed) * p.length / p.viscosity - p.reynolds0
        unlike_square += d**2 != d * d
        assert model.propulsion(u_r, 420.0) == compiled_nps_auv2.propulsion(u_r, 420.0, model._constants), u_r
    assert unlike_square > 0  # the sample holds values where squaring would have differed


def test_switch_reads_the_environment_and_the_option_wins(monkeypatch: pytest.MonkeyPatch) -> None:
    params = load_vehicle(vehicle_file("ibubble"))
    monkeypatch.setenv(physics_backend.ENV_VAR, "python")
    assert make_vehicle_model(params).physics == "python"
    assert make_vehicle_model(params, "compiled").physics == "compiled"
    monkeypatch.setenv(physics_backend.ENV_VAR, "compiled")
    assert make_vehicle_model(params).physics == "compiled"
    monkeypatch.delenv(physics_backend.ENV_VAR)
    assert make_vehicle_model(params).physics == "compiled"  # auto, and numba imports here
    monkeypatch.setenv(physics_backend.ENV_VAR, "fortran")
    with pytest.raises(ValueError, match="AUV_PHYSICS"):
        make_vehicle_model(params)


def test_compiled_without_numba_is_an_error_and_auto_falls_back(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(physics_backend, "numba_importable", lambda: False)
    assert physics_backend.resolve_physics("auto") == "python"
    with pytest.raises(RuntimeError, match="numba"):
        physics_backend.resolve_physics("compiled")


def test_compiled_step_really_runs_the_kernel(monkeypatch: pytest.MonkeyPatch) -> None:
    """step_vehicle must take the kernel, not quietly the reference (which would pass every equality test)."""
    model = make_vehicle_model(load_vehicle(vehicle_file("ibubble")), "compiled")

    class CountingKernels:
        def __init__(self, kernels) -> None:
            self.kernels, self.steps = kernels, 0

        def step(self, *args):
            self.steps += 1
            return self.kernels.step(*args)

    counting = CountingKernels(model.fossen._kernels)
    monkeypatch.setattr(model.fossen, "_kernels", counting)
    x = np.array([0, 0, 1.0, 1, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.1])
    step_vehicle(model, x, np.ones(len(model.actuator_names)), 0.01)
    assert counting.steps == 1


def test_wrong_sizes_are_refused_before_the_kernel(pair) -> None:
    """The kernels do not bounds-check; the wrappers must."""
    _, _, compiled = pair
    x = np.array([0, 0, 1.0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    u = np.zeros(len(compiled.actuator_names))
    with pytest.raises(ValueError, match="current_ned"):
        compiled.derivative(x, u, [0.1, 0.2])
    with pytest.raises(ValueError, match="state"):
        step_vehicle(compiled, x[:12], u, 0.01)


def _simulate(name: str, physics: str, seconds: float = 60.0) -> tuple[np.ndarray, list]:
    """A Simulator run with sensors, a Gauss–Markov current, a disturbance wrench, payload variation
    and a thruster fault (Fossen vehicles), under an open-loop actuator schedule with reversals."""
    vehicle = load_vehicle(vehicle_file(name))
    thrusters = name != "sdv"
    current = GaussMarkovCurrent(GaussMarkovCurrentConfig(
        speed=GaussMarkovProcess(mean=0.8, time_constant=5.0, noise=0.2, minimum=0.0, maximum=2.0),
        direction=GaussMarkovProcess(mean=1.0, time_constant=8.0, noise=0.1),
        vertical=GaussMarkovProcess(mean=0.0, time_constant=3.0, noise=0.02), dt=0.1), 4)
    env = Disturbances(
        current=current,
        wrench=DisturbanceWrench("ned", force=(Signal(8.0, (Sinusoid(5.0, 0.1),)), Signal(-2.0), Signal()),
                                 torque=(Signal(), Signal(), Signal(0.0, (Sinusoid(1.5, 0.05),)))),
        parameter_variation=ParameterVariation(mass_gain=0.2, added_mass_gain=0.1) if thrusters else None,
        faults=FaultSchedule((ThrusterFault(vehicle.thrusters[0].name, "dead", 30.0),)) if thrusters else None,
    )
    sim = Simulator(vehicle, SimClock.from_rates(10.0, 100.0), 7, NavState(position_ned=np.array([0.0, 0.0, 5.0])),
                    env, physics=physics)
    samples = sim.initial_samples()
    states = []
    n = len(sim.base_model.actuator_names)
    for k in range(round(seconds * 10)):
        t = 0.1 * k
        if thrusters:
            sim.set_actuators(40.0 * np.sin(0.3 * t + np.arange(n)) * (1.0 if (k // 100) % 2 else -1.0))
        else:
            rpm = 600.0 if k < 450 else -300.0  # past the limit, then reversed
            sim.set_actuators(np.array([0.5 * np.sin(0.2 * t), 0.1 * np.cos(0.1 * t), -0.1, rpm]))
        samples.extend(sim.advance())
        states.append(np.concatenate([sim.x, sim.acceleration]))
    return np.array(states), samples


def _sample_bytes(samples: list) -> list:
    return [(type(s).__name__, f.name, np.asarray(getattr(s, f.name)).tobytes())
            for s in samples for f in dataclasses.fields(s)]


@pytest.mark.parametrize("name", VEHICLES)
def test_a_minute_of_simulation_is_byte_equal(name: str) -> None:
    reference_states, reference_samples = _simulate(name, "python")
    compiled_states, compiled_samples = _simulate(name, "compiled")
    assert reference_states.shape == (600, 19)
    assert np.all(np.isfinite(reference_states))
    assert np.ptp(reference_states[:, 0:3], axis=0).max() > 1.0  # it did go somewhere
    assert reference_states.tobytes() == compiled_states.tobytes()
    assert len(reference_samples) > 600
    assert _sample_bytes(reference_samples) == _sample_bytes(compiled_samples)


def test_machine_code_has_no_fused_multiply_add(tmp_path: Path) -> None:
    """FMA would change the last bit: compile afresh (a cache hit hides the code) and read every kernel's asm."""
    script = textwrap.dedent("""
        import re, numpy as np
        from numba.core.registry import CPUDispatcher
        from auv_common.vehicle import load_vehicle, vehicle_file
        from auv_dynamics import compiled_fossen, compiled_nps_auv2
        from auv_dynamics.integrator import step_vehicle
        from auv_dynamics.models import make_vehicle_model
        for name in ("jhurov", "sdv"):
            m = make_vehicle_model(load_vehicle(vehicle_file(name)), "compiled")
            x, u = np.array([0, 0, 1.0, 1, 0, 0, 0, 1.0, 0, 0, 0, 0, 0]), np.ones(len(m.actuator_names))
            step_vehicle(m, x, u, 0.01, np.ones(3), np.ones(6)); m.derivative(x, u); m.acceleration(x, u, None, None)
        compiled_nps_auv2.propulsion(1.0, 300.0, make_vehicle_model(load_vehicle(vehicle_file("sdv")))._constants)
        seen = 0
        for module in (compiled_fossen, compiled_nps_auv2):
            for obj in vars(module).values():
                if isinstance(obj, CPUDispatcher):
                    for asm in obj.inspect_asm().values():
                        seen += 1
                        assert "vfmadd" not in asm and not re.search(r"\\bv?f[n]?m(add|sub)", asm), obj
                    for ir in obj.inspect_llvm().values():
                        assert not re.search(r"\\b(fast|contract|reassoc)\\b", ir), obj
        print("kernels inspected:", seen)
    """)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path), "AUV_PHYSICS": "compiled"}
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert int(done.stdout.split(":")[-1]) >= 8
