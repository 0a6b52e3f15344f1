"""The main job: the paper's scenarios through fmpy, two ways.

1. The closed-loop FMU FlexibleJointMrac (plant + controller + trajectory in one FMU).
2. The controller FMU TsFuzzyMrac coupled to the plant FMU FlexibleJoint by a Python master
   (fmpy.fmi2.FMU2Slave, controller first, then plant, 1 ms).

Both run on the FMI 2.0 archives (fmu/) and again on the FMI 3.0 archives (fmu/fmi3/, the same
model code; fmpy.fmi3.FMU3Slave in the master), and every output of the two standards is
compared (max |difference|, 0 when they agree bit for bit).

Writes results/*.png (analogues of the paper's Figs. 3-8, torque and gains) and
results/metrics.md, and prints the metrics table. Run through `scripts/main`.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

import fmpy  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from cosim import run_two_fmu  # noqa: E402
import fmi3_names  # noqa: E402
import sensor_study  # noqa: E402

FMU = ROOT / "fmu"
#: The archives of each standard (same library, same model code).
ARCHIVES = {"2": FMU, "3": FMU / "fmi3"}
RESULTS = ROOT / "results"
STEP = 1e-3
GAINS = [f"K[{j},{i}]" for j in (1, 2, 3) for i in (1, 2, 3, 4)] + [f"Lg[{j}]" for j in (1, 2, 3)]
#: What the main job records of the closed loop (FMI 2.0 names; arrays of an FMI 3.0 archive
#: are recorded whole and split back into these names).
OUTPUTS = ["x[1]", "qd", "u", "e1", "V"] + GAINS
REST_AT_ZERO = {"x0[1]": 0.0, "x0[3]": 0.0}
#: The designs compared: the FMU's default and the original working formulation.
DESIGNS = {"": {}, "original ": sensor_study.ORIGINAL}


@dataclass
class Scenario:
    name: str
    task: str  # "regulation" or "tracking"
    model: str  # "EFM" or "LFM"
    adaptive: bool
    stop: float = 30.0
    controller: dict = field(default_factory=dict)
    plant: dict = field(default_factory=dict)
    note: str = ""

    def controller_start(self) -> dict:
        return {"fuzzyModel": 1 if self.model == "EFM" else 2, "adaptive": self.adaptive, **self.controller}

    def closed_loop_start(self) -> dict:
        """Start values of the closed-loop FMU FlexibleJointMrac (FMI 2.0 names)."""
        return {**self.controller_start(), **self.plant, "trajectory": 1 if self.task == "regulation" else 2}

    def trajectory(self):
        return ("regulation",) if self.task == "regulation" else ("sine", 0.5, 1.0)


def scenarios() -> list[Scenario]:
    out = []
    for prefix, design in DESIGNS.items():
        for task in ("regulation", "tracking"):
            for model in ("EFM", "LFM"):
                for adaptive in (True, False):
                    # Regulation starts at rest at pi/6 (the paper); tracking at rest at 0 (from
                    # pi/6 the first second's transient dominates the RMS). Regulation starts the
                    # reference model at the measured state (referenceFromPlant), so x1 - xm1
                    # measures model following while the reference carries the arm to 0.
                    plant = {} if task == "regulation" else dict(REST_AT_ZERO)
                    controller = dict(design)
                    if task == "regulation":
                        controller["referenceFromPlant"] = True
                    name = f"{prefix}{task} {model} {'adaptive' if adaptive else 'fixed PDC'}"
                    out.append(Scenario(name, task, model, adaptive, plant=plant, controller=controller))
    out.append(Scenario("tracking EFM adaptive, from rest at pi/6", "tracking", "EFM", True,
                        note="start 0.52 rad off the trajectory"))
    out.append(Scenario("faithful: omega0 = 1 (Eq. 39), EFM adaptive", "regulation", "EFM", True,
                        controller={**sensor_study.ORIGINAL, "omega0": 1.0}, note="the paper's reference model"))
    return out


def closed_loop(s: Scenario, fmi: str = "2", output: list[str] | None = OUTPUTS,
                stop: float | None = None) -> dict:
    """The closed-loop FMU of one standard ("2" or "3") under fmpy.simulate_fmu: a dict of
    columns by FMI 2.0 name. ``output=None`` records every output; ``stop`` overrides s.stop."""
    path = str(ARCHIVES[fmi] / "FlexibleJointMrac.fmu")
    md = fmpy.read_model_description(path)
    start = s.closed_loop_start()
    try:
        r = fmpy.simulate_fmu(path, stop_time=stop or s.stop, output_interval=STEP,
                              start_values=fmi3_names.start_values(md, start),
                              output=None if output is None else fmi3_names.output_names(md, output))
        return fmi3_names.scalar_columns(r, md) | {"diverged": None}
    except Exception as exc:  # fmi2Discard / fmi3Discard: the loop diverged numerically
        return {"diverged": str(exc)}


def two_fmu(s: Scenario, fmi: str = "2", stop: float | None = None) -> dict:
    """Controller + plant FMUs of one standard coupled by cosim.run_two_fmu."""
    d = ARCHIVES[fmi]
    try:
        r = run_two_fmu(str(d / "FlexibleJoint.fmu"), str(d / "TsFuzzyMrac.fmu"), stop or s.stop, step=STEP,
                        trajectory=s.trajectory(), plant_start=s.plant, controller_start=s.controller_start())
        return dict(r) | {"diverged": None}
    except Exception as exc:
        return {"diverged": str(exc)}


def max_abs_difference(a: dict, b: dict) -> tuple[int, float]:
    """(number of columns, max |a - b| over all of them) of two runs with the same columns and
    rows; inf if the columns or lengths differ, or if only one of them diverged; (0, 0.0) if
    both diverged."""
    if a.get("diverged") or b.get("diverged"):
        return (0, 0.0) if a.get("diverged") and b.get("diverged") else (0, math.inf)
    cols = [k for k in a if k != "diverged"]
    if set(cols) != {k for k in b if k != "diverged"} or any(len(a[k]) != len(b[k]) for k in cols):
        return len(cols), math.inf
    d = 0.0
    for k in cols:
        x, y = np.asarray(a[k], dtype=float), np.asarray(b[k], dtype=float)
        if np.array_equal(x, y, equal_nan=True):
            continue
        same = (x == y) | (np.isnan(x) & np.isnan(y))
        gap = np.abs(x[~same] - y[~same])
        d = max(d, float(np.max(np.where(np.isnan(gap), math.inf, gap))))
    return len(cols), d


def rms(e: np.ndarray, t: np.ndarray, t1: float) -> float:
    m = t <= t1 + 1e-9
    return float(np.sqrt(np.mean(e[m] ** 2)))


def metrics(r: dict) -> dict:
    if r.get("diverged"):
        return {"diverged": r["diverged"]}
    t, e = r["time"], r["x[1]"] - r["qd"]
    theta = np.array([r[g] for g in GAINS if g in r])
    drift = float(np.linalg.norm(theta[:, -1] - theta[:, 0]) / np.linalg.norm(theta[:, 0]))
    big = np.max(np.abs(r["x[1]"])) > 1e3
    return {
        "rms10": rms(e, t, 10.0),
        "rms30": rms(e, t, 30.0),
        "final": float(abs(e[-1])),
        "rms_e1": float(np.sqrt(np.mean(r["e1"] ** 2))),
        "peak_u": float(np.max(np.abs(r["u"]))),
        "drift": drift,
        "diverged": "x1 grew beyond 1e3 rad" if big else None,
    }


def fmt(v: float) -> str:
    return f"{v:.3g}" if abs(v) < 1e4 else f"{v:.2e}"


def table(rows: list[tuple[Scenario, dict, float]]) -> str:
    head = ("| scenario | RMS(x1-qd) 0-10 s [rad] | RMS 0-30 s [rad] | final error [rad] | peak abs(u) [N.m] "
            "| RMS(x1-xm1) 0-30 s [rad] | gain change ‖θ(T)-θ(0)‖/‖θ(0)‖ | two-FMU vs closed loop, max abs(dx1) [rad] |")
    lines = [head, "|" + "---|" * 8]
    for s, m, diff in rows:
        if m.get("diverged") and "rms10" not in m:
            lines.append(f"| {s.name} | diverged: {m['diverged'][:60]} | | | | | | |")
            continue
        tag = f" ({m['diverged']})" if m.get("diverged") else ""
        lines.append(f"| {s.name}{tag} | {fmt(m['rms10'])} | {fmt(m['rms30'])} | {fmt(m['final'])} | "
                     f"{fmt(m['peak_u'])} | {fmt(m['rms_e1'])} | {fmt(m['drift'])} | {fmt(diff) if diff == diff else 'n/a'} |")
    return "\n".join(lines)


def fmi3_table(rows: list[tuple[Scenario, tuple, tuple | None]]) -> str:
    """One line per scenario: the FMI 3.0 runs against the FMI 2.0 runs, every column."""
    def cell(c):
        return "not run" if c is None else f"max abs(Δ) = {fmt(c[1]) if c[1] else 0} over {c[0]} columns"

    lines = ["## FMI 3.0 against FMI 2.0",
             "",
             "The same scenarios on the FMI 3.0 archives (`fmu/fmi3/`, same model code) under fmpy: the closed-loop "
             "FMU (every output) and the two-FMU loop of `python/cosim.py` (fmpy.fmi3.FMU3Slave, every recorded "
             "column), each against its FMI 2.0 run; 0 means bit for bit.",
             "",
             "| scenario | closed loop: FMI 3.0 vs FMI 2.0 | two-FMU loop: FMI 3.0 vs FMI 2.0 |",
             "|---|---|---|"]
    for s, cl, two in rows:
        lines.append(f"| {s.name} | {cell(cl)} | {cell(two)} |")
    return "\n".join(lines)


def plot(results: dict[str, dict]) -> None:
    RESULTS.mkdir(exist_ok=True)

    def get(name):
        r = results.get(name)
        return None if r is None or r.get("diverged") and "time" not in r else r

    figs = [
        ("fig3_regulation_efm.png", "Regulation using EFM", ["regulation EFM adaptive", "regulation EFM fixed PDC"]),
        ("fig4_regulation_lfm.png", "Regulation using LFM", ["regulation LFM adaptive", "regulation LFM fixed PDC"]),
        ("fig6_tracking_efm.png", "Tracking using EFM", ["tracking EFM adaptive", "tracking EFM fixed PDC"]),
        ("fig7_tracking_lfm.png", "Tracking using LFM", ["tracking LFM adaptive", "tracking LFM fixed PDC"]),
    ]
    for fname, title, names in figs:
        fig, ax = plt.subplots(figsize=(8, 4))
        ref = None
        for n, style in zip(names, ["-", "--"]):
            r = get(n)
            if r is not None:
                ax.plot(r["time"], r["x[1]"], style, label="x1, " + ("fixed PDC" if "fixed" in n else "adaptive"))
                ref = r
        if ref is not None:
            ax.plot(ref["time"], ref["qd"], ":", color="k", label="reference qd")
        ax.set(title=title, xlabel="t [s]", ylabel="link angle [rad]")
        if "Regulation" in title:
            ax.set_xlim(0.0, 2.0)  # the transient; afterwards x1 = 0 to round-off
        ax.legend()
        ax.grid(True)
        fig.tight_layout()
        fig.savefig(RESULTS / fname, dpi=110)
        plt.close(fig)
    for fname, title, task in [("fig5_regulation_error.png", "Regulation", "regulation"),
                               ("fig8_tracking_error.png", "Tracking", "tracking")]:
        # Top: x1 - qd (the paper's error plots); bottom: x1 - xm1, the model-following error that
        # adaptation acts on, with and without adaptation.
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for model, style in (("EFM", "-"), ("LFM", ":")):
            r = get(f"{task} {model} adaptive")
            if r is not None:
                axes[0].plot(r["time"], r["x[1]"] - r["qd"], style, label=model)
            for kind, lw in (("adaptive", 1.2), ("fixed PDC", 0.6)):
                r = get(f"{task} {model} {kind}")
                if r is not None:
                    axes[1].plot(r["time"], r["e1"], style, lw=lw, label=f"{model} {kind}")
        axes[0].set(title=f"{title} error x1 - qd (adaptive)", ylabel="error [rad]")
        axes[1].set(title="model-following error x1 - xm1", xlabel="t [s]", ylabel="error [rad]")
        if task == "tracking":
            axes[0].set_ylim(-0.06, 0.06)
            axes[1].set_ylim(-0.3, 0.3)
        else:
            axes[1].set_xlim(0.0, 2.0)
        for ax in axes:
            ax.legend(fontsize=8)
            ax.grid(True)
        fig.tight_layout()
        fig.savefig(RESULTS / fname, dpi=110)
        plt.close(fig)
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for ax, task in zip(axes, ("regulation", "tracking")):
        for n in (f"{task} EFM adaptive", f"{task} LFM adaptive", f"{task} EFM fixed PDC"):
            r = get(n)
            if r is not None:
                ax.plot(r["time"], r["u"], label=n, lw=0.8)
        ax.set(ylabel="u [N.m]", title=f"Torque, {task}")
        ax.legend(fontsize=8)
        ax.grid(True)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(RESULTS / "torque.png", dpi=110)
    plt.close(fig)
    r = get("tracking EFM adaptive")
    if r is not None:
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for g in GAINS[:4] + GAINS[4:8]:
            axes[0].plot(r["time"], r[g] / r[g][0], label=g, lw=0.8)
        axes[0].set(title="EFM tracking: gains relative to their initial values", ylabel="K(t)/K(0)")
        axes[0].legend(fontsize=7, ncol=4)
        for g in ("Lg[1]", "Lg[2]"):
            axes[1].plot(r["time"], r[g] / r[g][0], label=g)
        axes[1].set(xlabel="t [s]", ylabel="L(t)/L(0)")
        axes[1].legend()
        for ax in axes:
            ax.grid(True)
        fig.tight_layout()
        fig.savefig(RESULTS / "gains.png", dpi=110)
        plt.close(fig)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-two-fmu", action="store_true", help="skip the two-FMU co-simulation")
    ap.add_argument("--no-fmi3", action="store_true", help="skip the FMI 3.0 runs and their comparison")
    args = ap.parse_args()
    fmi3 = not args.no_fmi3 and (ARCHIVES["3"] / "FlexibleJointMrac.fmu").is_file()
    rows, results, fmi3_rows = [], {}, []
    all_s = scenarios()
    for i, s in enumerate(all_s, 1):
        t0 = time.perf_counter()
        # every output, so the FMI 3.0 run is compared on all of them
        r = closed_loop(s, output=None if fmi3 else OUTPUTS)
        m = metrics(r)
        diff = math.nan
        r2 = None
        if not args.no_two_fmu:
            r2 = two_fmu(s)
            if not r.get("diverged") and not r2.get("diverged"):
                n = min(len(r["time"]), len(r2["time"]))
                diff = float(np.max(np.abs(r["x[1]"][:n] - r2["x1"][:n])))
        if fmi3:
            cl = max_abs_difference(r, closed_loop(s, "3", output=None))
            two = max_abs_difference(r2, two_fmu(s, "3")) if r2 is not None else None
            fmi3_rows.append((s, cl, two))
        rows.append((s, m, diff))
        results[s.name] = r
        status = "diverged" if m.get("diverged") else f"RMS 0-30 s {m['rms30']:.4f} rad"
        print(f"[{i:2d}/{len(all_s)}] {s.name:48s} {status:28s} ({time.perf_counter() - t0:.1f} s)", flush=True)
    plot(results)
    md = table(rows)
    if fmi3_rows:
        md += "\n\n" + fmi3_table(fmi3_rows)
    RESULTS.mkdir(exist_ok=True)
    print("\nsensors section (closed-loop FMU, 30 s runs) ...", flush=True)
    t0 = time.perf_counter()
    sensors_md = sensor_study.run(FMU, RESULTS)
    print(f"sensors section done ({time.perf_counter() - t0:.1f} s)")
    (RESULTS / "metrics.md").write_text(
        "# Metrics of the paper's scenarios\n\n"
        "True plant k = 31, M(t) = 0.2687 + 0.15 sin 3πt, exact sensors; controller k̂ = 28, M̂ = 0.2687, "
        "σ = 0.1 s⁻¹, 1 ms sample period. Rows without a prefix: the default design (estimator 3: both encoders, "
        "stiffness and inertias identified online, lumped terms compensated, start-up blend over 1 s; ω0 = 40 rad/s, "
        "normalised, γ̄ = 300); rows 'original': backward differences, ω0 = 20 rad/s, γ̄ = 100, unnormalised, "
        "startupTime = 0; "
        "the faithful row: the original with ω0 = 1. Regulation from rest at π/6 to qd = 0; tracking of "
        "qd = 0.5 sin t from rest at 0. In the regulation rows the reference model starts at the measured state "
        "(referenceFromPlant = true), so RMS(x1 - xm1) is the model-following error. Closed-loop FMU under fmpy at a 1 ms output interval; the last "
        "column compares it with the controller FMU + plant FMU coupled by a Python master. Generated by "
        "`scripts/main`.\n\n" + md + "\n\n" + sensors_md + "\n")
    print()
    print(md)
    print()
    print(sensors_md)
    print(f"\nwrote {RESULTS / 'metrics.md'} and plots in {RESULTS}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
