"""FMI 2.0 call-level behaviour of FlexibleJoint driven through fmpy.fmi2.FMU2Slave."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Error, fmi2OK

from conftest import FJ_OUTPUTS, FJ_VR, PLANT_X0, LogCapture, initialize, run_steps

H = 1e-3


def error_messages(log: LogCapture) -> list[str]:
    return [m for status, _, m in log.messages if status == fmi2Error]


def expect_error(call, *args, **kwargs) -> FMICallException:
    with pytest.raises(FMICallException) as info:
        call(*args, **kwargs)
    assert info.value.status == fmi2Error, f"{info.value}"
    return info.value


def sine(t):
    return 0.05 * math.sin(2.0 * t)


def test_wrong_guid_returns_null(fj):
    log = LogCapture()
    s = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=str(fj.unzipdir),
                  modelIdentifier=fj.identifier, instanceName="badguid")
    try:
        with pytest.raises(Exception, match="Failed to instantiate"):
            s.instantiate(callbacks=log.callbacks)
        assert s.component is None  # fmi2Instantiate returned NULL
        assert any("GUID" in m for m in error_messages(log)), log.messages
    finally:
        s.freeLibrary()


def test_wrong_guid_direct_call_null(fj):
    """The raw fmi2Instantiate, bypassing fmpy's wrapper, returns a NULL pointer."""
    log = LogCapture()
    s = FMU2Slave(guid=fj.guid, unzipDirectory=str(fj.unzipdir),
                  modelIdentifier=fj.identifier, instanceName="raw")
    try:
        import ctypes

        c = s.fmi2Instantiate(b"raw", 1, fj.guid[:-2].encode() + b"x}",
                              fj.unzipdir.joinpath("resources").as_uri().encode(),
                              ctypes.byref(log.callbacks), 0, 0)
        assert not c
    finally:
        s.freeLibrary()


def test_correct_guid_instantiates(fj, slaves):
    s = slaves.new(fj)
    assert s.component
    assert s.getTypesPlatform() == "default"
    assert s.getVersion() == "2.0"


def test_do_step_before_initialization(fj, slaves):
    log = LogCapture()
    s = slaves.new(fj, log=log)
    expect_error(s.doStep, currentCommunicationPoint=0.0, communicationStepSize=H)
    assert any("illegal call sequence" in m for m in error_messages(log)), log.messages
    # after the error only fmi2Reset (or fmi2FreeInstance) is allowed; reset recovers
    assert s.reset() == fmi2OK
    initialize(s, {})
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)


def test_do_step_after_error_is_refused(fj, slaves):
    log = LogCapture()
    s = slaves.new(fj, log=log, init=True)
    expect_error(s.setReal, [9999], [1.0])
    log.clear()
    expect_error(s.doStep, currentCommunicationPoint=0.0, communicationStepSize=H)
    assert any("illegal call sequence" in m for m in error_messages(log)), log.messages


@pytest.mark.parametrize("phase", ["instantiated", "initialized"])
def test_set_real_unknown_value_reference(fj, slaves, phase):
    log = LogCapture()
    s = slaves.new(fj, log=log, init=(phase == "initialized"))
    expect_error(s.setReal, [9999], [1.0])
    assert any("9999" in m for m in error_messages(log)), log.messages


def test_get_real_unknown_value_reference(fj, slaves):
    s = slaves.new(fj, init=True)
    expect_error(s.getReal, [9999])


@pytest.mark.parametrize("h", [0.0, -1e-3])
def test_non_positive_step(fj, slaves, h):
    log = LogCapture()
    s = slaves.new(fj, log=log, init=True)
    expect_error(s.doStep, currentCommunicationPoint=0.0, communicationStepSize=h)
    assert error_messages(log), "an error status must come with a logged message"


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_input_names_the_variable(fj, slaves, value):
    log = LogCapture()
    s = slaves.new(fj, log=log, init=True)
    expect_error(s.setReal, [FJ_VR["u"]], [value])
    msgs = error_messages(log)
    assert any(" u " in f" {m} ".replace(":", " ").replace(",", " ") for m in msgs), msgs


@pytest.mark.parametrize("name", ["x0[1]", "maxInternalStep"])
def test_fixed_parameter_refused_after_initialization(fj, slaves, name):
    """variability="fixed" parameters may only be set before fmi2ExitInitializationMode."""
    s = slaves.new(fj, init=True)
    expect_error(s.setReal, [FJ_VR[name]], [0.2])


def test_setting_an_output_is_refused(fj, slaves):
    s = slaves.new(fj, init=True)
    expect_error(s.setReal, [FJ_VR["x[1]"]], [0.0])


def test_reset_gives_bit_identical_second_run(fj, slaves):
    s = slaves.new(fj, init=True)
    first = run_steps(s, 0.0, H, 1000, u_of_t=sine)
    assert s.reset() == fmi2OK
    initialize(s, {})
    second = run_steps(s, 0.0, H, 1000, u_of_t=sine)
    assert np.array_equal(first, second)
    assert np.ptp(first[:, 0]) > 1e-3


def test_reset_restores_start_values(fj, slaves):
    """fmi2Reset returns to the state after fmi2Instantiate: start values set before are gone."""
    s = slaves.new(fj, init=True, start_values={FJ_VR["x0[2]"]: 1.0})
    assert s.getReal([FJ_VR["x[2]"]]) == [1.0]
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    s.reset()
    initialize(s, {})
    assert s.getReal([1, 2, 3, 4]) == list(PLANT_X0)


def test_two_instances_are_independent(fj, slaves):
    n = 1000
    ua = sine

    def ub(t):
        return -0.2 + 0.1 * math.cos(5.0 * t)

    alone_a = run_steps(slaves.new(fj, "alone_a", init=True), 0.0, H, n, u_of_t=ua)
    alone_b = run_steps(slaves.new(fj, "alone_b", init=True), 0.0, H, n, u_of_t=ub)

    a = slaves.new(fj, "a", init=True)
    b = slaves.new(fj, "b", init=True, start_values={FJ_VR["Mamp"]: 0.15})
    out_a = np.empty_like(alone_a)
    out_b = np.empty_like(alone_b)
    out_a[0], out_b[0] = a.getReal(FJ_OUTPUTS), b.getReal(FJ_OUTPUTS)
    for k in range(n):
        t = k * H
        a.setReal([FJ_VR["u"]], [ua(t)])
        b.setReal([FJ_VR["u"]], [ub(t)])
        a.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        b.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        out_a[k + 1] = a.getReal(FJ_OUTPUTS)
        out_b[k + 1] = b.getReal(FJ_OUTPUTS)
    assert np.array_equal(out_a, alone_a)
    assert np.array_equal(out_b, alone_b)
    assert not np.array_equal(alone_a, alone_b)


def test_instances_with_different_parameters_are_independent(fj, slaves):
    """A parameter set on one instance must not leak into another one."""
    a = slaves.new(fj, "pa", init=True, start_values={FJ_VR["k"]: 20.0})
    b = slaves.new(fj, "pb", init=True)
    ref = run_steps(slaves.new(fj, "pref", init=True), 0.0, H, 200)
    run_steps(a, 0.0, H, 200)
    assert np.array_equal(run_steps(b, 0.0, H, 200), ref)
    assert a.getReal([FJ_VR["k"]]) == [20.0] and b.getReal([FJ_VR["k"]]) == [31.0]


def test_call_logger_sees_calls(fj):
    """fmpy's fmiCallLogger traces each call with its status."""
    calls = []
    s = FMU2Slave(guid=fj.guid, unzipDirectory=str(fj.unzipdir), modelIdentifier=fj.identifier,
                  instanceName="traced", fmiCallLogger=calls.append)
    log = LogCapture()
    s.instantiate(callbacks=log.callbacks)
    try:
        with pytest.raises(FMICallException):
            s.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
        assert any(c.startswith("fmi2DoStep(") and c.endswith("-> ERROR") for c in calls), calls
    finally:
        s.freeInstance()


def test_stop_time_is_enforced(fj, slaves):
    """fmi2SetupExperiment with stopTimeDefined: stepping exactly to stopTime is fine, past it
    the FMU has to return fmi2Error (FMI 2.0, fmi2SetupExperiment)."""
    log = LogCapture()
    s = slaves.new(fj, log=log)
    s.setupExperiment(startTime=0.0, stopTime=1.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    for k in range(4):
        s.doStep(currentCommunicationPoint=0.25 * k, communicationStepSize=0.25)
    expect_error(s.doStep, currentCommunicationPoint=1.0, communicationStepSize=H)


def test_last_successful_time_and_terminate(fj, slaves):
    from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated

    log = LogCapture()
    s = slaves.new(fj, log=log, init=True)
    for k in range(3):
        s.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
    assert s.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(3 * H, abs=1e-15)
    assert s.getBooleanStatus(fmi2Terminated) in (0, False)
    assert s.terminate() == fmi2OK
    log.clear()
    expect_error(s.doStep, currentCommunicationPoint=3 * H, communicationStepSize=H)
    assert any("illegal call sequence" in m for m in error_messages(log)), log.messages
    assert s.reset() == fmi2OK


def test_parameter_validation_at_initialization(fj, slaves):
    """Physically meaningless parameters are refused with a message, not simulated."""
    for vr, value in [("maxInternalStep", 0.0), ("maxInternalStep", -1.0), ("J", 0.0),
                      ("Mamp", 0.3)]:
        log = LogCapture()
        s = slaves.new(fj, name=f"bad_{vr}", log=log)
        s.setupExperiment(startTime=0.0)
        with pytest.raises(FMICallException) as info:
            s.setReal([FJ_VR[vr]], [value])
            s.enterInitializationMode()
            s.exitInitializationMode()
        assert info.value.status == fmi2Error
        assert any(vr in m for m in error_messages(log)) or vr == "J", log.messages
