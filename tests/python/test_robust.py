"""Robust adaptation (docs/formulation.md §7b–§7f) through the closed-loop FMU, on real signals.

Every case runs FlexibleJointMrac with its default controller (estimator 3, khat = 28) on arms the
controller was not told about, with 16-bit encoders on both angles and 1e-2 rad/s tachometer noise
(the tachometers are not trusted by default), tracking 0.5 sin t from rest for 30 s at 1 ms. The
references are fixed acceptance bars and the true plant parameters (the identified stiffness is
compared with the k the plant FMU was given), never the code's own output:

* stiffness window k = 14 … 56 N·m/rad, EFM and LFM: RMS(x1 − qd) over 5–30 s ≤ 1e-3 rad, over 0–30 s
  ≤ 2e-3 rad, peak |u| ≤ 5 N·m, std of the per-sample torque change ≤ 0.15 N·m; k = 10 and 80 run to
  the end without divergence or fmi2Discard;
* a wrong khat (16, 60) on the paper's arm (k = 31): the same bars;
* kEstimate within 5 % of the true k, IEstimate and JEstimate within 5 % of the true I and J, at 5 s
  and at the end; tauCoulombEstimate below 1e-3 N·m on these arms without Coulomb friction;
* link and rotor inertias 30 % off Ihat, Jhat (in both directions, together and opposed): the window
  bars and the estimates within 10 % at 5 s and 15 % at the end (the prior weight of
  docs/formulation.md §7d pulls the link inertia back toward Ihat as the spring band quietens);
* regulation from rest at π/6, EFM and LFM: peak |u| ≤ 5 N·m and |x1| ≤ 1e-4 rad after 5 s (the
  fast link-side lumped terms fade out of the torque once the reference rests at the hanging
  position, docs/formulation.md §7h; lumpedWeight shows it: 1 on every sample of the tracking
  runs, below 1e-3 from 1.5 s on here);
* tachometers declared exact (and exact): std of the per-sample torque change ≤ 0.05 N·m;
* friction on both sides (bLink 0.02, bMotor 0.01, tauCoulomb 0.05): the window bars, and
  tauCoulombEstimate within 20 % of 0.05 N·m at 5 s and at the end (the viscous motor friction,
  not identified, biases it upward: docs/formulation.md §7c).
"""

from __future__ import annotations

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

Q16 = {"linkEncoderCounts": 65536, "motorEncoderCounts": 65536, "velocityNoise": 1e-2}
TRACK = {"trajectory": 2, "qdAmp": 0.5, "qdFreq": 1.0, "x0[1]": 0.0, "x0[3]": 0.0}
OUT = ["x[1]", "u", "qd", "kEstimate", "IEstimate", "JEstimate", "tauCoulombEstimate", "lumpedWeight"]
#: The largest Coulomb torque estimate accepted on an arm without Coulomb friction (N·m): 2 % of
#: the largest friction of the Monte-Carlo family (0.05 N·m).
TAU_C_NONE = 1e-3
#: The paper's arm, which every case here runs unless it says otherwise.
I_TRUE, J_TRUE = 0.03, 0.004


@pytest.fixture(scope="module")
def mrac(require_fmu) -> str:
    return str(require_fmu("FlexibleJointMrac"))


def run(path, stop=30.0, **start):
    return fmpy.simulate_fmu(path, stop_time=stop, output_interval=1e-3, start_values=start, output=OUT)


def metrics(r):
    t, e, u = r["time"], r["x[1]"] - r["qd"], r["u"]
    late = t >= 5.0 - 1e-9
    return {
        "rms_late": float(np.sqrt(np.mean(e[late] ** 2))),
        "rms": float(np.sqrt(np.mean(e**2))),
        "peak_u": float(np.max(np.abs(u))),
        "chatter": float(np.std(np.diff(u))),
    }


def report(record_property, name, m):
    record_property(name, m)
    print(f"[robust] {name}: " + ", ".join(f"{k} {v:.3g}" for k, v in m.items()))


def assert_bars(m, name):
    assert m["rms_late"] <= 1e-3, (name, m)
    assert m["rms"] <= 2e-3, (name, m)
    assert m["peak_u"] <= 5.0, (name, m)
    assert m["chatter"] <= 0.15, (name, m)


@pytest.mark.parametrize("model", [1, 2], ids=["EFM", "LFM"])
@pytest.mark.parametrize("k", [14.0, 20.0, 28.0, 40.0, 56.0])
def test_stiffness_window(mrac, record_property, model, k):
    r = run(mrac, **TRACK, **Q16, fuzzyModel=model, k=k)
    m = metrics(r)
    report(record_property, f"model{model}_k{k:g}", m)
    assert_bars(m, f"k={k}")
    assert_identified(r, f"model{model}_k{k:g}", k, I_TRUE, J_TRUE)
    assert np.all(r["lumpedWeight"] == 1.0), "the standstill fade touched a tracking run"


def assert_identified(r, name, k, i, j, early_tol=0.05, late_tol=0.05):
    """Every identified parameter within `early_tol` of the plant's value at 5 s and `late_tol` at
    the end (default 5 %). Off the nominal inertias the prior weight pulls IEstimate toward Ihat as
    the spring band quietens (docs/formulation.md §7d); there the bars are 10 % (the observer's
    tolerance) and 15 %."""
    for t, tol in ((5.0, early_tol), (float(r["time"][-1]), late_tol)):
        for var, true in (("kEstimate", k), ("IEstimate", i), ("JEstimate", j)):
            got = float(np.interp(t, r["time"], r[var]))
            print(f"[robust] {name}: {var} at {t:g} s {got:.6g} ({(got - true) / true:+.2e} relative)")
            assert abs(got - true) <= tol * true, f"{name}: {var} {got} at {t} s, true {true}"
        tau = float(np.interp(t, r["time"], r["tauCoulombEstimate"]))
        print(f"[robust] {name}: tauCoulombEstimate at {t:g} s {tau:.3g} N.m (true 0)")
        assert 0.0 <= tau <= TAU_C_NONE, f"{name}: tauCoulombEstimate {tau} at {t} s, true 0"


@pytest.mark.parametrize(
    "i,j", [(0.021, 0.0052), (0.039, 0.0028), (0.021, 0.0028), (0.039, 0.0052)], ids=["I-J+", "I+J-", "I-J-", "I+J+"]
)
def test_inertias_30_percent_off(mrac, record_property, i, j):
    r = run(mrac, **TRACK, **Q16, I=i, J=j)
    m = metrics(r)
    report(record_property, f"I{i:g}_J{j:g}", m)
    assert_bars(m, f"I={i} J={j}")
    assert_identified(r, f"I{i:g}_J{j:g}", 31.0, i, j, early_tol=0.10, late_tol=0.15)


@pytest.mark.parametrize("k", [10.0, 80.0])
def test_no_divergence_at_the_ends(mrac, k):
    r = run(mrac, **TRACK, **Q16, k=k)  # raises on fmi2Discard / fmi2Error
    assert r["time"][-1] == pytest.approx(30.0)
    assert np.max(np.abs(r["x[1]"] - r["qd"])) < 0.1, "no loss of the arm"


@pytest.mark.parametrize("khat", [16.0, 60.0])
def test_a_wrong_khat(mrac, record_property, khat):
    m = metrics(run(mrac, **TRACK, **Q16, khat=khat))
    report(record_property, f"khat{khat:g}", m)
    assert_bars(m, f"khat={khat}")


def test_friction_on_both_sides(mrac, record_property):
    r = run(mrac, **TRACK, **Q16, bLink=0.02, bMotor=0.01, tauCoulomb=0.05)
    m = metrics(r)
    report(record_property, "friction", m)
    assert_bars(m, "friction")
    for t in (5.0, 30.0):
        tau = float(np.interp(t, r["time"], r["tauCoulombEstimate"]))
        print(f"[robust] friction: tauCoulombEstimate at {t:g} s {tau:.4g} N.m (true 0.05)")
        assert abs(tau - 0.05) <= 0.2 * 0.05, f"tauCoulombEstimate {tau} at {t} s, true 0.05"


@pytest.mark.parametrize("model", [1, 2], ids=["EFM", "LFM"])
def test_regulation_from_pi_over_6_starts_smoothly_and_settles(mrac, record_property, model):
    # default x0: at rest at pi/6, spring holding it
    r = fmpy.simulate_fmu(mrac, stop_time=10.0, output_interval=1e-3, output=["x[1]", "u", "lumpedWeight"],
                          start_values={"trajectory": 1, "fuzzyModel": model, **Q16})
    late = r["time"] >= 5.0
    peak, tail = float(np.max(np.abs(r["u"]))), float(np.max(np.abs(r["x[1]"][late])))
    name = "regulation" if model == 1 else "regulation_lfm"
    record_property(name, {"peak_u": peak, "max_abs_x1_after_5s": tail})
    print(f"[robust] {name} from pi/6: peak |u| {peak:.3g} N.m, max |x1| after 5 s {tail:.3g} rad")
    assert peak <= 5.0
    assert tail <= 1e-4
    assert np.all(r["lumpedWeight"][r["time"] >= 1.5] < 1e-3)


def test_a_hold_away_from_the_hanging_position_keeps_the_fast_terms(mrac):
    # At 0.04 rad the mass variation's share of d1 (Mamp g L sin q / I, about 2 rad/s^2) is larger
    # than what the rounding puts into it: the fade must not act there (docs/formulation.md §7h).
    r = fmpy.simulate_fmu(mrac, stop_time=5.0, output_interval=1e-3, output=["lumpedWeight"],
                          start_values={"trajectory": 3, "qdAmp": 0.04, "x0[1]": 0.0, "x0[3]": 0.0, **Q16})
    rise = float(r["time"][np.argmax(r["lumpedWeight"] == 1.0)])
    assert np.all(r["lumpedWeight"][r["time"] >= rise] == 1.0)


def test_exact_tachometers_declared_exact(mrac, record_property):
    q16_exact_tach = {**Q16, "velocityNoise": 0.0}
    m = metrics(run(mrac, **TRACK, **q16_exact_tach, useTachometers=True, tachometerNoise=0.0))
    report(record_property, "tachometers_exact", m)
    assert m["chatter"] <= 0.05
    assert m["rms_late"] <= 5e-4
