"""Hostile input through fmpy, both FMI versions: the behaviour tests/hostile.rs checks on the C
functions, seen by an importer that is not ours.

- every variable set to NaN, +-inf, +-1e308, +-5e-324, 0 and the Int32 extremes, in each mode:
  the status follows from the variable's causality, variability and declared range as fmpy
  reads them from the model description; refusals are logged naming the variable; no call
  returns OK or Warning while an output is not finite; reset recovers;
- hostile step sizes, and the drive's bound on the work of one doStep (Discard, retry smaller);
- every single-bit flip and every truncation of a serialized state is refused and the
  instance stays usable; states cross FMI versions of one model but not models.
"""

from __future__ import annotations

import math
import time

import pytest

from conftest import ALL_FMUS, DRIVE, MANIPULATOR

H = 1e-3
FLOATS = [math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -5e-324, 0.0]
INTS = [-(2**31), 2**31 - 1, 0, -1]
# Base configuration per model: trajectory mode without the pattern optimisation keeps every
# re-initialisation cheap.
BASE = {"drive": {}, "manipulator": {"criterion": 0}}


def model_of(name: str) -> str:
    return name.split("-")[0]


def fmi_type(v) -> str:
    return {"Real": "Float64", "Integer": "Int32"}.get(v.type, v.type)


def may_set(v, stage: str) -> bool:
    """The FMI rules: inputs always, parameters until initialisation ends, tunable ones also
    in step mode, nothing else."""
    if v.causality == "input":
        return True
    if v.causality == "parameter":
        return v.variability == "tunable" or (v.variability == "fixed" and stage != "step")
    return False


def in_range(v, x) -> bool:
    if fmi_type(v) == "Boolean":
        return True
    x = float(x)
    lo = float(v.min) if v.min is not None else -math.inf
    hi = float(v.max) if v.max is not None else math.inf
    return math.isfinite(x) and lo <= x <= hi


def hostile_values(v) -> list:
    kind = fmi_type(v)
    if kind == "Float64":
        return FLOATS
    if kind == "Int32":
        return INTS
    return [False, True]


def computed(slave) -> list:
    return [v.name for v in slave.fmu.md.modelVariables if v.causality in ("output", "calculatedParameter")]


def assert_outputs_finite(slave, what: str):
    """After a call that returned OK or Warning: every output reads OK and finite."""
    for name in computed(slave):
        x = slave.get1(name)
        if isinstance(x, float):
            assert math.isfinite(x), f"{what}: {name} = {x} after an OK call"


def read_lazily(slave, what: str) -> bool:
    """Reads after a call that computes nothing itself (a set, entering initialisation): each
    read is OK with a finite value, or Error with a logged message naming the getter."""
    for name in computed(slave):
        status = slave.attempt(slave.get1, name)
        if status == "ERROR":
            assert any("Get" in m for m in slave.messages("ERROR")), f"{what}: read of {name} failed silently"
            return False
        x = slave.get1(name)
        if isinstance(x, float):
            assert math.isfinite(x), f"{what}: read {name} = {x} with {status}"
    return True


def prepare(slave, base: dict, stage: str):
    slave.set(**base)
    if stage in ("initialization", "step"):
        slave.enter_initialization()
    if stage == "step":
        slave.exit_initialization()
        slave.step(H)


@pytest.mark.parametrize("name", ALL_FMUS)
def test_every_variable_survives_every_hostile_value_in_every_mode(new_slave, name):
    s = new_slave(name)
    base = BASE[model_of(name)]
    counts = {"accepted": 0, "refused": 0}
    for v in s.fmu.md.modelVariables:
        if v.causality == "independent":
            continue  # fmpy's setters take variables of the model description's types only
        for x in hostile_values(v):
            for stage in ("instantiated", "initialization", "step"):
                what = f"{name}: {v.name} = {x!r} in {stage}"
                s.reset()
                s.log.clear()
                prepare(s, base, stage)
                status = s.attempt(lambda: s.set(**{v.name: x}))
                accepted = may_set(v, stage) and in_range(v, x)
                if not accepted:
                    assert status == "ERROR", f"{what}: {status}"
                    assert any(v.name in m for m in s.messages("ERROR")), f"{what}: not named"
                    counts["refused"] += 1
                    continue
                assert status == "OK", f"{what}: {status} {s.messages()}"
                counts["accepted"] += 1
                alive = True
                if stage == "instantiated":
                    s.enter_initialization()
                if stage in ("instantiated", "initialization"):
                    alive = read_lazily(s, what)
                    if alive:
                        status = s.attempt(s.exit_initialization)
                        alive = status in ("OK", "WARNING")
                        if alive:
                            assert_outputs_finite(s, what)
                        else:
                            assert any("ExitInitializationMode" in m for m in s.messages("ERROR")), what
                else:
                    alive = read_lazily(s, what)
                for _ in range(3):
                    if not alive:
                        break
                    status = s.attempt(s.step, H)
                    alive = status in ("OK", "WARNING")
                    if alive:
                        assert_outputs_finite(s, what)
                    else:
                        assert any("DoStep" in m for m in s.messages()), f"{what}: doStep {status} silently"
    assert counts["refused"] > 100 and counts["accepted"] > 30, counts


@pytest.mark.parametrize("name", ALL_FMUS)
def test_hostile_step_sizes(new_slave, name):
    s = new_slave(name)
    s.initialize(**BASE[model_of(name)])
    for h in [5e-324, 1e-12, 1e-9, 1e-6, 1e-3, 1.0, 1e3, 1e6, 1e9]:
        t = s.time
        status = s.attempt(s.step, h)
        if status in ("OK", "WARNING"):
            assert_outputs_finite(s, f"{name}: doStep of {h} s")
        elif status == "DISCARD":
            assert s.time == t  # nothing was computed: Slave.step did not advance
            assert any("retry" in m for m in s.messages()), s.messages()
            s.step(H)
        else:
            assert any("DoStep" in m for m in s.messages("ERROR")), (h, status, s.messages())
            s.reset()
            s.initialize(**BASE[model_of(name)])


@pytest.mark.parametrize("name", DRIVE)
def test_the_drive_discards_a_step_beyond_its_bound_at_once(new_slave, name):
    s = new_slave(name)
    s.initialize()
    s.step(H)
    started = time.perf_counter()
    status = s.attempt(s.raw.doStep, s.time, 1e6)
    took = time.perf_counter() - started
    assert status == "DISCARD"
    assert any("1000000" in m and "retry" in m for m in s.messages()), s.messages()
    print(f"{name}: doStep(t, 1e6) -> Discard in {took * 1e3:.3f} ms")
    # Nothing was computed: the instance goes on from the same communication point (a doStep
    # from any other point is refused), and a step of exactly the bound (1e6 internal steps of
    # sample_time / 3 = 0.25 ms / 3 at the start values) is computed.
    s.step(H)
    assert s.attempt(s.step, 1e6 * (2.5e-4 / 3)) == "OK"


def busy(slave, name):
    if model_of(name) == "drive":
        slave.initialize(position_ref=0.3)
    else:
        slave.initialize(operating_mode=1, use_measured=True, compute_nonlinear=True, x_ref=0.38)
    for _ in range(20):
        slave.step(H)


def outputs(slave) -> list:
    return [slave.get1(n) for n in computed(slave)]


@pytest.mark.parametrize("name", ALL_FMUS)
def test_every_bit_flip_and_truncation_of_a_state_is_refused(new_slave, name):
    # The twin first: fmpy routes the FMI 2 log callback of a process to the instance made last.
    twin = new_slave(name, "twin")
    busy(twin, name)
    s = new_slave(name)
    busy(s, name)
    state = s.get_state()
    data = s.serialize(state)

    def refused(blob: bytes, what: str):
        s.log.clear()
        assert s.attempt(s.deserialize, blob) == "ERROR", what
        assert s.messages("ERROR"), f"{what}: no message"
        s.set_state(state)  # usable: the good state restores

    for bit in range(len(data) * 8):
        flipped = bytearray(data)
        flipped[bit // 8] ^= 1 << (bit % 8)
        refused(bytes(flipped), f"bit {bit}")
    for n in range(len(data)):
        refused(data[:n], f"truncated to {n}")
    for _ in range(5):
        s.step(H)
        twin.step(H)
    assert outputs(s) == outputs(twin)


@pytest.mark.parametrize("model", ["drive", "manipulator"])
def test_states_cross_fmi_versions_but_not_models(new_slave, model):
    two, three = new_slave(f"{model}-fmi2.fmu", "two"), new_slave(f"{model}-fmi3.fmu", "three")
    busy(two, model)
    data = two.serialize(two.get_state())
    three.initialize()
    three.set_state(three.deserialize(data))
    three.time = two.time
    for _ in range(5):
        two.step(H)
        three.step(H)
    assert outputs(two) == outputs(three)
    other = "manipulator" if model == "drive" else "drive"
    for version in ("fmi2", "fmi3"):
        foreign = new_slave(f"{other}-{version}.fmu", f"foreign {version}")
        assert foreign.attempt(foreign.deserialize, data) == "ERROR"
        assert any("another model" in m for m in foreign.messages("ERROR"))
