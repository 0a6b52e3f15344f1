"""Executed floating-point operations per FMU step, counted from the binary: the cross-check of
the hand count in benches/flops.md.

    cargo build --release --example step_cost
    python3 benches/fp_ops.py TsFuzzyMrac [--steps 2000]

Runs `valgrind --tool=callgrind --dump-instr=yes` on target/release/examples/step_cost with N and
2N steps, joins each executed instruction address with its mnemonic from `objdump -d` of the same
binary, and prints per function and per step (the difference of the two runs over N): executed
instructions (Ir), f64 add/sub/mul/div lane-operations (a packed SSE2 instruction counts 2; the
release build targets baseline x86-64, so no FMA and nothing wider), divisions, and the calls
into libm (sin, cos, sincos) and to floor/ceil. Standard library only; needs valgrind and objdump.
Note that u64 <-> f64 conversions compile to subsd/subpd/addsd sequences and so are counted here,
though they are not arithmetic of the model.
"""

from __future__ import annotations

import argparse
import collections
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BINARY = ROOT / "target" / "release" / "examples" / "step_cost"
LANES = {"addsd": 1, "subsd": 1, "mulsd": 1, "divsd": 1, "addpd": 2, "subpd": 2, "mulpd": 2, "divpd": 2}
CALLEES = ("sin", "cos", "sincos", "floor", "ceil")
NAME_DEF = re.compile(r"^(ob|fl|fi|fe|fn|cob|cfi|cfl|cfn)=\((\d+)\)(?: (.*))?$")
KIND = {"cob": "ob", "cfi": "fl", "cfl": "fl", "fi": "fl", "fe": "fl", "cfn": "fn"}


def mnemonics(binary: Path) -> dict[int, str]:
    out = subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(binary)],
                         capture_output=True, text=True, check=True).stdout
    ops = {}
    for line in out.splitlines():
        m = re.match(r"^\s*([0-9a-f]+):\s+(\S+)", line)
        if m:
            ops[int(m.group(1), 16)] = m.group(2)
    return ops


def callee_name(name: str) -> str | None:
    base = name.split("@")[0].strip("_")
    for c in CALLEES:
        if base in (c, f"{c}_fma", f"{c}_avx2", f"{c}_sse2"):
            return c
    return None


def profile(path: Path, binary_name: str):
    """Self Ir per (function, address) in the binary, and call counts (caller, libm callee)."""
    names: dict[tuple[str, str], str] = {}
    ob = fn = cfn = None
    cost: collections.Counter = collections.Counter()
    calls: collections.Counter = collections.Counter()
    last = 0
    call_line = False
    for line in path.open():
        m = NAME_DEF.match(line.rstrip("\n"))
        if m:
            key, idx, name = m.groups()
            kind = KIND.get(key, key)
            if name is not None:
                names[(kind, idx)] = name
            if key == "ob":
                ob = names.get(("ob", idx), "")
            elif key == "fn":
                fn = names.get(("fn", idx), "")
            elif key == "cfn":
                cfn = names.get(("fn", idx), "")
            continue
        if line.startswith("calls="):
            count = int(line.split()[0][6:])
            target = callee_name(cfn or "")
            if target and ob and ob.endswith(binary_name):
                calls[(fn, target)] += count
            call_line = True
            continue
        if not line or line[0] not in "0123456789+-*":
            continue
        parts = line.split()
        a = parts[0]
        if a.startswith("0x"):
            addr = int(a, 16)
        elif a[0] in "+-":
            step = int(a[1:], 16) if a[1:].startswith("0x") else int(a[1:])
            addr = last + step if a[0] == "+" else last - step
        elif a == "*":
            addr = last
        else:
            addr = int(a)
        last = addr
        if call_line:  # inclusive cost of the call just listed, not this function's own
            call_line = False
            continue
        if ob and len(parts) >= 3:
            own = ob.endswith(binary_name)
            cost[(fn if own else f"[{Path(ob).name}] {fn}", addr if own else -1)] += int(parts[2])
    return cost, calls


def run(model: str, steps: int, workdir: Path) -> Path:
    out = workdir / f"callgrind.{model}.{steps}"
    subprocess.run(["valgrind", "--tool=callgrind", "--dump-instr=yes", f"--callgrind-out-file={out}",
                    str(BINARY), str(steps), model], check=True, capture_output=True)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model", help="FlexibleJoint, TsFuzzyMrac or FlexibleJointMrac")
    ap.add_argument("--steps", type=int, default=2000, help="N (the second run has 2N steps)")
    args = ap.parse_args()
    if not BINARY.exists():
        print(f"{BINARY} missing: cargo build --release --example step_cost", file=sys.stderr)
        return 1
    ops = mnemonics(BINARY)
    n = args.steps
    with tempfile.TemporaryDirectory() as tmp:
        (c1, k1), (c2, k2) = (profile(run(args.model, s, Path(tmp)), BINARY.name) for s in (n, 2 * n))
    per_fn: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    for sign, cost in ((-1, c1), (1, c2)):
        for (fn, addr), ir in cost.items():
            row = per_fn[fn]
            row["ir"] += sign * ir
            op = ops.get(addr, "")
            if op in LANES:
                row["flops"] += sign * LANES[op] * ir
                if op.startswith("div"):
                    row["div"] += sign * LANES[op] * ir
    for sign, calls in ((-1, k1), (1, k2)):
        for (fn, callee), count in calls.items():
            per_fn[fn][callee] += sign * count
    total: collections.Counter = collections.Counter()
    print(f"{args.model}: per step (runs of {n} and {2 * n} steps)")
    print(f"{'Ir':>8} {'flops':>7} {'div':>5}  libm/floor/ceil calls  function")
    for fn, row in sorted(per_fn.items(), key=lambda kv: -kv[1]["ir"]):
        if abs(row["ir"]) < 0.5 * n:
            continue
        for k, v in row.items():
            total[k] += v
        called = " ".join(f"{c}={row[c] / n:g}" for c in CALLEES if row[c])
        print(f"{row['ir'] / n:8.1f} {row['flops'] / n:7.1f} {row['div'] / n:5.1f}  {called:21}  {fn[:100]}")
    called = " ".join(f"{c}={total[c] / n:g}" for c in CALLEES if total[c])
    print(f"{total['ir'] / n:8.1f} {total['flops'] / n:7.1f} {total['div'] / n:5.1f}  {called:21}  TOTAL")
    return 0


if __name__ == "__main__":
    sys.exit(main())
