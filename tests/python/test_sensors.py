"""The controller on measured signals: the sensor model, the ESO and the accuracy bars.

Independent references: the sensor model is checked against its definition computed here in numpy
(rounding to 2π/N, differences of the rounded angles, the sample statistics of the noise); the
control results against fixed acceptance bars (nominal plant, qd = 0.5 sin t from rest at 0, 30 s,
1 ms, default parameters):

* exact; 16-bit angles + σv = 1e-2; 16-bit + σv = 5e-2; velocities by differencing 16-bit angles,
  EFM and LFM: RMS(x1 − qd) over 5–30 s ≤ 1e-3 rad and over 0–30 s ≤ 2e-3 rad, peak |u| ≤ 5 N·m,
  std of the per-sample torque change ≤ 0.15 N·m;
* 300 s with 16-bit + σv = 1e-2: gains averaged over one period of qd drift ≤ 10 % between 150 s and
  300 s; RMS over the last 30 s ≤ 1.5 × RMS over 5–30 s;
* regulation from rest at π/6 with 16-bit + σv = 1e-2: |x1| ≤ 1e-3 rad after 5 s, |u| ≤ uMax, and no
  gain moves in a sample whose torque is clamped (anti-windup);
* the two-FMU loop (plant FMU's measured outputs y → controller inputs) equals the closed-loop FMU,
  sensors on.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
import cosim  # noqa: E402

COUNTS = 65536
DELTA = 2.0 * math.pi / COUNTS
Q16 = {"linkEncoderCounts": COUNTS, "motorEncoderCounts": COUNTS}
CASES = {
    "exact": {},
    "q16+1e-2": {**Q16, "velocityNoise": 1e-2},
    "q16+5e-2": {**Q16, "velocityNoise": 5e-2},
    "q16-diff": {**Q16, "velocitySensor": 2},
}
MODELS = {"EFM": 1, "LFM": 2}
TRACK = {"trajectory": 2, "qdAmp": 0.5, "qdFreq": 1.0, "x0[1]": 0.0, "x0[3]": 0.0}
OUT = ["x[1]", "x[2]", "x[3]", "x[4]", "y[1]", "y[2]", "y[3]", "y[4]", "u", "qd"] + list(cosim.GAIN_NAMES)


@pytest.fixture(scope="module")
def mrac(require_fmu) -> str:
    return str(require_fmu("FlexibleJointMrac"))


def simulate(path, stop=30.0, interval=1e-3, **start):
    return fmpy.simulate_fmu(path, stop_time=stop, output_interval=interval, start_values=start, output=OUT)


def report(record_property, name, value):
    record_property(name, value)
    print(f"[sensors] {name} = {value}")


# ---------------------------------------------------------------------------------------------
# The sensor model itself, against its definition


def test_encoder_rounding_and_tachometer_noise(mrac, record_property):
    r = simulate(mrac, stop=5.0, **TRACK, **Q16, velocityNoise=1e-2, noiseSeed=7)
    for i in (1, 3):
        y, x = r[f"y[{i}]"], r[f"x[{i}]"]
        counts = y / DELTA
        assert np.max(np.abs(counts - np.round(counts))) < 1e-6, "angles are whole counts"
        assert np.max(np.abs(y - x)) <= 0.5 * DELTA * (1 + 1e-9)
    # at 1 ms every output point is a control sample: y is what that sample measured of x
    noise = np.concatenate([r["y[2]"] - r["x[2]"], r["y[4]"] - r["x[4]"]])
    report(record_property, "tachometer_noise_std", float(np.std(noise)))
    assert abs(np.mean(noise)) < 4 * 1e-2 / math.sqrt(noise.size)
    assert np.std(noise) == pytest.approx(1e-2, rel=0.03)
    again = simulate(mrac, stop=5.0, **TRACK, **Q16, velocityNoise=1e-2, noiseSeed=7)
    other = simulate(mrac, stop=5.0, **TRACK, **Q16, velocityNoise=1e-2, noiseSeed=8)
    assert np.array_equal(r["y[2]"], again["y[2]"]), "deterministic per seed"
    assert not np.array_equal(r["y[2]"], other["y[2]"])


def test_differencing_velocity_is_the_difference_of_the_counts(require_fmu):
    plant = str(require_fmu("FlexibleJoint"))
    r = fmpy.simulate_fmu(plant, stop_time=1.0, output_interval=1e-3, output=["x[1]", "y[1]", "y[2]", "y[3]", "y[4]"],
                          start_values={**Q16, "velocitySensor": 2})
    y1, y3 = r["y[1]"], r["y[3]"]
    np.testing.assert_allclose(r["y[2]"][1:], np.diff(y1) / 1e-3, rtol=0, atol=1e-9)
    np.testing.assert_allclose(r["y[4]"][1:], np.diff(y3) / 1e-3, rtol=0, atol=1e-9)


# ---------------------------------------------------------------------------------------------
# Accuracy bars


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("model", MODELS)
def test_tracking_to_one_milliradian(mrac, model, case, record_property):
    r = simulate(mrac, fuzzyModel=MODELS[model], **TRACK, **CASES[case])
    t, e, u = r["time"], r["x[1]"] - r["qd"], r["u"]
    rms_all = cosim.rms(e)
    rms_late = cosim.rms(e[t >= 5.0])
    chatter = float(np.std(np.diff(u[1:])))
    peak = float(np.max(np.abs(u)))
    for n, v in (("rms_0_30", rms_all), ("rms_5_30", rms_late), ("peak_u", peak), ("chatter", chatter)):
        report(record_property, f"{model}_{case}_{n}", v)
    assert rms_late <= 1e-3
    assert rms_all <= 2e-3
    assert peak <= 5.0
    assert chatter <= 0.15


def test_long_run_gains_bounded_under_noise(mrac, record_property):
    r = simulate(mrac, stop=300.0, **TRACK, **CASES["q16+1e-2"])
    t, e = r["time"], r["x[1]"] - r["qd"]
    period = 2.0 * math.pi
    early, late = (t >= 150.0) & (t < 150.0 + period), t > 300.0 - period
    theta = np.array([r[g] for g in cosim.GAIN_NAMES])
    assert np.all(np.isfinite(theta))
    used = np.abs(theta).max(axis=1) > 0.0
    m_early, m_late = theta[used][:, early].mean(axis=1), theta[used][:, late].mean(axis=1)
    drift = float(np.max(np.abs(m_late - m_early) / np.abs(m_early)))
    rms_first = cosim.rms(e[(t >= 5.0) & (t <= 30.0)])
    rms_last = cosim.rms(e[t >= 270.0])
    report(record_property, "drift_150_300", drift)
    report(record_property, "rms_5_30", rms_first)
    report(record_property, "rms_270_300", rms_last)
    assert drift <= 0.10
    assert rms_last <= 1.5 * rms_first


@pytest.mark.parametrize("model", MODELS)
def test_regulation_from_pi_over_6_under_noise_without_windup(mrac, model, record_property):
    r = simulate(mrac, stop=10.0, trajectory=1, fuzzyModel=MODELS[model], **CASES["q16+1e-2"])
    t, x1, u = r["time"], r["x[1]"], r["u"]
    late = float(np.max(np.abs(x1[t >= 5.0])))
    report(record_property, f"{model}_max_abs_x1_after_5s", late)
    report(record_property, f"{model}_clamped_samples", int(np.sum(np.abs(u) >= 10.0 - 1e-12)))
    assert late <= 1e-3
    assert np.max(np.abs(u)) <= 10.0 + 1e-12
    theta = np.array([r[g] for g in cosim.GAIN_NAMES])
    # row k holds the torque and the gains after the sample at t_{k-1}: a clamped sample leaves
    # the gains of the previous row untouched.
    clamped = np.where(np.abs(u[1:]) >= 10.0 - 1e-12)[0] + 1
    for k in clamped:
        np.testing.assert_array_equal(theta[:, k], theta[:, k - 1], err_msg=f"gains moved in clamped row {k}")


# ---------------------------------------------------------------------------------------------
# Two FMUs vs the closed loop, sensors on


@pytest.mark.parametrize("case", ["q16+1e-2", "q16-diff"])
def test_two_fmu_loop_equals_closed_loop_with_sensors(require_fmu, mrac, case, record_property):
    sensors = CASES[case]
    cl = simulate(mrac, stop=5.0, **TRACK, **sensors)
    plant_start = {"x0[1]": 0.0, "x0[3]": 0.0, **sensors}
    two = cosim.run_two_fmu(str(require_fmu("FlexibleJoint")), str(require_fmu("TsFuzzyMrac")), 5.0,
                            trajectory=("sine", 0.5, 1.0), plant_start=plant_start)
    diff = float(np.max(np.abs(cl["x[1]"] - two["x1"])))
    report(record_property, f"{case}_max_abs_dx1", diff)
    assert diff <= 1e-9
