"""Training throughput: env steps/s and gradient updates/s of the compiled loop, next to env-only.

    python benchmarks/train_sps.py                       # GPU defaults (configs/1v0.yaml sizes)
    python benchmarks/train_sps.py --stages 1v0 --num-envs 8 --batch-size 64 --updates 2 --iters 4

For each stage shape it times train_chunk (learners explore, every player's transition is
stored, updates_per_iter TD3 updates per learner) after warm-up and learning_starts, and the
environment alone at the same number of matches in the training's arena (env_sps's rollout, at
the same control step), both in this run. Both play the paper's 0.05 s control step unless
--control-timestep names another (0.1: HCT, the 1v1 and 2v2 stage files' default). In the
1v1 and 2v2 shapes the away players are frozen actors of the previous stage's architecture
(random weights): the cost of acting for an opponent does not depend on its weights.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys

import jax

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from mjx_soccer.runtime import configure_cpu_threads  # noqa: E402

configure_cpu_threads()
from benchmarks.env_sps import bench_mjx  # noqa: E402
from benchmarks.timing import bench_config, bench_trainer, positive_int, timed  # noqa: E402
from mjx_soccer.cli import refuse  # noqa: E402
from mjx_soccer.config import parse_number  # noqa: E402


def training_arena(cfg) -> dict:
    """make()'s options of a TrainConfig's training arena (its control and physics steps, contacts,
    observation, ...), for the env-only row to time the arena the training steps."""
    return {k: v for k, v in dataclasses.asdict(cfg.env_config()).items() if k not in ("home", "away")}


def bench_stage(stage, args) -> dict:
    trainer = bench_trainer(stage, args.num_envs, args.batch_size, args.updates, buffer_size=args.buffer_size,
                            overrides=_overrides(args))
    cfg = trainer.cfg
    state = {"runner": trainer.init(jax.random.PRNGKey(0))}
    opponents = trainer.random_opponents(jax.random.PRNGKey(1)) if trainer.num_opponents else None

    def chunk():
        state["runner"], _ = trainer.train_chunk(state["runner"], opponents, args.iters)
        jax.block_until_ready(state["runner"])

    compile_s, dt = timed(chunk, args.repeats)
    env_only = bench_mjx(stage, args.num_envs, args.iters, args.repeats, training_arena(cfg))[0]
    steps = args.iters * cfg.num_envs * cfg.num_seeds
    return dict(stage=stage, control_s=cfg.control_timestep, num_envs=cfg.num_envs, batch=cfg.batch_size, updates_per_iter=cfg.updates_per_iter,
                reuse=cfg.sample_reuse, compile_s=compile_s, env_sps=steps / dt,
                updates_per_s=args.iters * cfg.updates_per_iter * trainer.num_learners * cfg.num_seeds / dt,
                env_only_sps=env_only["match_sps"], learning_cost=env_only["match_sps"] / (steps / dt))


def _overrides(args) -> tuple[str, ...]:
    return (f"control_timestep={args.control_timestep}",)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--stages", default="1v0,1v1,2v2")
    p.add_argument("--num-envs", type=positive_int, default=1024)
    p.add_argument("--batch-size", type=positive_int, default=4096)
    p.add_argument("--updates", type=positive_int, default=64, help="updates per iteration per learner")
    p.add_argument("--buffer-size", type=positive_int, default=1_000_000)
    p.add_argument("--control-timestep", type=parse_number, default=0.05,
                   help="seconds per action of the training and the env-only row (0.1: HCT)")
    p.add_argument("--iters", type=positive_int, default=20, help="iterations per timed chunk")
    p.add_argument("--repeats", type=positive_int, default=3)
    args = p.parse_args(argv)
    stages = [s for s in args.stages.split(",") if s]
    try:  # every stage's settings checked before any is compiled
        for stage in stages:
            bench_config(stage, args.num_envs, args.batch_size, args.updates, buffer_size=args.buffer_size,
                         overrides=_overrides(args))
    except ValueError as e:  # ConfigError
        return refuse(e)
    dev = jax.devices()[0]
    print(f"# device: {dev.device_kind} ({dev.platform}), jax {jax.__version__}")
    print(f"\n{'stage':>5} {'control s':>9} {'envs':>6} {'batch':>6} {'upd/it':>6} {'reuse':>6} {'compile s':>9} "
          f"{'env steps/s':>12} {'updates/s':>10} {'env-only/s':>12} {'env-only / training':>19}")
    for stage in stages:  # each row printed as soon as it is measured
        r = bench_stage(stage, args)
        print(f"{r['stage']:>5} {r['control_s']:>9g} {r['num_envs']:>6} {r['batch']:>6} {r['updates_per_iter']:>6} {r['reuse']:>6.0f} "
              f"{r['compile_s']:>9.1f} {r['env_sps']:>12,.0f} {r['updates_per_s']:>10,.0f} "
              f"{r['env_only_sps']:>12,.0f} {r['learning_cost']:>19.1f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
