"""FMU state: fmi2Get/SetFMUstate, fmi2(De)SerializeFMUstate, refusal of foreign or damaged
buffers, and fmpy.simulate_fmu's fmu_state / initialize=False round trip."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Error, fmi2FMUstate

import fmpy
from conftest import FJ_OUTPUTS, FJ_VR, LogCapture, SlaveFactory, initialize, run_steps

H = 1e-3
N_PRE = 2000   # 2 s before the state is saved
N_POST = 1000  # 1 s replayed after it


def torque(t):
    return 0.3 * math.sin(3.0 * t) - 0.1


def expect_error(call, *args, **kwargs):
    with pytest.raises(FMICallException) as info:
        call(*args, **kwargs)
    assert info.value.status == fmi2Error, str(info.value)


@pytest.fixture(scope="module")
def saved(fj, slaves_module):
    """Run 2 s, save the state (in memory and serialized), record the next 1 s, restore, replay."""
    s = slaves_module.new(fj, name="saver", init=True)
    assert fj.md.coSimulation.canGetAndSetFMUstate and fj.md.coSimulation.canSerializeFMUstate
    run_steps(s, 0.0, H, N_PRE, u_of_t=torque)
    t0 = N_PRE * H
    state = s.getFMUstate()
    blob = s.serializeFMUstate(state)
    first = run_steps(s, t0, H, N_POST, u_of_t=torque)
    s.setFMUstate(state)
    replay = run_steps(s, t0, H, N_POST, u_of_t=torque)
    s.setFMUstate(state)  # a state may be restored any number of times
    replay2 = run_steps(s, t0, H, N_POST, u_of_t=torque)
    s.freeFMUstate(state)
    return dict(slave=s, t0=t0, blob=blob, first=first, replay=replay, replay2=replay2)


def fresh_from_blob(fj, factory, blob, name):
    s = factory.new(fj, name=name, init=True)
    st = s.deSerializeFMUstate(blob)
    s.setFMUstate(st)
    s.freeFMUstate(st)
    return s


def test_restore_in_memory_state_is_bit_identical(saved):
    assert np.array_equal(saved["first"], saved["replay"])
    assert np.array_equal(saved["first"], saved["replay2"])
    assert np.ptp(saved["first"][:, 0]) > 1e-3


def test_serialized_state_header(saved, fj):
    blob = saved["blob"]
    assert blob[:8] == b"TSFZSTAT"
    (version,) = struct.unpack_from("<I", blob, 8)
    (total,) = struct.unpack_from("<Q", blob, 12)
    assert version == 1
    assert total == len(blob)
    assert fj.guid.encode() in blob


def test_serialized_size_is_stable(saved):
    s = saved["slave"]
    st = s.getFMUstate()
    try:
        assert len(s.serializeFMUstate(st)) == len(saved["blob"])
    finally:
        s.freeFMUstate(st)


def test_deserialize_into_fresh_instance_is_bit_identical(fj, saved, slaves):
    s = fresh_from_blob(fj, slaves, saved["blob"], "fresh")
    out = run_steps(s, saved["t0"], H, N_POST, u_of_t=torque)
    assert np.array_equal(out, saved["first"])


def test_deserialize_into_instantiated_instance(fj, saved, slaves):
    """The state carries the initialization: no setup/init calls are needed before restoring it."""
    s = slaves.new(fj, name="bare")
    st = s.deSerializeFMUstate(saved["blob"])
    s.setFMUstate(st)
    s.freeFMUstate(st)
    out = run_steps(s, saved["t0"], H, N_POST, u_of_t=torque)
    assert np.array_equal(out, saved["first"])


def test_state_carries_parameters_and_inputs(fj, slaves):
    """A state saved with k = 20 and u = 0.4 set, restored into an instance with the defaults,
    continues with k = 20 and u = 0.4 (no setReal after restoring)."""
    a = slaves.new(fj, name="k20", init=True, start_values={FJ_VR["k"]: 20.0})
    run_steps(a, 0.0, H, 300, u_of_t=torque)
    a.setReal([FJ_VR["u"]], [0.4])
    blob = a.serializeFMUstate(a.getFMUstate())
    expected = run_steps(a, 0.3, H, 300)  # u stays 0.4
    b = fresh_from_blob(fj, slaves, blob, "k31")
    assert b.getReal([FJ_VR["k"], FJ_VR["u"]]) == [20.0, 0.4]
    assert np.array_equal(run_steps(b, 0.3, H, 300), expected)


def test_set_null_state_refused(fj, slaves):
    s = slaves.new(fj, init=True)
    expect_error(s.setFMUstate, fmi2FMUstate())


@pytest.mark.parametrize("other", ["TsFuzzyMrac", "FlexibleJointMrac"])
def test_state_of_another_model_refused(fj, extracted, slaves, other):
    e = extracted(other)  # skips if not built
    o = slaves.new(e, name=f"other_{other}", init=True)
    st = o.getFMUstate()
    foreign = o.serializeFMUstate(st)
    o.freeFMUstate(st)
    log = LogCapture()
    s = slaves.new(fj, name="victim_other", log=log, init=True)
    expect_error(s.deSerializeFMUstate, foreign)
    assert any(status == fmi2Error for status, _, _ in log.messages)


def test_flexible_joint_state_refused_by_other_model(fj, extracted, saved, slaves):
    e = extracted("TsFuzzyMrac")
    o = slaves.new(e, name="other_victim", init=True)
    expect_error(o.deSerializeFMUstate, saved["blob"])


@pytest.fixture(scope="module")
def victim(fj):
    """One instance for the many refusals: each error is recovered with fmi2Reset."""
    f = SlaveFactory()
    log = LogCapture()
    s = f.new(fj, name="victim", log=log, init=True)
    s._log = log
    yield s
    f.free_all()


def refuse(s, buf):
    s._log.clear()
    expect_error(s.deSerializeFMUstate, bytes(buf))
    assert any(st == fmi2Error for st, _, _ in s._log.messages), "refusal without a logged error"
    s.reset()


def test_wrong_version_refused(victim, saved):
    for v in (0, 2, 0xFFFFFFFF):
        bad = bytearray(saved["blob"])
        struct.pack_into("<I", bad, 8, v)
        refuse(victim, bad)


def test_flipped_byte_refused_everywhere(victim, saved):
    blob = saved["blob"]
    for pos in range(len(blob)):
        for mask in (0x01, 0x80):
            bad = bytearray(blob)
            bad[pos] ^= mask
            refuse(victim, bad)


def test_every_truncation_refused(victim, saved):
    blob = saved["blob"]
    for n in range(len(blob)):
        refuse(victim, blob[:n])


def test_padded_buffer_refused(victim, saved):
    refuse(victim, saved["blob"] + b"\0")


def test_refusal_enters_error_state(fj, saved, slaves):
    s = slaves.new(fj, name="errstate", init=True)
    expect_error(s.deSerializeFMUstate, saved["blob"][:-1])
    expect_error(s.doStep, currentCommunicationPoint=saved["t0"], communicationStepSize=H)


def test_victim_still_usable_after_refusals(victim, saved):
    """Runs after the refusal tests in this module: a good state still restores exactly."""
    st = victim.deSerializeFMUstate(saved["blob"])
    victim.setFMUstate(st)
    victim.freeFMUstate(st)
    out = run_steps(victim, saved["t0"], H, N_POST, u_of_t=torque)
    assert np.array_equal(out, saved["first"])


# --- fmpy.simulate_fmu(fmu_state=..., initialize=False) ------------------------------------------

# A dyadic output interval makes the communication points 2 + k h and (2/h + k) h the same
# doubles, so the split runs can be compared bit for bit with the straight one.
HD = 2.0**-10
T_SPLIT = 2.0
T_END = 3.0
OUT = ["x[1]", "x[2]", "x[3]", "x[4]", "M"]


def _signal(t_end):
    t = np.arange(int(round(t_end / HD)) + 1) * HD
    return np.array([(ti, torque(ti)) for ti in t], dtype=[("time", np.float64), ("u", np.float64)])


@pytest.fixture(scope="module")
def straight(fj):
    return fmpy.simulate_fmu(str(fj.path), stop_time=T_END, output_interval=HD,
                             input=_signal(T_END), output=OUT)


@pytest.fixture(scope="module")
def first_leg(fj):
    """Run 0..2 s on our own instance without terminating it, then serialize its state."""
    inst = FMU2Slave(guid=fj.guid, unzipDirectory=str(fj.unzipdir),
                     modelIdentifier=fj.identifier, instanceName="leg1")
    inst.instantiate()
    res = fmpy.simulate_fmu(str(fj.path), stop_time=T_SPLIT, output_interval=HD,
                            input=_signal(T_END), output=OUT, fmu_instance=inst,
                            terminate=False, set_stop_time=False)
    st = inst.getFMUstate()
    blob = inst.serializeFMUstate(st)
    yield dict(inst=inst, res=res, state=st, blob=blob)
    inst.freeFMUstate(st)
    inst.freeInstance()


def _compare(leg, straight, start_index):
    for name in OUT:
        a = leg[name]
        b = straight[name][start_index:start_index + len(a)]
        assert len(a) == len(b)
        assert np.array_equal(a, b), f"{name}: max diff {np.max(np.abs(a - b)):.3e}"


def test_simulate_fmu_first_leg_matches_straight(first_leg, straight):
    assert first_leg["res"]["time"][-1] == T_SPLIT
    _compare(first_leg["res"], straight, 0)


def test_simulate_fmu_from_serialized_state(fj, first_leg, straight):
    res = fmpy.simulate_fmu(str(fj.path), start_time=T_SPLIT, stop_time=T_END, output_interval=HD,
                            input=_signal(T_END), output=OUT, fmu_state=first_leg["blob"])
    assert res["time"][0] == T_SPLIT and res["time"][-1] == T_END
    _compare(res, straight, int(round(T_SPLIT / HD)))


def test_simulate_fmu_continue_instance_without_initialize(fj, first_leg, straight):
    inst = first_leg["inst"]
    inst.setFMUstate(first_leg["state"])
    res = fmpy.simulate_fmu(str(fj.path), start_time=T_SPLIT, stop_time=T_END, output_interval=HD,
                            input=_signal(T_END), output=OUT, fmu_instance=inst,
                            initialize=False, terminate=False)
    _compare(res, straight, int(round(T_SPLIT / HD)))
