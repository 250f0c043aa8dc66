"""python -m mjx_soccer.report PATH [out=FILE]

Writes one Markdown report (PATH/report.md by default) of a training run or a curriculum root:
per stage the configuration, wall-clock, the card(s) it ran on, env steps and steps/s, the final
success rates per seed, the selection (filter, Pareto front, finalists, Nash ratings, the pick),
the plots (drawn now with mjx_soccer.plot if missing) and links to videos (render.json and
*.mp4/*.gif under PATH/videos or the stage directory).
"""

from __future__ import annotations

import glob
import os
import sys

from mjx_soccer.cli import command, split
from mjx_soccer.config import ConfigError, split_pairs
from mjx_soccer.plot import malformed, read_json, read_jsonl, read_metrics

KEY_SETTINGS = ("stage", "num_seeds", "num_envs", "total_steps", "batch_size", "updates_per_iter", "buffer_size",
                "es", "control_timestep", "eval_control_timestep", "physics_timestep", "eval_physics_timestep", "reward",
                "features", "opponent", "seed")


def _rel(path, base):
    return os.path.relpath(path, base)


def stage_section(run_dir: str, base: str, plots: list[str]) -> list[str]:
    """The report's section of one run; a file of the run that mjx_soccer did not write is a
    ConfigError naming it."""
    lines = []
    config_path, metrics_path = os.path.join(run_dir, "config.json"), os.path.join(run_dir, "metrics.jsonl")
    sessions_path = os.path.join(run_dir, "sessions.jsonl")
    cfg = read_json(config_path)
    rows = read_metrics(run_dir)
    sessions = read_jsonl(sessions_path)
    with malformed(config_path):
        lines.append(f"## Stage {cfg['stage']} (`{_rel(run_dir, base)}`)\n")
        lines.append("| setting | value |\n|---|---|")
        lines += [f"| {k} | `{cfg.get(k)}` |" for k in KEY_SETTINGS if k in cfg]
        lines.append("")
        if rows:
            seeds, total, episodes = cfg["num_seeds"], cfg["total_steps"], cfg["eval_episodes"]
    with malformed(sessions_path):
        cards = sorted({f"{s['device']} ({s['platform']})" for s in sessions}) or ["unknown"]
        jax_version = sessions[-1]["jax"] if sessions else "?"
    if rows:
        with malformed(metrics_path):
            wall = sum(r["wall_s"] for r in rows)
            last = rows[-1]
            rate = last["env_steps"] * seeds / wall if wall else 0.0
            lines.append(f"* env steps per seed: {last['env_steps']:,} of {total:,}; training wall-clock "
                         f"{wall / 60:.1f} min (training chunks, compilation included, evaluation and saving not), {rate:,.0f} env steps/s")
            lines.append(f"* card: {', '.join(cards)}; jax {jax_version}; {len(sessions)} session(s)")
            evals = [r for r in rows if "eval/success_rate" in r]
            if evals:
                e = evals[-1]
                succ = ", ".join(f"{v:.3f}" for v in e["eval/success_rate"])
                lines.append(f"* final evaluation at {e['env_steps']:,} steps ({episodes} matches per seed): "
                             f"success rate per seed {succ}; goal difference "
                             f"{', '.join(f'{v:+.3f}' for v in e.get('eval/goal_diff', []))}; episode length "
                             f"{', '.join(f'{v:.0f}' for v in e['eval/episode_length'])} steps")
    sel_path = os.path.join(run_dir, "selection.json")
    if os.path.exists(sel_path):
        sel = read_json(sel_path)
        with malformed(sel_path):
            ratings = sorted(zip(sel["ratings"], sel["candidates"]), reverse=True)[:10]
            lines.append(f"\n### Selection ({sel['format']} payoffs, {sel['wall_s']:.0f} s)\n")
            lines.append(f"* pool: {len(sel['pool'])} snapshots; filter: {sel['filter']['rule']} -> "
                         f"{len(sel['filter']['passed'])}; Pareto fronts: {len(sel['pareto'])}; finalists: "
                         f"{len(sel['finalists'])}; candidates: {len(sel['candidates'])}")
            lines.append(f"* **selected: {sel['selected']['name']}** (Nash rating {sel['selected']['rating']:+.3f}), "
                         f"`{_rel(os.path.join(run_dir, sel['selected']['file']), base)}`")
            for h in sel["selected"].get("holdout", []):  # selections written before 2026-12-24 have none
                lines.append(f"* {h['name']} on fresh kick-offs: success {h['success_rate']:.3f} ± {h['success_se']:.3f} over "
                             f"{h['episodes']:,.0f} task matches (in the pool: {h['pool_success_rate']:.3f})")
            lines.append("\n| candidate | Nash rating |\n|---|---|")
            lines += [f"| {n} | {r:+.3f} |" for r, n in ratings]
    if plots:
        lines.append("\n### Plots\n")
        lines += [f"![{os.path.basename(p)}]({_rel(p, base)})" for p in plots]
    videos = sorted(glob.glob(os.path.join(run_dir, "**", "*.mp4"), recursive=True) +
                    glob.glob(os.path.join(run_dir, "**", "*.gif"), recursive=True))
    if videos:
        lines.append("\n### Videos\n")
        lines += [f"* [{_rel(v, base)}]({_rel(v, base)})" for v in videos]
    lines.append("")
    return lines


def report(path: str, out: str = "") -> str:
    from mjx_soccer.plot import PlotConfig, plot_dir

    if not os.path.isdir(path):
        raise ConfigError(f"path {path!r} is not allowed: not a directory")
    stages = [os.path.join(path, s) for s in ("1v0", "1v1", "2v2") if os.path.exists(os.path.join(path, s, "config.json"))]
    is_run = os.path.exists(os.path.join(path, "config.json"))
    if not stages and not is_run:
        raise ConfigError(f"path {path!r} is not allowed: neither a run directory (config.json) nor a curriculum root")
    out = out or os.path.join(path, "report.md")
    if os.path.isdir(out):
        raise ConfigError(f"out={out!r} is not allowed: a file to write the report to (it is a folder)")
    base = os.path.dirname(os.path.abspath(out))
    lines = [f"# mjx_soccer report: `{os.path.abspath(path)}`\n"]
    summary = os.path.join(path, "curriculum.json")
    if os.path.exists(summary):
        cur = read_json(summary)
        lines.append("| stage | env steps | final success (per seed) | selected |\n|---|---|---|---|")
        with malformed(summary):
            for s, v in cur.items():
                succ = ", ".join(f"{x:.3f}" for x in (v.get("eval") or {}).get("success_rate", []))
                lines.append(f"| {s} | {v['env_steps']:,} | {succ or '-'} | {v.get('selected', {}).get('name', '-')} |")
        lines.append("")
    for run_dir in stages or [path]:
        drawable = any(os.path.exists(os.path.join(run_dir, f)) for f in ("metrics.jsonl", "selection.json"))
        plots = plot_dir(run_dir, PlotConfig()) if drawable else []  # a run stopped before its first chunk has none
        lines += stage_section(run_dir, base, plots)
    from mjx_soccer.checkpoint import write_atomic
    write_atomic(out, "\n".join(lines).encode())
    return out


def main(argv: list[str] | None = None) -> int:
    def body(args):
        paths, tokens = split(args)
        opts = split_pairs(tokens, ["out"])
        if len(paths) != 1:
            raise ConfigError(f"{len(paths)} paths given: name one run directory or curriculum root")
        print(report(paths[0], opts.get("out", "")))
    return command(__doc__, body, argv)


if __name__ == "__main__":
    sys.exit(main())
