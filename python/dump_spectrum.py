"""Largest spectral lines of the tracking error in a design_probe dump (development tool).

    PROBE_DUMP=/tmp/run.txt cargo run --release --example design_probe -- exact k=31
    .venv/bin/python python/dump_spectrum.py /tmp/run.txt [--from 5] [--lines 6]

design_probe writes one row per sample: t, y1, y2, u, x1, x2, x3, x4, qd (several runs append one
after another; only the last 30 s or the last run's rows matter, so pass the dump of one run). Prints
the RMS and maximum of x1 - qd from --from seconds on and the --lines largest lines of its Hann-windowed
amplitude spectrum.
"""

from __future__ import annotations

import argparse

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("dump")
    ap.add_argument("--from", dest="start", type=float, default=5.0)
    ap.add_argument("--lines", type=int, default=6)
    a = ap.parse_args()
    d = np.loadtxt(a.dump)
    # a dump of several runs: keep the last one (time restarts at 0)
    starts = np.flatnonzero(d[:, 0] == 0.0)
    d = d[starts[-1]:]
    t, e = d[:, 0], d[:, 4] - d[:, 8]
    e = e[t >= a.start]
    h = float(t[1] - t[0])
    win = np.hanning(len(e))
    amp = np.abs(np.fft.rfft((e - e.mean()) * win)) * 2.0 / win.sum()
    w = 2.0 * np.pi * np.fft.rfftfreq(len(e), h)
    print(f"from {a.start} s: rms {np.sqrt(np.mean(e**2)):.3e} rad, max {np.max(np.abs(e)):.3e} rad")
    for i in sorted(np.argsort(amp)[::-1][: a.lines]):
        print(f"  {w[i]:8.2f} rad/s  amplitude {amp[i]:.3e} rad")


if __name__ == "__main__":
    main()
