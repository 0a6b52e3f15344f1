"""The README's figure of issue 21: three plants, one controller method, side by side.

Writes docs/figures/three_plants.png with three panels, each the tracking error x[1] - qd of the
true angle against time, adaptive gains and fixed gains (adaptive = false):

1. the flexible-joint arm: the closed-loop FMU FlexibleJointMrac with its defaults (TsFuzzyMrac,
   true k = 31, controller k^ = 28, M(t) = 0.2687 + 0.15 sin 3 pi t, from rest at pi/6, qd =
   0.5 sin t, 30 s) and 16-bit encoders on both angles plus 0.01 rad/s tachometer noise; RMS over
   5..30 s;
2. Pendulum with the controller generated from examples/ts/pendulum.toml (PendulumTs), 16-bit
   encoder, qd = 0.5 sin t, 6 s; RMS over 1..6 s;
3. MotorPendulum with the controller generated from examples/ts/motor_pendulum.toml
   (MotorPendulumTs), the same.

The pendulum loops are run by tests/python/test_ts_pendulum_tracking.py's `run` (the loop the
tests assert, at the controller's period), so the numbers here are the tests' numbers.

Needs the FMUs: `cargo fmu && cargo fmu --ts-model examples/ts/pendulum.toml && cargo fmu
--ts-model examples/ts/motor_pendulum.toml`, then `.venv/bin/python python/three_plants_figure.py`.
"""

from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
FMU_DIR = REPO / "fmu"
OUT = REPO / "docs" / "figures" / "three_plants.png"
sys.path.insert(0, str(REPO / "tests" / "python"))

COUNTS_16 = 65536
ARM_SENSORS = {"linkEncoderCounts": COUNTS_16, "motorEncoderCounts": COUNTS_16,
               "velocityNoise": 0.01}
ARM_STOP, ARM_LATE = 30.0, 5.0
PEND_LATE = 1.0  # test_ts_pendulum_tracking's window: t >= 1 s of a 6 s run


def require_fmu(name: str) -> Path:
    path = FMU_DIR / f"{name}.fmu"
    if not path.is_file():
        sys.exit(f"{path} is missing: run `cargo fmu` first")
    return path


def arm(adaptive: bool) -> tuple[np.ndarray, np.ndarray, float, float]:
    """(t, x[1] - qd, RMS over t >= 5 s computed here, the FMU's own rmsErrorLate)."""
    import fmpy

    r = fmpy.simulate_fmu(str(require_fmu("FlexibleJointMrac")), stop_time=ARM_STOP,
                          output_interval=1e-3,
                          start_values={**ARM_SENSORS, "adaptive": adaptive},
                          output=["x[1]", "qd", "rmsErrorLate"])
    t, e = r["time"], r["x[1]"] - r["qd"]
    late = t >= ARM_LATE
    return t, e, math.sqrt(float(np.mean(e[late] ** 2))), float(r["rmsErrorLate"][-1])


def pendulum(plant: str, adaptive: bool, tmp: Path) -> tuple[np.ndarray, np.ndarray, float]:
    """(t, x[1] - qd at every controller sample, RMS over t >= 1 s) of the test's loop."""
    from test_ts_pendulum_tracking import EXAMPLES, PLANTS, run
    import tomllib

    h = tomllib.loads((EXAMPLES / PLANTS[plant][0]).read_text())["period"]
    rms, _, errs = run(require_fmu, tmp, plant, adaptive, {}, "a" if adaptive else "f")
    return np.arange(len(errs)) * h, errs, rms


def start_values(name: str, names: list[str]) -> str:
    import fmpy

    md = fmpy.read_model_description(str(require_fmu(name)))
    v = {x.name: x.start for x in md.modelVariables}
    return ", ".join(f"{n} = {float(v[n]):g}" for n in names)


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = []  # (title, parameters, {adaptive: (t, e, rms)}, RMS window, its start)
    runs = {a: arm(a) for a in (True, False)}
    for a, (_, _, rms, fmu_rms) in runs.items():
        print(f"[three plants] FlexibleJointMrac {'adaptive' if a else 'fixed'}: RMS "
              f"{rms:.3e} rad over {ARM_LATE:g}..{ARM_STOP:g} s (FMU rmsErrorLate {fmu_rms:.3e})")
    panels.append(("flexible-joint arm (FlexibleJointMrac, its TsFuzzyMrac)",
                   start_values("FlexibleJointMrac", ["k", "khat", "I", "J", "M0", "Mamp"])
                   + ", Mfreq = 3π\n16-bit encoders, σv = 0.01 rad/s",
                   {a: runs[a][:3] for a in runs}, f"{ARM_LATE:g}–{ARM_STOP:g} s", ARM_LATE))
    with tempfile.TemporaryDirectory() as d:
        for plant, ctrl, params in (
                ("Pendulum", "PendulumTs", ["J", "b", "m", "l"]),
                ("MotorPendulum", "MotorPendulumTs", ["J", "b", "m", "l", "Ra", "La", "Kt"])):
            res = {}
            for a in (True, False):
                tmp = Path(d) / f"{plant}{a}"
                tmp.mkdir()
                res[a] = pendulum(plant, a, tmp)
                print(f"[three plants] {plant} + {ctrl} {'adaptive' if a else 'fixed'}: RMS "
                      f"{res[a][2]:.3e} rad over {PEND_LATE:g}..6 s")
            panels.append((f"{plant} + generated {ctrl}",
                           start_values(plant, params) + "\n16-bit encoder", res,
                           f"{PEND_LATE:g}–6 s", PEND_LATE))

    fig, axes = plt.subplots(1, 3, figsize=(16, 5.2), constrained_layout=True)
    for ax, (title, params, res, window, lo) in zip(axes, panels):
        for a, style in ((True, dict(color="C0", lw=0.8, label="adaptive")),
                         (False, dict(color="C3", lw=0.8, alpha=0.8, label="fixed gains"))):
            t, e, _ = res[a]
            ax.plot(t, e, **style)
        # the axis shows the band after the start; the initial transient runs off it
        late = max(float(np.max(np.abs(res[a][1][res[a][0] >= lo]))) for a in res)
        ax.set_ylim(-1.4 * late, 1.4 * late)
        ax.set_title(f"{title}\n{params}\nRMS {window}: adaptive {res[True][2]:.2e}, fixed "
                     f"{res[False][2]:.2e} rad", fontsize=9)
        ax.set_xlabel("time (s)")
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[0].set_ylabel("x[1] − qd (rad), true angle; start clipped")
    fig.suptitle("Tracking qd = 0.5 sin t under 16-bit encoders: adaptive vs fixed gains "
                 "(nominal plants)", fontsize=11)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT, dpi=110)
    print(f"[three plants] wrote {OUT.relative_to(REPO)}")


if __name__ == "__main__":
    main()
