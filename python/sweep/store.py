"""results.parquet, written incrementally and never losing a finished run.

Every row is appended (and flushed) to DIR/results.journal.jsonl the moment it arrives; every
few seconds, and at the end, all rows are rewritten to DIR/results.parquet atomically (temporary
file + rename), so the parquet file is always complete and readable. Reading takes the union of
both, one row per run index, so a sweep killed at any point resumes from exactly what finished."""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

PARQUET = "results.parquet"
JOURNAL = "results.journal.jsonl"


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else v
    return v


class Store:
    def __init__(self, out_dir: Path, flush_every_s: float = 2.0):
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.rows: dict[int, dict] = {}
        self._last_flush = time.monotonic()
        self._dirty = False
        self.flush_every_s = flush_every_s
        self._load()
        self._journal = open(self.dir / JOURNAL, "a", encoding="utf-8")

    def _load(self):
        p = self.dir / PARQUET
        if p.is_file():
            for r in pq.read_table(p).to_pylist():
                self.rows[int(r["run"])] = r
        j = self.dir / JOURNAL
        if j.is_file():
            for line in j.read_text(encoding="utf-8").splitlines():
                try:
                    r = json.loads(line)
                except json.JSONDecodeError:
                    continue  # a line cut by a kill: that run is simply redone
                self.rows.setdefault(int(r["run"]), r)

    def done_keys(self) -> dict[int, str]:
        return {i: r.get("run_key") for i, r in self.rows.items()}

    def add(self, row: dict):
        """Record a finished run (the first row of a run index wins: exactly once)."""
        return bool(self.add_many([row]))

    def add_many(self, rows: list[dict]) -> list[dict]:
        """Record finished runs (a task's), one journal write for all; the rows that were new
        (the first row of a run index wins: exactly once)."""
        new = []
        for row in rows:
            i = int(row["run"])
            if i not in self.rows:
                self.rows[i] = row
                new.append(row)
        if not new:
            return new
        self._journal.write("".join(json.dumps({k: _clean(v) for k, v in r.items()}) + "\n" for r in new))
        self._journal.flush()
        self._dirty = True
        if time.monotonic() - self._last_flush > self.flush_every_s:
            self.flush()
        return new

    def table(self) -> pa.Table:
        rows = [self.rows[i] for i in sorted(self.rows)]
        cols: dict[str, list] = {}
        for r in rows:
            for k in r:
                cols.setdefault(k, None)
        data = {k: [r.get(k) for r in rows] for k in cols}
        return pa.table(data)

    def flush(self):
        if not self._dirty and (self.dir / PARQUET).is_file():
            return
        tmp = self.dir / (PARQUET + ".tmp")
        pq.write_table(self.table(), tmp)
        os.replace(tmp, self.dir / PARQUET)
        self._dirty = False
        self._last_flush = time.monotonic()

    def close(self, complete: bool):
        """Final parquet; the journal goes once the parquet holds everything."""
        self.flush()
        self._journal.close()
        if complete:
            (self.dir / JOURNAL).unlink(missing_ok=True)


def read(out_dir: Path) -> list[dict]:
    """All rows of a sweep directory (parquet + journal), sorted by run index."""
    s = Store.__new__(Store)
    s.dir, s.rows = Path(out_dir), {}
    s._load()
    return [s.rows[i] for i in sorted(s.rows)]
