"""Measured derivatives with declared noise (docs/ts-model.md, "Measured derivatives"; issue 21
item 1): examples/ts/motor_pendulum_tachometer.toml is motor_pendulum.toml plus

    [measurements]
    y_noise = 2.77e-5                               # the 16-bit encoder's rounding, step/sqrt(12)
    derivatives = [{ order = 1, noise = 0.01 }]     # a tachometer, 0.01 rad/s per sample

and generates MotorPendulumTachoTs, whose observer also corrects with the measured velocity y_d1.

- Its interface is MotorPendulumTs's, variable for variable (names, value references,
  causalities), with the one input y_d1 appended (before the identified input gain's output,
  which comes after the measured derivatives).
- In closed loop with the MotorPendulum FMU (its 16-bit encoder y[1], its tachometer y[2] with
  velocityNoise = 0.01 rad/s), tracking qd = 0.5 sin t: the velocity estimate zHat[2] is closer to
  the plant's true velocity x[2] than the encoder-only controller's, and the tracking error
  x[1] - qd (RMS over 1..6 s) within 10 % of it, on the nominal plant and on the plant with every
  parameter 30 % off; with a 0.001 rad/s tachometer the tracking is several times better.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from test_ts_generated import Slave, generated

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples" / "ts"
TACHO = EXAMPLES / "motor_pendulum_tachometer.toml"
PLAIN = EXAMPLES / "motor_pendulum.toml"
VELOCITY_NOISE = 0.01
T_END = 6.0


def test_the_tachometer_file_is_the_motor_pendulum_file_plus_its_measurements():
    a = tomllib.loads(TACHO.read_text())
    b = tomllib.loads(PLAIN.read_text())
    m = a.pop("measurements")
    assert m == {"y_noise": 2 * math.pi / 65536 / math.sqrt(12),
                 "derivatives": [{"order": 1, "noise": VELOCITY_NOISE}]}
    assert (a.pop("name"), b.pop("name")) == ("MotorPendulumTachoTs", "MotorPendulumTs")
    assert a == b


@pytest.mark.parametrize("fmi3", [False, True], ids=["fmi2", "fmi3"])
def test_the_measured_derivative_is_one_input_appended_to_the_interface(fmi3):
    tacho = generated("MotorPendulumTachoTs", TACHO, fmi3)
    plain = generated("MotorPendulumTs", PLAIN, fmi3)
    assert validate_fmu(str(tacho)) == []
    mt = fmpy.read_model_description(str(tacho)).modelVariables
    mp = fmpy.read_model_description(str(plain)).modelVariables
    # both files identify the input gain: its output inputGainFactor comes last, after the
    # measured derivatives
    assert mp[-1].name == "inputGainFactor"
    key = [(v.name, v.valueReference, v.causality, v.type) for v in mp[:-1]]
    assert [(v.name, v.valueReference, v.causality, v.type) for v in mt[:len(mp) - 1]] == key
    extra = mt[len(mp) - 1:]
    assert [(v.name, v.causality) for v in extra] == [("y_d1", "input"),
                                                      ("inputGainFactor", "output")]
    # the Real value references of FMI 2.0 (FMI 3.0 numbers its arrays' elements the same way)
    md2 = fmpy.read_model_description(str(generated("MotorPendulumTs", PLAIN)))
    reals = [v.valueReference for v in md2.modelVariables[:-1] if v.type == "Real"]
    assert [v.valueReference for v in extra] == [max(reals) + 1, max(reals) + 2]


def run(require_fmu, tmp_path, model_file: Path, ident: str, params: dict, tag: str,
        noise: float = VELOCITY_NOISE, fmu: Path | None = None):
    """RMS over 1..6 s of (x[1] - qd, zHat[2] - x[2]) in closed loop with MotorPendulum, its
    tachometer at `noise`."""
    model = tomllib.loads(model_file.read_text())
    h, n = model["period"], model["order"]
    measured = "measurements" in model
    gen = Slave(fmu or generated(ident, model_file), tmp_path, f"gen{tag}")
    p = Slave(require_fmu("MotorPendulum"), tmp_path, f"plant{tag}",
              real={"velocityNoise": noise, **params}, integer={"noiseSeed": 7})
    steps = int(round(T_END / h))
    err = np.empty(steps)
    verr = np.empty(steps)
    try:
        for k in range(steps):
            t = k * h
            y, dy, q, dq = p.get(["y[1]", "y[2]", "x[1]", "x[2]"])
            yd = [0.5 * math.sin(t + i * math.pi / 2) for i in range(n + 1)]
            err[k] = q - yd[0]
            gen.set("y", y)
            if measured:
                gen.set("y_d1", dy)
            for i, v in enumerate(yd):
                gen.set("yd" if i == 0 else f"yd_d{i}", v)
            gen.step(t, h)
            u, z2 = gen.get(["u", "zHat[2]"])
            verr[k] = z2 - dq
            p.set("v", u)
            p.step(t, h)
    finally:
        gen.close()
        p.close()
    late = slice(int(round(1.0 / h)), None)
    return (math.sqrt(float(np.mean(err[late] ** 2))),
            math.sqrt(float(np.mean(verr[late] ** 2))))


ALL_OFF = {"J": 0.0078, "m": 0.26, "Ra": 2.6, "La": 0.0026, "Kt": 0.175}


@pytest.mark.parametrize("case", ["nominal", "all_off"])
def test_the_measured_velocity_improves_the_estimate(require_fmu, tmp_path, case,
                                                     record_property):
    """A 0.01 rad/s tachometer: the velocity estimate at least 2 times better, the tracking within
    10 % of the encoder alone's (docs/ts-model.md)."""
    params = {} if case == "nominal" else ALL_OFF
    rms_t, vel_t = run(require_fmu, tmp_path, TACHO, "MotorPendulumTachoTs", params, "tacho")
    rms_e, vel_e = run(require_fmu, tmp_path, PLAIN, "MotorPendulumTs", params, "encoder")
    record_property(f"tachometer_{case}", [rms_t, rms_e, vel_t, vel_e])
    print(f"[measured] MotorPendulum {case}: tracking RMS {rms_t:.3e} (encoder + tachometer) vs "
          f"{rms_e:.3e} rad (encoder alone); velocity estimate RMS {vel_t:.3e} vs {vel_e:.3e} "
          f"rad/s")
    assert vel_t < 0.5 * vel_e
    assert rms_t <= 1.1 * rms_e


def test_a_better_tachometer_improves_the_tracking(require_fmu, tmp_path, record_property):
    """The same file with a 0.001 rad/s tachometer (declared and on the plant): the tracking of the
    nominal plant at least 3 times better than with the encoder alone."""
    from test_ts_generated import FMU_DIR, cargo_fmu
    f = tmp_path / "tacho_1m.toml"
    f.write_text(TACHO.read_text().replace('"MotorPendulumTachoTs"', '"MotorPendulumTacho1mTs"')
                 .replace("noise = 0.01 }", "noise = 0.001 }"))
    p = cargo_fmu(f)
    assert p.returncode == 0, p.stderr
    path = FMU_DIR / "MotorPendulumTacho1mTs.fmu"
    try:
        rms_t, vel_t = run(require_fmu, tmp_path, f, "", {}, "tacho1m", noise=0.001, fmu=path)
    finally:
        path.unlink(missing_ok=True)
        (FMU_DIR / "fmi3" / path.name).unlink(missing_ok=True)
    rms_e, vel_e = run(require_fmu, tmp_path, PLAIN, "MotorPendulumTs", {}, "encoder1m",
                       noise=0.001)
    record_property("tachometer_0.001", [rms_t, rms_e, vel_t, vel_e])
    print(f"[measured] MotorPendulum nominal, 0.001 rad/s: tracking RMS {rms_t:.3e} vs {rms_e:.3e} "
          f"rad (encoder alone); velocity estimate RMS {vel_t:.3e} vs {vel_e:.3e} rad/s")
    assert rms_t < rms_e / 3
    assert vel_t < vel_e / 5


def test_a_bad_measurements_table_names_the_key_and_writes_nothing(tmp_path):
    from test_ts_generated import FMU_DIR, cargo_fmu
    bad = TACHO.read_text().replace('name = "MotorPendulumTachoTs"', 'name = "BadTachoTs"')
    for table, message in [
        ("derivatives = [{ order = 1, noise = 0.01 }, { order = 1, noise = 0.1 }]",
         "measurements.derivatives[2].order: derivative 1 is declared twice "
         "(also measurements.derivatives[1])"),
        ("derivatives = [{ order = 3, noise = 0.01 }]",
         "measurements.derivatives[1].order: must be an integer 1..2 (a derivative of y below "
         "the order n = 3), got 3"),
        ("derivatives = [{ order = 1, noise = -0.01 }]",
         "measurements.derivatives[1].noise: must be >= 0.0, got -0.01"),
    ]:
        f = tmp_path / "bad.toml"
        f.write_text(bad.replace("derivatives = [{ order = 1, noise = 0.01 }]", table))
        p = cargo_fmu(f)
        assert p.returncode == 1 and message in p.stderr, p.stderr
        assert not (FMU_DIR / "BadTachoTs.fmu").exists()
        assert not (FMU_DIR / "fmi3" / "BadTachoTs.fmu").exists()
