"""Plots and summary.md of a sweep directory.

Designs: the grid axes with few values (Booleans, Enumerations, any axis of <= 4 values) are
design choices (e.g. adaptive x fuzzyModel); every combination is one design. The two grid
axes with the most values (>= 5 each) are map axes: one heatmap of rms_late per design, side by
side, log colour scale, cells whose run diverged greyed and the divergence boundary drawn.
Random (Monte-Carlo) axes give one CDF of rms_late per design."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

MAP_MIN_VALUES = 5


def _label(var, value) -> str:
    if var is not None and var.type == "Enumeration":
        for k, v in var.items.items():
            if v == value:
                return f"{var.name}={k}"
    if isinstance(value, bool):
        return f"{var.name if var else '?'}={'on' if value else 'off'}"
    return f"{var.name if var else '?'}={value:.4g}" if isinstance(value, float) else f"{var.name}={value}"


def split_axes(spec):
    grid = spec.grid
    maps = [a for a, v in grid.items() if len(v) >= MAP_MIN_VALUES
            and spec.variables[a].type in ("Real", "Integer")]
    maps = sorted(maps, key=lambda a: -len(grid[a]))[:2]
    maps = [a for a in grid if a in maps]  # spec order: first axis is x
    designs = [a for a in grid if a not in maps]
    return maps, designs


def design_of(row, designs) -> tuple:
    return tuple(row.get(a) for a in designs)


def design_name(spec, designs, key) -> str:
    if not designs:
        return "all runs"
    return ", ".join(_label(spec.variables[a], v) for a, v in zip(designs, key))


def _finite(a):
    a = np.asarray([np.nan if x is None else x for x in a], dtype=float)
    return a[np.isfinite(a)]


def summary_rows(spec, rows):
    maps, designs = split_axes(spec)
    groups: dict = {}
    for r in rows:
        groups.setdefault(design_of(r, designs), []).append(r)
    out = []
    for key in sorted(groups, key=lambda k: tuple(map(repr, k))):
        g = groups[key]
        late = _finite([r["rms_late"] for r in g if not r["diverged"]])
        out.append({
            "design": design_name(spec, designs, key),
            "runs": len(g),
            "diverged": sum(bool(r["diverged"]) for r in g),
            "not_ok": sum(r["status"] != "ok" for r in g),
            "median_rms_late": float(np.median(late)) if late.size else math.nan,
            "p95_rms_late": float(np.percentile(late, 95)) if late.size else math.nan,
            "median_rms": float(np.median(_finite([r["rms"] for r in g if not r["diverged"]]))) if late.size else math.nan,
            "median_peak_u": float(np.median(_finite([r["peak_u"] for r in g]))) if g else math.nan,
            "median_chatter": float(np.median(_finite([r["chatter"] for r in g]))) if g else math.nan,
            "key": key,
        })
    return out


def comparisons(spec, rows):
    """For each Boolean design axis: at how many otherwise-equal points is `true` worse than
    `false` (higher rms_late, or diverged where the other did not)."""
    _, designs = split_axes(spec)
    res = []
    for a in designs:
        if spec.variables[a].type != "Boolean":
            continue
        others = [n for n in spec.swept if n != a]
        pair: dict = {}
        for r in rows:
            pair.setdefault(tuple(r.get(n) for n in others), {})[r.get(a)] = r
        worse = total = 0
        worse_pts = []
        for k, d in pair.items():
            if True in d and False in d:
                total += 1
                on, off = d[True], d[False]
                bad = (on["diverged"] and not off["diverged"]) or (
                    not on["diverged"] and not off["diverged"] and on["rms_late"] > off["rms_late"])
                if bad:
                    worse += 1
                    worse_pts.append(dict(zip(others, k)))
        res.append({"axis": a, "worse": worse, "total": total, "points": worse_pts})
    return res


def write(spec, rows, out_dir: Path):
    out_dir = Path(out_dir)
    if not rows:
        return
    import matplotlib

    matplotlib.use("Agg")
    figures = []
    maps, designs = split_axes(spec)
    if len(maps) == 2:
        figures.append(_heatmaps(spec, rows, maps, designs, out_dir))
    if spec.random:
        figures.append(_cdf(spec, rows, designs, out_dir))
    _summary(spec, rows, out_dir, figures)


def _heatmaps(spec, rows, maps, designs, out_dir):
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    ax_x, ax_y = maps
    xs, ys = spec.grid[ax_x], spec.grid[ax_y]
    groups: dict = {}
    for r in rows:
        groups.setdefault(design_of(r, designs), []).append(r)
    keys = sorted(groups, key=lambda k: tuple(map(repr, k)))
    ncol = len(spec.grid[designs[-1]]) if designs else 1
    nrow = math.ceil(len(keys) / ncol)
    vals = _finite([r["rms_late"] for r in rows if not r["diverged"]])
    vals = vals[vals > 0]
    norm = LogNorm(vmin=vals.min(), vmax=vals.max()) if vals.size else None
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, 3.9 * nrow), squeeze=False,
                             constrained_layout=True)
    im = None
    for idx, key in enumerate(keys):
        ax = axes[idx // ncol][idx % ncol]
        z = np.full((len(ys), len(xs)), np.nan)
        div = np.zeros((len(ys), len(xs)))
        cnt = np.zeros((len(ys), len(xs)))
        acc: dict = {}
        for r in groups[key]:
            i, j = ys.index(r[ax_y]), xs.index(r[ax_x])
            cnt[i, j] += 1
            div[i, j] += bool(r["diverged"])
            if not r["diverged"] and r["rms_late"] is not None and r["rms_late"] > 0:
                acc.setdefault((i, j), []).append(r["rms_late"])
        for (i, j), v in acc.items():
            z[i, j] = np.median(v)
        frac = np.divide(div, cnt, out=np.zeros_like(div), where=cnt > 0)
        z[frac >= 0.5] = np.nan
        ax.set_facecolor("0.55")  # diverged / missing cells
        im = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(z), norm=norm,
                           cmap="viridis", shading="flat")
        if 0 < frac.max() and frac.min() < 1 and len(xs) > 1 and len(ys) > 1:
            ax.contour(xs, ys, frac, levels=[0.5], colors="red", linewidths=1.6)
        if _is_log(xs):
            ax.set_xscale("log")
        if _is_log(ys):
            ax.set_yscale("log")
        ax.set_title(design_name(spec, designs, key), fontsize=10)
        ax.set_xlabel(ax_x)
        ax.set_ylabel(ax_y)
    for idx in range(len(keys), nrow * ncol):
        axes[idx // ncol][idx % ncol].axis("off")
    if im is not None and norm is not None:
        fig.colorbar(im, ax=axes, label="RMS(x1 - qd), t >= %g s [rad] (grey: diverged)" % spec.late_from)
    fig.suptitle(_wrap(spec.title or f"{spec.model}: rms_late over {ax_x} x {ax_y}", 40 * ncol), fontsize=11)
    name = "map_rms_late.png"
    fig.savefig(out_dir / name, dpi=110)
    plt.close(fig)
    return name


def _wrap(text: str, width: int) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width))


def _is_log(v) -> bool:
    """An axis spanning two decades or more of positive values is drawn on a log scale."""
    v = np.asarray(v, dtype=float)
    return bool(v.size > 2 and v.min() > 0 and v.max() / v.min() >= 100)


def _edges(v):
    v = np.asarray(v, dtype=float)
    if _is_log(v):
        return np.exp(_edges(np.log(v)))
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def _cdf(spec, rows, designs, out_dir):
    import matplotlib.pyplot as plt

    groups: dict = {}
    for r in rows:
        groups.setdefault(design_of(r, designs), []).append(r)
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    for key in sorted(groups, key=lambda k: tuple(map(repr, k))):
        g = groups[key]
        # a diverged run counts as +inf: the curve stops below 1 by the diverged fraction
        v = np.sort(np.array([math.inf if r["diverged"] or r["rms_late"] is None else r["rms_late"] for r in g]))
        y = np.arange(1, v.size + 1) / v.size
        ndiv = int(np.sum(~np.isfinite(v)))
        ax.step(v[np.isfinite(v)], y[np.isfinite(v)], where="post",
                label=f"{design_name(spec, designs, key)} ({ndiv} diverged)")
    ax.set_xscale("log")
    ax.set_xlabel("RMS(x1 - qd), t >= %g s [rad]" % spec.late_from)
    ax.set_ylabel("fraction of runs")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(_wrap(spec.title or f"{spec.model}: Monte-Carlo, {spec.samples} samples", 60), fontsize=10)
    name = "cdf_rms_late.png"
    fig.savefig(out_dir / name, dpi=110)
    plt.close(fig)
    return name


def _g(x):
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.3g}"


def _summary(spec, rows, out_dir, figures):
    s = summary_rows(spec, rows)
    lines = [f"# {spec.title or 'Sweep'}", "",
             f"model `{spec.model}`, stop_time {spec.stop_time:g} s, step {spec.step:g} s, "
             f"{len(rows)} of {len(spec.runs)} runs; swept: {', '.join(spec.swept) or 'nothing'}; "
             f"rms_late over t >= {spec.late_from:g} s; diverged = not completed or max|x1 - qd| > "
             f"{spec.diverged_above:g} rad.", "",
             "| design | runs | diverged | status not ok | median rms_late [rad] | p95 rms_late [rad] "
             "| median rms [rad] | median peak abs(u) [N.m] | median chatter [N.m] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in s:
        lines.append(f"| {r['design']} | {r['runs']} | {r['diverged']} | {r['not_ok']} | "
                     f"{_g(r['median_rms_late'])} | {_g(r['p95_rms_late'])} | {_g(r['median_rms'])} | "
                     f"{_g(r['median_peak_u'])} | {_g(r['median_chatter'])} |")
    lines += ["", "Medians and percentiles are over the runs that did not diverge."]
    for c in comparisons(spec, rows):
        lines += ["", f"`{c['axis']}` on is worse than off (higher rms_late, or diverged alone) at "
                      f"{c['worse']} of {c['total']} otherwise-equal points."]
        if c["points"]:
            show = c["points"][:12]
            lines.append("Those points: " + "; ".join(
                ", ".join(_label(spec.variables[k], v) for k, v in p.items()) for p in show)
                + (" …" if len(c["points"]) > len(show) else ""))
    wall = _finite([r["wall_s"] for r in rows])
    if wall.size:
        lines += ["", f"Run wall time in the worker: median {np.median(wall) * 1e3:.1f} ms, "
                      f"max {wall.max() * 1e3:.1f} ms."]
    for f in figures:
        lines += ["", f"![{f}]({f})"]
    (Path(out_dir) / "summary.md").write_text("\n".join(lines) + "\n")
