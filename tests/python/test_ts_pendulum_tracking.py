"""Issue 21 item 4 through the FMUs: the controllers generated from the pendulums' model files
(examples/ts/pendulum.toml, motor_pendulum.toml, extracted from the plant FMUs by scripts/ts-model,
docs/ts-model.md) close the loop with the plant FMUs Pendulum and MotorPendulum and their 16-bit
encoders (the measured angle y[1] is the controller's input y):

- the nominal plant tracks qd = 0.5 sin(t) to an RMS error <= 1e-3 rad (over 1..6 s);
- on the plants 30 % off the model (examples/ts/parameters_30_percent_off.toml) the adaptive
  controller beats its own fixed gains (adaptive = false) and still tracks to <= 1e-3 rad; on the
  motor pendulum with all its parameters off at once (its input gain 59 % below the model's) that
  takes the identification of the input gain motor_pendulum.toml declares (docs/ts-model.md).

The error is x[1] - qd, the true angle (not the quantised one), at every controller sample.
FMI 2.0 Co-Simulation (and FMI 3.0, which repeats the FMI 2.0 run bit for bit); the communication
step is the controller's period (1 ms for the pendulum, 0.2 ms for the motor pendulum)."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from test_ts_generated import Slave, generated

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples" / "ts"
PLANTS = {"Pendulum": ("pendulum.toml", "PendulumTs", "u"),
          "MotorPendulum": ("motor_pendulum.toml", "MotorPendulumTs", "v")}
T_END = 6.0
RMS_MAX = 1e-3


def run(require_fmu, tmp_path, plant: str, adaptive: bool, params: dict, tag: str,
        fmi3: bool = False):
    """(RMS of x[1] - qd over t >= 1 s, max |x[1] - qd| there, the error at every sample) of one
    closed-loop run, through FMI 2.0 or (fmi3) FMI 3.0 Co-Simulation."""
    file, ident, inp = PLANTS[plant]
    model = tomllib.loads((EXAMPLES / file).read_text())
    h, n = model["period"], model["order"]
    gen = Slave(generated(ident, EXAMPLES / file, fmi3), tmp_path, f"gen{tag}")
    if not adaptive:
        gen.fmu.setBoolean([gen.vr["adaptive"]], [False])
    plant_path = require_fmu(plant)
    if fmi3:
        plant_path = plant_path.parent / "fmi3" / plant_path.name
        if not plant_path.is_file():
            pytest.skip(f"{plant_path} has not been built (run `cargo fmu`)")
    p = Slave(plant_path, tmp_path, f"plant{tag}", real=params)
    steps = int(round(T_END / h))
    errs = np.empty(steps)
    try:
        for k in range(steps):
            t = k * h
            y, q = p.get(["y[1]", "x[1]"])
            yd = [0.5 * math.sin(t + i * math.pi / 2) for i in range(n + 1)]
            errs[k] = q - yd[0]
            gen.set("y", y)
            for i, v in enumerate(yd):
                gen.set("yd" if i == 0 else f"yd_d{i}", v)
            gen.step(t, h)
            p.set(inp, gen.get(["u"])[0])
            p.step(t, h)
    finally:
        gen.close()
        p.close()
    late = errs[int(round(1.0 / h)):]
    return math.sqrt(float(np.mean(late ** 2))), float(np.max(np.abs(late))), errs


@pytest.mark.parametrize("plant", list(PLANTS))
def test_nominal_plant_tracks_under_the_16_bit_encoder(require_fmu, tmp_path, plant,
                                                       record_property):
    rms, worst, _ = run(require_fmu, tmp_path, plant, True, {}, "nominal")
    record_property(f"tracking_rms_{plant}", rms)
    print(f"[tracking] {plant}: RMS {rms:.3e} rad, max {worst:.3e} rad after 1 s")
    assert rms <= RMS_MAX


def off_cases():
    cases = tomllib.loads((EXAMPLES / "parameters_30_percent_off.toml").read_text())["case"]
    return [pytest.param(c, id=f"{c['plant']}-{c['name']}") for c in cases]


@pytest.mark.parametrize("case", off_cases())
def test_adaptation_beats_the_fixed_gains_30_percent_off(require_fmu, tmp_path, case,
                                                         record_property):
    plant = case["plant"]
    rms_a = run(require_fmu, tmp_path, plant, True, case["set"], "adaptive")[0]
    rms_f = run(require_fmu, tmp_path, plant, False, case["set"], "fixed")[0]
    record_property(f"tracking_rms_{plant}_{case['name']}", [rms_a, rms_f])
    print(f"[tracking] {plant} {case['name']}: RMS adaptive {rms_a:.3e}, fixed gains "
          f"{rms_f:.3e} rad")
    assert rms_a < rms_f
    assert rms_a <= RMS_MAX


@pytest.mark.parametrize("plant", list(PLANTS))
def test_fmi3_closes_the_same_loop_bit_for_bit(require_fmu, tmp_path, plant):
    """The generated controller's and the plant's FMI 3.0 archives give the FMI 2.0 run's error at
    every sample, bit for bit (the plant 30 % off, the case where the adaptation works hardest)."""
    case = {"Pendulum": {"m": 0.26}, "MotorPendulum": {"Kt": 0.175}}[plant]
    e2 = run(require_fmu, tmp_path, plant, True, case, "fmi2")[2]
    e3 = run(require_fmu, tmp_path, plant, True, case, "fmi3", fmi3=True)[2]
    assert np.array_equal(e2, e3)
