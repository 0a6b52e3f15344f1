"""Regulation and holds through the closed-loop FMU, with and without the standstill fade
(docs/formulation.md §7h): 16-bit encoders on both angles, 1e-2 rad/s tachometer noise, the paper's
arm (k = 31, M(t)), EFM unless --lfm.

    python python/standstill_holds.py [--fmu fmu/FlexibleJointMrac.fmu] [--lfm]
        [--bands 0.005,0] [--holds 0,0.001,0.004,0.04,0.3]

A hold of 0 is the regulation case (from rest at π/6 to 0, `trajectory = 1`); a hold q > 0 rises
from rest at 0 to q along the smooth step (`trajectory = 3`, qdAmp = q, qdRiseTime 2 s). Prints, per
hold and standstillBand, the maximum and RMS of |x1 − qd| after 5 s of a 10 s run and the largest
lumpedWeight after 5 s.
"""

from __future__ import annotations

import argparse

import fmpy
import numpy as np

Q16 = {"linkEncoderCounts": 65536, "motorEncoderCounts": 65536, "velocityNoise": 1e-2}


def run(fmu: str, hold: float, band: float, model: int) -> tuple[float, float, float]:
    start = {"standstillBand": band, "fuzzyModel": model, **Q16}
    if hold == 0.0:
        start["trajectory"] = 1
    else:
        start.update({"trajectory": 3, "qdAmp": hold, "x0[1]": 0.0, "x0[3]": 0.0})
    r = fmpy.simulate_fmu(fmu, stop_time=10.0, output_interval=1e-3, start_values=start,
                          output=["x[1]", "qd", "lumpedWeight"])
    late = r["time"] >= 5.0
    e = (r["x[1]"] - r["qd"])[late]
    return float(np.max(np.abs(e))), float(np.sqrt(np.mean(e**2))), float(np.max(r["lumpedWeight"][late]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", default="fmu/FlexibleJointMrac.fmu")
    ap.add_argument("--lfm", action="store_true", help="the LFM (fuzzyModel = 2)")
    ap.add_argument("--bands", default="0.005,0", help="standstillBand values, comma-separated")
    ap.add_argument("--holds", default="0,0.001,0.004,0.04,0.3", help="held angles (rad), 0 = regulation")
    a = ap.parse_args()
    bands = [float(b) for b in a.bands.split(",")]
    holds = [float(h) for h in a.holds.split(",")]
    print(f"| hold [rad] | " + " | ".join(f"standstillBand {b:g}: max, RMS after 5 s (weight)" for b in bands) + " |")
    print("|---|" + "---|" * len(bands))
    for h in holds:
        cells = []
        for b in bands:
            mx, rms, w = run(a.fmu, h, b, 2 if a.lfm else 1)
            cells.append(f"{mx:.3g}, {rms:.3g} ({w:.2g})")
        label = "0 (regulation from π/6)" if h == 0.0 else f"{h:g}"
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
