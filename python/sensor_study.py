"""The main job's sensors section: the controller on measured signals instead of exact states.

Every run is the closed-loop FMU FlexibleJointMrac under fmpy (1 ms output interval = the control
period), nominal plant (k = 31, M(t) = 0.2687 + 0.15 sin 3πt), controller k̂ = 28, qd = 0.5 sin t
from rest at 0, 30 s. Sensor cases: exact; both angles rounded to a 16-bit encoder with tachometer
noise σv on both velocities; velocities by differencing the 16-bit angles. Designs: the original
formulation (backward differences, ω0 = 20, γ̄ = 100, unnormalised) and the default (ESO, ω0 = 40,
γ̄ = 300, normalised), each adaptive, fixed-gain, and fixed-gain with the ESO's disturbance
compensation (the honest comparison: a well-estimated fixed controller).

``run(fmu_dir, results_dir)`` writes ``sensors.md``, ``sensors_torque.png`` and
``sensors_estimates.png`` and returns the markdown.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

COUNTS_16 = 65536
SENSOR_CASES = {
    "exact": {},
    "16-bit angles": {"linkEncoderCounts": COUNTS_16, "motorEncoderCounts": COUNTS_16},
    "16-bit + σv 1e-3": {"linkEncoderCounts": COUNTS_16, "motorEncoderCounts": COUNTS_16, "velocityNoise": 1e-3},
    "16-bit + σv 1e-2": {"linkEncoderCounts": COUNTS_16, "motorEncoderCounts": COUNTS_16, "velocityNoise": 1e-2},
    "16-bit + σv 5e-2": {"linkEncoderCounts": COUNTS_16, "motorEncoderCounts": COUNTS_16, "velocityNoise": 5e-2},
    "v by differencing 16-bit": {"linkEncoderCounts": COUNTS_16, "motorEncoderCounts": COUNTS_16, "velocitySensor": 2},
}
#: The original formulation, kept selectable as the comparison.
ORIGINAL = {"estimator": 2, "omega0": 20.0, "gammaBar": 100.0, "normalized": False, "startupTime": 0.0}
#: The previous default: the ESO on the link encoder alone.
ESO = {"estimator": 1, "omega0": 40.0, "gammaBar": 300.0, "normalized": True, "startupTime": 0.0}
#: The default design (the FMU's defaults, written out so the table does not depend on them):
#: observers on both encoders, stiffness identified, lumped link term compensated.
DEFAULT = {"estimator": 3, "omega0": 40.0, "gammaBar": 300.0, "normalized": True}
DESIGNS = {
    "differencing, ω0 20 (original)": ORIGINAL,
    "ESO, ω0 40 (previous default)": ESO,
    "encoders + identified k, ω0 40 (default)": DEFAULT,
}
VARIANTS = {
    "adaptive": {"adaptive": True},
    "adaptive + f̂ comp.": {"adaptive": True, "disturbanceCompensation": True},
    "fixed PDC": {"adaptive": False},
    "fixed PDC + f̂ comp.": {"adaptive": False, "disturbanceCompensation": True},
}
TRACKING = {"trajectory": 2, "x0[1]": 0.0, "x0[3]": 0.0}
STEP = 1e-3
STOP = 30.0
#: The acceptance bars of the accurate design.
BARS = {"rms_late": 1e-3, "rms": 2e-3, "peak_u": 5.0, "chatter": 0.15}


def simulate(fmu: Path, start: dict, stop: float = STOP, output=("x[1]", "qd", "u")) -> dict:
    import fmpy

    r = fmpy.simulate_fmu(str(fmu), stop_time=stop, output_interval=STEP, start_values=start,
                          output=list(output))
    return {n: np.asarray(r[n]) for n in r.dtype.names}


def metrics(r: dict) -> dict:
    t, e, u = r["time"], r["x[1]"] - r["qd"], r["u"]
    late = t >= 5.0
    # row k holds the torque of the sample at t_{k-1}; row 0 is the initial output (no sample yet)
    du = np.diff(u[1:])
    return {
        "rms": float(np.sqrt(np.mean(e**2))),
        "rms_late": float(np.sqrt(np.mean(e[late] ** 2))),
        "peak_u": float(np.max(np.abs(u))),
        "chatter": float(np.std(du)),
    }


def within_bars(m: dict) -> bool:
    return all(m[k] <= v for k, v in BARS.items())


def run_case(fmu: Path, design: dict, variant: dict, sensors: dict, extra: dict | None = None) -> dict:
    start = {**TRACKING, **design, **variant, **sensors, **(extra or {})}
    try:
        return metrics(simulate(fmu, start))
    except Exception as exc:  # fmi2Discard/Error: report, do not stop the study
        return {"error": str(exc)}


def stiffness_window(fmu: Path, design: dict, ks, sensors: dict, bars: dict) -> tuple[float, float] | None:
    """Largest contiguous range of true k around k = 31 for which the run stays within ``bars``."""
    ok = {}
    for k in ks:
        m = run_case(fmu, design, VARIANTS["adaptive"], sensors, {"k": float(k)})
        ok[k] = "error" not in m and all(m[n] <= v for n, v in bars.items())
    ks = sorted(ks)
    if not ok.get(31.0):
        return None
    i = ks.index(31.0)
    lo = hi = i
    while lo > 0 and ok[ks[lo - 1]]:
        lo -= 1
    while hi < len(ks) - 1 and ok[ks[hi + 1]]:
        hi += 1
    return ks[lo], ks[hi]


def fmt(v: float) -> str:
    return f"{v:.3g}"


def sensor_table(fmu: Path) -> tuple[str, dict]:
    head = "| design | model | controller | sensors | RMS(x1-qd) 0-30 s [rad] | RMS 5-30 s [rad] | peak abs(u) [N.m] | std of u[k]-u[k-1] [N.m] | within bars |"
    lines = [head, "|" + "---|" * 9]
    all_m = {}
    for dname, design in DESIGNS.items():
        for model in ("EFM", "LFM"):
            for vname, variant in VARIANTS.items():
                if variant.get("disturbanceCompensation") and design["estimator"] != 1:
                    continue  # f̂ of the ESO; none with differencing, always on with the encoders
                for sname, sensors in SENSOR_CASES.items():
                    m = run_case(fmu, {**design, "fuzzyModel": 1 if model == "EFM" else 2}, variant, sensors)
                    all_m[(dname, model, vname, sname)] = m
                    if "error" in m:
                        lines.append(f"| {dname} | {model} | {vname} | {sname} | failed: {m['error'][:50]} | | | | no |")
                        continue
                    lines.append(f"| {dname} | {model} | {vname} | {sname} | {fmt(m['rms'])} | {fmt(m['rms_late'])} | "
                                 f"{fmt(m['peak_u'])} | {fmt(m['chatter'])} | {'yes' if within_bars(m) else 'no'} |")
    return "\n".join(lines), all_m


def plots(fmu: Path, results: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    noisy = SENSOR_CASES["16-bit + σv 1e-2"]
    fig, axes = plt.subplots(len(DESIGNS), 1, figsize=(8, 8), sharex=True)
    for ax, (dname, design) in zip(axes, DESIGNS.items()):
        r = simulate(fmu, {**TRACKING, **design, **noisy}, stop=5.0)
        ax.plot(r["time"], r["u"], lw=0.5)
        ax.set(title=f"Torque, 16-bit angles + σv = 1e-2 rad/s: {dname}", ylabel="u [N.m]")
        ax.grid(True)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(results / "sensors_torque.png", dpi=110)
    plt.close(fig)

    out = ("x[1]", "x[2]", "x[3]", "x[4]", "M", "zHat[3]", "zHat[4]", "qd", "u")
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
    for col, (dname, design) in enumerate((("encoders (default)", DEFAULT), ("backward differences", ORIGINAL))):
        r = simulate(fmu, {**TRACKING, **design, **noisy}, stop=3.0, output=out)
        true3, true4 = true_link_derivatives(r)
        # row k's estimate belongs to the sample at t_{k-1}: compare with the true values there
        t = r["time"][:-1]
        shown = (t >= 1.0) & (t <= 2.0)
        for row, (est, tru, name, unit) in enumerate(((r["zHat[3]"][1:], true3[:-1], "acceleration", "rad/s²"),
                                                      (r["zHat[4]"][1:], true4[:-1], "jerk", "rad/s³"))):
            ax = axes[row, col]
            err = float(np.sqrt(np.mean((est[t >= 1.0] - tru[t >= 1.0]) ** 2)))
            ax.plot(t[shown], est[shown], lw=0.6, color="tab:orange" if col else "tab:blue", label="estimate")
            ax.plot(t[shown], tru[shown], "k", lw=1.4, label=f"true link {name}")
            ax.set(title=f"{dname}: {name}, RMS error {err:.3g} {unit}", ylabel=unit)
            ax.legend(fontsize=8, loc="upper right")
            ax.grid(True)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle("Link-side coordinates the law uses, 16-bit angles + σv = 1e-2 rad/s (tracking 0.5 sin t)")
    fig.tight_layout()
    fig.savefig(results / "sensors_estimates.png", dpi=110)
    plt.close(fig)


def true_link_derivatives(r: dict, I=0.03, L=1.0, g=9.8, k=31.0, mamp=0.15, mfreq=3.0 * math.pi):
    """q̈1 and q⃛1 of the plant from its true state and M(t) (Eq. 27 and its time derivative)."""
    x1, x2, x3, x4, m, t = r["x[1]"], r["x[2]"], r["x[3]"], r["x[4]"], r["M"], r["time"]
    mdot = mamp * mfreq * np.cos(mfreq * t)
    acc = (-m * g * L * np.sin(x1) - k * (x1 - x3)) / I
    jerk = (-mdot * g * L * np.sin(x1) - m * g * L * np.cos(x1) * x2 - k * (x2 - x4)) / I
    return acc, jerk


def run(fmu_dir: Path, results: Path) -> str:
    fmu = fmu_dir / "FlexibleJointMrac.fmu"
    results.mkdir(exist_ok=True)
    table, _ = sensor_table(fmu)
    noisy = SENSOR_CASES["16-bit + σv 1e-2"]
    ks = [float(k) for k in (15, 18, 20, 22, 24, 25, 26, 27, 28, 29, 30, 31, 33, 35, 37, 38, 39, 40, 41, 42, 45, 50, 55, 60)]
    win_default = stiffness_window(fmu, DEFAULT, ks, noisy, BARS)
    loose = {"rms_late": 0.02, "peak_u": 5.0}
    win_default_loose = stiffness_window(fmu, DEFAULT, ks, noisy, loose)
    win_eso = stiffness_window(fmu, ESO, ks, noisy, BARS)
    win_eso_loose = stiffness_window(fmu, ESO, ks, noisy, loose)
    conservative = {**ESO, "omega0": 20.0, "gammaBar": 100.0, "normalized": False}
    win_cons = stiffness_window(fmu, conservative, ks, noisy, BARS)
    win_cons_loose = stiffness_window(fmu, conservative, ks, noisy, loose)

    def w(x):
        return "none (k = 31 itself fails)" if x is None else f"k ∈ [{x[0]:g}, {x[1]:g}] N·m/rad"

    windows = (
        "Stiffness window (true k swept over " + ", ".join(f"{k:g}" for k in ks) + "; k̂ = 28, esoStiffness = 40; "
        "16-bit angles + σv = 1e-2 rad/s; adaptive EFM; tracking 0.5 sin t, 30 s):\n\n"
        "| design | within the accuracy bars (RMS 5-30 s ≤ 1e-3, 0-30 s ≤ 2e-3, peak ≤ 5, chatter ≤ 0.15) | tracking (RMS 5-30 s ≤ 0.02, peak ≤ 5) |\n"
        "|---|---|---|\n"
        f"| encoders + identified k, ω0 40, γ̄ 300 (default) | {w(win_default)} | {w(win_default_loose)} |\n"
        f"| ESO, ω0 40, normalised γ̄ 300 (previous default) | {w(win_eso)} | {w(win_eso_loose)} |\n"
        f"| ESO, ω0 20, γ̄ 100 (conservative) | {w(win_cons)} | {w(win_cons_loose)} |\n"
    )
    plots(fmu, results)
    md = (
        "## Sensors\n\n"
        "Closed-loop FMU, nominal plant, qd = 0.5 sin t from rest at 0, 30 s, 1 ms. 16-bit = both angles rounded "
        "to 2π/65536 rad; σv = tachometer noise on both velocities (seed 1). Bars: RMS 5-30 s ≤ 1e-3 rad, "
        "0-30 s ≤ 2e-3 rad, peak ≤ 5 N·m, std of the per-sample torque change ≤ 0.15 N·m.\n\n"
        + table + "\n\n" + windows
    )
    (results / "sensors.md").write_text("# " + md.lstrip("# ") + "\n")
    return md
