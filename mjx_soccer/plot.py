"""python -m mjx_soccer.plot PATH [PATH ...] [out=DIR] [smooth=0.6]

PNG figures like the paper's, from the files runs write (matplotlib, headless):

    training.png    success rate and episode return over env steps, one line per seed,
                    smoothed (Fig. 5)                        <- RUN_DIR/metrics.jsonl
    behaviour.png   vel-to-ball, teammate-spread-out, pass(-10m), interception(-10m) of the
                    trained against the opponent team over env steps (Fig. 6)   <- metrics.jsonl
    pareto.png      episode length against vel-to-ball of the selection pool, Pareto fronts and
                    the selected agent (Fig. 3)               <- RUN_DIR/selection.json
    payoff.png      the payoff heatmap with Nash ratings (Fig. 4)  <- selection.json or an
                    evaluate out dir's payoff.json

PATH is a run directory, a curriculum root (each stage's directory) or an evaluate output folder.
Figures go to PATH/plots/ unless out= is given (then out/<stage>/ for a curriculum).
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import sys

from mjx_soccer.cli import command, options, split
from mjx_soccer.config import ConfigError, reason

MAX_DPI = 2000
BEHAVIOUR = ("vel_to_ball", "teammate_spread_out", "pass", "interception", "pass_10m", "interception_10m")


@dataclasses.dataclass(frozen=True, kw_only=True)
class PlotConfig:
    out: str = ""
    """Folder for the PNGs (default: PATH/plots)."""
    smooth: float = 0.6
    """Exponential moving-average weight of the curves (0: raw)."""
    dpi: int = 120

    def __post_init__(self):
        if not 0 <= self.smooth < 1:
            raise ConfigError(f"smooth={self.smooth!r} is not allowed: in [0, 1)")
        if not 1 <= self.dpi <= MAX_DPI:  # the widest figure is 15.5 in; matplotlib draws < 2**16 px a side
            raise ConfigError(f"dpi={self.dpi!r} is not allowed: an integer from 1 to {MAX_DPI}")


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def ema(values, weight: float):
    out, acc = [], None
    for v in values:
        acc = v if acc is None else weight * acc + (1 - weight) * v
        out.append(acc)
    return out


def read_json(path: str):
    """The JSON value in path; ConfigError naming the file if it is not JSON."""
    with open(path) as f:
        try:
            return json.load(f)
        except ValueError as e:
            raise ConfigError(f"{path!r} is not JSON: {e}") from None


def read_jsonl(path: str) -> list[dict]:
    """The objects of a JSON-lines file (blank lines skipped); ConfigError naming the file and
    line for a line that is not a JSON object. A missing file has none."""
    if not os.path.exists(path):
        return []
    with open(path, "rb") as f:
        lines = f.read().splitlines()
    rows = []
    for i, line in enumerate(lines, 1):
        if line.strip():
            try:
                row = json.loads(line)  # bytes: UTF-8 (a decoding error is a ValueError too)
            except ValueError as e:
                raise ConfigError(f"{path!r} line {i} is not JSON: {e}") from None
            if not isinstance(row, dict):
                raise ConfigError(f"{path!r} line {i} is not a JSON object")
            rows.append(row)
    return rows


def read_metrics(run_dir: str) -> list[dict]:
    """A run's metrics.jsonl rows, each with its env_steps (ConfigError otherwise)."""
    path = os.path.join(run_dir, "metrics.jsonl")
    rows = read_jsonl(path)
    for i, r in enumerate(rows, 1):
        if not isinstance(r.get("env_steps"), (int, float)):
            raise ConfigError(f"{path!r} row {i} has no env_steps: not a metrics file a run writes")
    return rows


@contextlib.contextmanager
def malformed(path: str):
    """Inside: reading path's values. A key missing or a value of another type or shape than
    mjx_soccer writes becomes a ConfigError naming the file (a ConfigError passes unchanged)."""
    try:
        yield
    except ConfigError:
        raise
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as e:
        raise ConfigError(f"{path!r} is not a file that mjx_soccer writes: {reason(e)}") from None


def _per_seed(rows, key):
    """(env steps, [seed][value]) of the rows that hold key (a list per seed, or a scalar)."""
    rows = [r for r in rows if key in r]
    steps = [r["env_steps"] for r in rows]
    vals = [r[key] if isinstance(r[key], list) else [r[key]] for r in rows]
    return steps, [list(v) for v in zip(*vals)] if vals else []


def training_figure(rows, path: str, title: str, cfg: PlotConfig) -> str:
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for ax, key, label in ((axes[0], "eval/success_rate", "success rate (deterministic play)"),
                           (axes[1], "episode_return/seed", "episode return (training)")):
        steps, seeds = _per_seed(rows, key)
        for s, v in enumerate(seeds):
            ax.plot(steps, ema(v, cfg.smooth), label=f"seed {s}")
        ax.set_xlabel("env steps")
        ax.set_title(label)
        ax.grid(alpha=0.3)
        if key == "eval/success_rate":
            ax.set_ylim(-0.02, 1.02)
    if len(_per_seed(rows, "eval/success_rate")[1]) > 1:
        axes[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=cfg.dpi)
    plt.close(fig)
    return path


def behaviour_figure(rows, path: str, title: str, cfg: PlotConfig) -> str:
    import numpy as np
    plt = _plt()
    fig, axes = plt.subplots(2, 3, figsize=(11, 6))
    for ax, stat in zip(axes.flat, BEHAVIOUR):
        for team, colour, label in (("home", "tab:blue", "trained"), ("away", "tab:red", "opponent")):
            steps, seeds = _per_seed(rows, f"eval/{stat}/{team}")
            if seeds:
                ax.plot(steps, ema(list(np.mean(seeds, axis=0)), cfg.smooth), color=colour, label=label)
        ax.set_title(stat.replace("_", "-"))
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
    if axes.flat[0].get_legend_handles_labels()[0]:
        axes.flat[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=cfg.dpi)
    plt.close(fig)
    return path


def pareto_figure(report: dict, path: str, cfg: PlotConfig) -> str:
    plt = _plt()
    pool = report["pool"]
    # The pool's entries are units (agents; 2v2: teams); a report from before "units" named
    # only members, which were the units of its 1v0 and 1v1 pools.
    front = set(report["pareto"])
    selected = set(report["selected"].get("units", report["selected"]["members"]))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    seeds = sorted({p["seed"] for p in pool})
    cmap = plt.get_cmap("tab10")
    for s in seeds:
        pts = [p for p in pool if p["seed"] == s]
        ax.scatter([p["episode_length"] for p in pts], [p["vel_to_ball"] for p in pts], s=10, alpha=0.35,
                   color=cmap(s % 10), label=f"seed {s}")
        fr = sorted((p for p in pts if p["name"] in front), key=lambda p: p["episode_length"])
        ax.plot([p["episode_length"] for p in fr], [p["vel_to_ball"] for p in fr], "o-", color=cmap(s % 10), ms=5)
    for p in pool:
        if p["name"] in selected:
            ax.scatter([p["episode_length"]], [p["vel_to_ball"]], marker="*", s=250, color="gold",
                       edgecolor="black", zorder=5, label=f"selected {p['name']}")
    ax.set_xlabel("mean episode length (control steps)")
    ax.set_ylabel("mean vel-to-ball (m/s)")
    ax.set_title(f"stage {report['stage']} pool: Pareto fronts ({report['filter']['rule']})", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=cfg.dpi)
    plt.close(fig)
    return path


def payoff_figure(names, payoff, ratings, path: str, title: str, cfg: PlotConfig) -> str:
    import numpy as np
    plt = _plt()
    a = np.asarray(payoff, float)
    n = len(names)
    size = min(14, 3 + 0.45 * n)
    fig, ax = plt.subplots(figsize=(size + 1.5, size))
    lim = max(float(np.max(np.abs(a))), 1e-6)
    im = ax.imshow(a, cmap="RdBu", vmin=-lim, vmax=lim)
    labels = [f"{nm} ({r:+.2f})" for nm, r in zip(names, ratings)]
    ax.set_xticks(range(n), [str(i) for i in range(n)], fontsize=7)
    ax.set_yticks(range(n), labels, fontsize=7)
    if n <= 20:
        for i in range(n):
            for j in range(n):
                ax.text(j, i, f"{a[i, j]:.2f}", ha="center", va="center", fontsize=6)
    ax.set_xlabel("opponent (column index)")
    ax.set_title(f"{title}\nexpected goal difference, row against column; (Nash rating)", fontsize=9)
    fig.colorbar(im, ax=ax, fraction=0.04)
    fig.tight_layout()
    fig.savefig(path, dpi=cfg.dpi)
    plt.close(fig)
    return path


def plot_dir(path: str, cfg: PlotConfig, out: str | None = None) -> list[str]:
    """Every figure the files in `path` allow; returns the PNG paths written."""
    out = out or os.path.join(path, "plots")
    written = []
    stages = [s for s in ("1v0", "1v1", "2v2") if os.path.isdir(os.path.join(path, s))]
    if stages and not os.path.exists(os.path.join(path, "metrics.jsonl")):  # a curriculum root
        for s in stages:
            sub = os.path.join(cfg.out, s) if cfg.out else None
            written += plot_dir(os.path.join(path, s), cfg, sub)
        return written
    os.makedirs(out, exist_ok=True)
    name = os.path.basename(os.path.normpath(path))
    metrics = os.path.join(path, "metrics.jsonl")
    if os.path.exists(metrics):
        rows = read_metrics(path)
        with malformed(metrics):
            written.append(training_figure(rows, os.path.join(out, "training.png"), name, cfg))
            written.append(behaviour_figure(rows, os.path.join(out, "behaviour.png"), name, cfg))
    sel = os.path.join(path, "selection.json")
    if os.path.exists(sel):
        rep = read_json(sel)
        with malformed(sel):
            written.append(pareto_figure(rep, os.path.join(out, "pareto.png"), cfg))
            written.append(payoff_figure(rep["candidates"], rep["payoff"], rep["ratings"],
                                         os.path.join(out, "payoff.png"),
                                         f"stage {rep['stage']} candidates in {rep['format']}", cfg))
    ev = os.path.join(path, "payoff.json")
    if os.path.exists(ev):
        rep = read_json(ev)
        with malformed(ev):
            written.append(payoff_figure(rep["competitors"], rep["payoff"], rep["ratings"],
                                         os.path.join(out, "payoff.png"), f"evaluation in {rep['format']}", cfg))
    if not written:
        raise ConfigError(f"path {path!r} is not allowed: no metrics.jsonl, selection.json or payoff.json in it")
    return written


def main(argv: list[str] | None = None) -> int:
    def body(args):
        paths, tokens = split(args)
        cfg = options(PlotConfig, tokens)
        if not paths:
            raise ConfigError("no PATH given: name run directories, a curriculum root or evaluate output folders")
        for p in paths:
            if not os.path.isdir(p):
                raise ConfigError(f"path {p!r} is not allowed: not a directory")
            for f in plot_dir(p, cfg, cfg.out or None):
                print(f)
    return command(__doc__, body, argv)


if __name__ == "__main__":
    sys.exit(main())
