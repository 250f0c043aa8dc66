"""python -m mjx_soccer.curriculum [root=runs/curriculum] [stages=1v0,1v1,2v2] [key=value ...]

The paper's whole method without a person in the loop: train 1v0, select its best agent, train
1v1 against it, select the best team of two 1v1 agents, train 2v2 against that team, select the
best 2v2 team.

    ROOT/1v0/   a training run (python -m mjx_soccer.train), then selection.json, selected.msgpack
    ROOT/1v1/   trained with opponent=ROOT/1v0, then its selection
    ROOT/2v2/   trained with opponent=ROOT/1v1, then its selection (the team the curriculum ends with)
    ROOT/curriculum.json   the stages' summaries, updated as each one finishes

Every key of the training command applies to all stages (`preset=smoke`, `num_seeds=5`,
`es=false`, ...); `STAGE.key=value` applies to one stage only (`2v2.control_timestep=0.05`
trains 2v2 without the paper's HCT, its stage file's default); the selection's keys
(task_episodes, payoff_episodes, max_finalists, top_fraction, slots, holdout) apply to every selection. Running the command again resumes: finished stages and
selections are kept, an interrupted stage resumes from its last checkpoint.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time

from mjx_soccer.cli import command
from mjx_soccer.config import (STAGES, ConfigError, TrainConfig, _load_yaml, build, json_object, parse_overrides,
                               read_json_file, split_pairs)

ORDER = ("1v0", "1v1", "2v2")
TRAIN_KEYS = {f.name for f in dataclasses.fields(TrainConfig)}


@dataclasses.dataclass(frozen=True, kw_only=True)
class CurriculumConfig:
    root: str = "runs/curriculum"
    stages: str = "1v0,1v1,2v2"
    """Stages to run, in curriculum order; a later stage needs the earlier ones' selections in root."""

    def __post_init__(self):
        if not self.root.strip():
            raise ConfigError(f"root={self.root!r} is not allowed: a folder for the stages' run directories")

    @property
    def stage_list(self) -> list[str]:
        stages = [s for s in self.stages.split(",") if s]
        if not stages or any(s not in STAGES for s in stages) or stages != sorted(set(stages), key=ORDER.index):
            raise ConfigError(f"stages={self.stages!r} is not allowed: a comma-separated ordered subset of {ORDER}, each stage once")
        return stages


def parse(tokens: list[str]):
    """-> (CurriculumConfig, {stage: TrainConfig}, SelectionConfig)."""
    from mjx_soccer.evaluation.selection import SelectionConfig

    cur_keys = [f.name for f in dataclasses.fields(CurriculumConfig)]
    sel_keys = [f.name for f in dataclasses.fields(SelectionConfig) if f.name != "seed"]
    per_run = {"stage", "run_dir", "opponent", "distributed"}  # the curriculum sets these, or runs on one host
    stage_keys = [f"{s}.{k}" for s in ORDER for k in sorted(TRAIN_KEYS - per_run)]
    common = sorted(TRAIN_KEYS - per_run)
    for t in tokens:
        if t.split("=", 1)[0].rsplit(".", 1)[-1] == "distributed":
            raise ConfigError(f"{t.split('=', 1)[0]}= is not allowed in the curriculum, which runs on one host: "
                              f"train each stage with python -m mjx_soccer.train distributed=true")
    pairs = split_pairs(tokens, cur_keys + sel_keys + common + stage_keys)
    cur = build(CurriculumConfig, {k: v for k, v in pairs.items() if k in cur_keys})
    stages = cur.stage_list
    shared = {k: v for k, v in pairs.items() if k in common}
    sel_pairs = _load_yaml(shared["preset"], "selection") if shared.get("preset") else {}
    sel_pairs |= {k: v for k, v in pairs.items() if k in sel_keys}
    if "seed" in shared:
        sel_pairs["seed"] = shared["seed"]
    selection = build(SelectionConfig, sel_pairs)
    train = {}
    for s in stages:
        own = {k.split(".", 1)[1]: v for k, v in pairs.items() if k.startswith(f"{s}.")}
        tokens_s = [f"stage={s}", f"run_dir={os.path.join(cur.root, s)}"]
        prev = ORDER[ORDER.index(s) - 1] if s != "1v0" else None
        if prev:
            tokens_s.append(f"opponent={os.path.join(cur.root, prev)}")
        train[s] = parse_overrides(tokens_s + [f"{k}={v}" for k, v in (shared | own).items()])
    return cur, train, selection


def run(tokens: list[str], log=print) -> dict:
    from mjx_soccer import train as train_lib
    from mjx_soccer.agents.policy import SELECTED_FILE
    from mjx_soccer.checkpoint import write_json
    from mjx_soccer.evaluation.selection import SELECTION_FILE, select

    cur, cfgs, selection = parse(tokens)
    os.makedirs(cur.root, exist_ok=True)
    summary_path = os.path.join(cur.root, "curriculum.json")
    summary = {}
    if os.path.exists(summary_path):  # one that is not ours: ConfigError, and nothing of it is overwritten
        summary = read_json_file(summary_path, "a curriculum's summary", json_object)
    for s, cfg in cfgs.items():
        t0 = time.time()
        log(f"== stage {s} -> {cfg.resolved_run_dir}" + (f" (opponent {cfg.opponent})" if cfg.opponent else ""))
        result = train_lib.run(cfg, log=log)
        entry = {"run_dir": cfg.resolved_run_dir, "env_steps": result["env_steps"]}
        if result["eval"] is not None:  # None when the stage had already finished
            entry |= {"eval": result["eval"], "train_wall_s": round(time.time() - t0, 1)}
        done = os.path.exists(os.path.join(cfg.resolved_run_dir, SELECTION_FILE)) and os.path.exists(
            os.path.join(cfg.resolved_run_dir, SELECTED_FILE))
        if done and summary.get(s, {}).get("selected"):
            log(f"[select {s}] kept the earlier selection")
            entry["selected"] = summary[s]["selected"]
        else:
            t1 = time.time()
            entry["selected"] = select(cfg.resolved_run_dir, selection, log=log)["selected"]
            entry["select_wall_s"] = round(time.time() - t1, 1)
        summary[s] = {**summary.get(s, {}), **entry}
        write_json(summary_path, summary)
    return summary


def main(argv: list[str] | None = None) -> int:
    def body(args):
        summary = run(args)  # parses the arguments before anything is written
        print(json.dumps({s: v.get("selected", {}).get("name", "trained") for s, v in summary.items()}))
    return command(__doc__, body, argv, needs_args=False)


if __name__ == "__main__":
    sys.exit(main())
