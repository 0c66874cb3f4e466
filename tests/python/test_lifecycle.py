"""Instance life cycle through fmpy, for every FMU: FMU state, serialization, several instances.

Each test runs the model's scenario (scenarios.py), whose internal state evolves, and requires
bit-identical outputs wherever the same state is stepped the same way.
"""

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from conftest import ALL_FMUS, HERE
from scenarios import scenario

STEPS = 40  # before the state is saved
AFTER = 30  # after it


@pytest.mark.parametrize("name", ALL_FMUS)
def test_a_state_replays_here_in_a_second_instance_and_in_another_process(new_slave, tmp_path, name):
    sc = scenario(name)
    a = new_slave(name, "a")
    sc.begin(a)
    sc.run(a, STEPS)
    state, t = a.get_state(), a.time
    data = a.serialize(state)
    (tmp_path / "state.bin").write_bytes(data)
    expected = sc.run(a, AFTER)

    a.set_state(state)
    a.time = t
    assert sc.run(a, AFTER) == expected, "same instance"
    a.free_state(state)

    b = new_slave(name, "b")
    restored = b.deserialize(data)
    b.set_state(restored)
    b.time = t
    assert sc.run(b, AFTER) == expected, "second instance"
    b.free_state(restored)

    child = f"""
import json, pathlib, sys
sys.path.insert(0, {str(HERE)!r})
from slave import Fmu, Slave
from scenarios import scenario
s = Slave(Fmu.unzipped({str(a.fmu.unzip_dir)!r}))
state = s.deserialize(pathlib.Path({str(tmp_path / "state.bin")!r}).read_bytes())
s.set_state(state)
s.time = {t!r}
print(json.dumps(scenario({name!r}).run(s, {AFTER})))
s.free_state(state)
s.free()
"""
    out = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == json.loads(json.dumps(expected)), "another process"


@pytest.mark.parametrize("name", ALL_FMUS)
def test_two_instances_step_independently(new_slave, name):
    sc = scenario(name)
    alone = new_slave(name, "alone")
    sc.begin(alone)
    expected = sc.run(alone, STEPS)
    alone.free()

    # Interleaved with a second instance that runs other inputs, the first gives the same outputs.
    a, b = new_slave(name, "a"), new_slave(name, "b")
    sc.begin(a)
    b.initialize(**sc.init)
    got = []
    for _ in range(STEPS):
        got += sc.run(a, 1)
        sc.run(b, 1)
    assert got == expected
    assert sc.run(b, 1) != sc.run(a, 1)  # b never received the kick: it is in another state


@pytest.mark.parametrize("name", ALL_FMUS)
def test_instances_in_parallel_threads_give_the_sequential_results(new_slave, name):
    # ctypes releases the GIL around each FMI call, so the instances really run concurrently.
    sc = scenario(name)
    alone = new_slave(name, "alone")
    sc.begin(alone)
    expected = sc.run(alone, STEPS)
    slaves = [new_slave(name, f"thread {k}") for k in range(4)]

    def run(slave):
        sc.begin(slave)
        return sc.run(slave, STEPS)

    with ThreadPoolExecutor(max_workers=len(slaves)) as pool:
        results = list(pool.map(run, slaves))
    assert all(r == expected for r in results)


@pytest.mark.parametrize("name", ALL_FMUS)
def test_free_and_instantiate_again_gives_the_same_run(new_slave, name):
    sc = scenario(name)
    runs = []
    for _ in range(3):
        s = new_slave(name)
        sc.begin(s)
        runs.append(sc.run(s, STEPS))
        s.terminate()
        s.free()
    assert runs[0] == runs[1] == runs[2]


@pytest.mark.parametrize("name", ALL_FMUS)
def test_reset_returns_to_a_fresh_instance(new_slave, name):
    sc = scenario(name)
    s = new_slave(name)
    sc.begin(s)
    first = sc.run(s, STEPS)
    s.terminate()
    s.reset()
    sc.begin(s)
    assert sc.run(s, STEPS) == first


def test_scenarios_really_change_state(new_slave):
    # Guards the tests above against a scenario whose outputs never move.
    for name in ALL_FMUS:
        sc = scenario(name)
        s = new_slave(name, name)
        sc.begin(s)
        rows = sc.run(s, STEPS)
        assert rows[0] != rows[-1], name

