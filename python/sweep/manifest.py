"""A result folder that says how to reproduce itself, beside results.parquet:

- `spec.toml`: the spec as run (the file's own text; a spec given as a dict is written as TOML).
  `scripts/sweep DIR/spec.toml --out DIR` reruns it (and resumes: the run keys are the same);
- `provenance.json`: the FMUs (model identifier, GUID, SHA-256 of the `.fmu`, path), the
  project's `git describe --dirty`, and one entry per invocation that added runs: when, the
  command, where it ran (local / scheduler address / SLURM), Python and platform, the versions of
  the packages that ran it on the client (every pinned package of python/requirements.txt and
  python/constraints.txt that is installed) and on the scheduler and workers (Dask's own
  version report), and how many runs it added."""

from __future__ import annotations

import datetime as _dt
import json
import math
import platform
import re
import sys
from importlib import metadata
from pathlib import Path

SPEC = "spec.toml"
PROVENANCE = "provenance.json"
_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def toml_text(d: dict) -> str:
    """TOML for a spec dict: top-level values first, then one [table] per sub-table."""
    head = [f"{_key(k)} = {_value(v)}" for k, v in d.items() if not isinstance(v, dict)]
    out = "\n".join(head) + ("\n" if head else "")
    for k, v in d.items():
        if isinstance(v, dict):
            out += f"\n[{_key(k)}]\n" + "".join(f"{_key(n)} = {_value(x)}\n" for n, x in v.items())
    return out


def _key(k: str) -> str:
    return k if _BARE.match(k) else json.dumps(k)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {v!r} ({type(v).__name__}) as TOML")


def pinned_versions() -> dict[str, str]:
    """Installed versions of every package pinned in python/requirements.txt + constraints.txt."""
    root = Path(__file__).resolve().parents[1]
    names = []
    for f in ("requirements.txt", "constraints.txt"):
        p = root / f
        if p.is_file():
            for line in p.read_text().splitlines():
                line = line.split("#", 1)[0].strip()
                if "==" in line:
                    names.append(line.split("==", 1)[0].strip())
    out = {}
    for n in dict.fromkeys(names):
        try:
            out[n] = metadata.version(n)
        except metadata.PackageNotFoundError:
            pass
    return out


def fmus_of(plan) -> list[dict]:
    return [{"model": r.ident, "guid": r.guid, "sha256": r.sha256, "path": r.path} for r in plan.fmus]


def write_spec(spec, out: Path):
    text = spec.source_text if spec.source_text is not None else toml_text(spec.source)
    (Path(out) / SPEC).write_text(text)


def record(out: Path, plan, commit: str, where: str, added: int, cluster_versions: dict | None,
           started: _dt.datetime, packages: dict | None = None):
    """Append this invocation to provenance.json; `fmus` and `commit` at the top are those of the
    latest invocation (each invocation keeps its own, and each row its GUID and commit)."""
    p = Path(out) / PROVENANCE
    doc = json.loads(p.read_text()) if p.is_file() else {}
    doc["fmus"] = fmus_of(plan)
    doc["commit"] = commit
    doc.setdefault("invocations", []).append({
        "fmus": fmus_of(plan),
        "started": started.isoformat(timespec="seconds"),
        "finished": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "command": sys.argv,
        "where": where,
        "runs_added": added,
        "commit": commit,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "packages": pinned_versions() if packages is None else packages,
        "cluster_versions": cluster_versions,
    })
    tmp = p.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=1, sort_keys=False, default=str) + "\n")
    tmp.replace(p)


def other_fmus(out: Path, plan) -> list[str]:
    """The FMUs whose bytes differ from those the folder's last invocation ran (a resume on
    rebuilt FMUs mixes two builds in one folder: said, not refused)."""
    p = Path(out) / PROVENANCE
    if not p.is_file():
        return []
    try:
        before = {f["model"]: f["sha256"] for f in json.loads(p.read_text()).get("fmus", [])}
    except (ValueError, KeyError, TypeError):
        return []
    return [r.ident for r in plan.fmus if before.get(r.ident, r.sha256) != r.sha256]
