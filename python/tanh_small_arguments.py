"""How often the C library's tanh(x) differs from x where the correctly rounded tanh is x
(|x| < 2⁻²⁷: the series' next term, x³/3, is under half the spacing of the doubles at x), the
figure behind the Coulomb shape's shortcut in src/control/stiffness_id.rs (docs/performance.md).
Python's math.tanh is the C library's (glibc on Linux).

    python python/tanh_small_arguments.py [--samples 200000] [--seed 1]

Prints, per band of binary exponents, how many of the random x (log-uniform in the band, either
sign) give tanh(x) != x, and the same over all bands below 2⁻²⁷.
"""

from __future__ import annotations

import argparse
import math
import random

BANDS = [(-60, -50), (-50, -40), (-40, -35), (-35, -30), (-30, -27)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=200_000, help="random x per band")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    total = differ = 0
    for lo, hi in BANDS:
        bad = 0
        for _ in range(a.samples):
            x = math.copysign(2.0 ** rng.uniform(lo, hi), rng.choice((1.0, -1.0)))
            bad += math.tanh(x) != x
        total += a.samples
        differ += bad
        print(f"2^{lo} <= |x| < 2^{hi}: tanh(x) != x for {bad} of {a.samples} ({bad / a.samples:.1%})")
    print(f"all bands: {differ} of {total} ({differ / total:.1%})")


if __name__ == "__main__":
    main()
