"""python -m mjx_soccer.train stage=1v0 [preset=smoke] [key=value ...]

Trains one curriculum stage as one compiled loop and writes a run directory:

    config.json          the resolved configuration (layout.json: the device count it runs on, and
                         the opponent's own observation where it differs: away_features)
    metrics.jsonl        one line per chunk: env steps, steps/s, losses, episodes, evaluation
    tensorboard/         the same scalars as TensorBoard events (tensorboard --logdir RUN_DIR)
    sessions.jsonl       one line per start or resume: time, device, jax version
    checkpoints/<it>/    orbax checkpoints of the whole runner (atomic; the latest kept)
    snapshots/<steps>.msgpack   actor snapshots for agent selection (last 20 % of training)
    final_policy.msgpack the final actors of every seed

Running the same command with the same run_dir resumes from the latest checkpoint.
"""

from __future__ import annotations

import json
import os
import sys
import time

from mjx_soccer.cli import command
from mjx_soccer.config import (RESUME_FREE, ConfigError, TrainConfig, json_value_fits, parse_overrides,
                               read_json_file, read_run_config, to_dict)
from mjx_soccer.env.config import FEATURES


def _layout(layout) -> tuple[int, str | None]:
    """A layout.json's (device count, away_features) (read_json_file's check): what the
    checkpoint's shapes depend on besides config.json. away_features is the frozen opponent's
    observation where it differs from the run's (EnvConfig.other_away_features; None in runs
    from before it was recorded, whose opponents had to share the run's)."""
    devices = layout["devices"]
    if not json_value_fits(int, devices) or devices < 1:
        raise ValueError(f"devices={devices!r} is not a positive integer")
    away = layout.get("away_features")
    if away not in (None,) + FEATURES:
        raise ValueError(f"away_features={away!r} is not None or one of {FEATURES}")
    return devices, away


def load_opponents(cfg: TrainConfig):
    """cfg.opponent's agents as a policy.Team (params [away, ...], NetworkConfig, names and the
    features they were trained with, which they act on whatever cfg.features is:
    EnvConfig.away_features), or Team(None, None, [], None) in 1v0.

    Raises ConfigError when the stage needs an opponent and cfg.opponent is missing or unusable."""
    from mjx_soccer.agents.policy import Team, load_playing_team
    home, away = cfg.teams
    if not away:
        if cfg.opponent:
            raise ConfigError(f"opponent={cfg.opponent!r} is not allowed in stage={cfg.stage}: it has no opponent")
        return Team(None, None, [], None)
    if not cfg.opponent:
        prev = {1: "1v0", 2: "1v1"}[away]
        raise ConfigError(f"stage={cfg.stage} needs opponent=PATH: a {prev} run directory with a selection "
                          f"(python -m mjx_soccer.select RUN_DIR), a {prev} policy file or shipped:{prev}")
    try:
        return load_playing_team(cfg.opponent, away, home)
    except (OSError, ValueError, KeyError) as e:
        raise ConfigError(f"opponent={str(e).splitlines()[0]}") from None


def load_init_actor(cfg: TrainConfig, net):
    """cfg.init_actor's agents as a policy.Team of the run's learners (params [learners, ...]),
    checked to start actors of the run's network `net` (transfer.check_transfer), or None without
    init_actor. Raises ConfigError naming the spec when it cannot start them: unreadable, another
    number of agents, another observation (features) or a network that does not carry over."""
    if not cfg.init_actor:
        return None
    from mjx_soccer.agents.policy import load_team
    from mjx_soccer.agents.transfer import check_transfer
    spec = cfg.opponent if cfg.init_actor == "opponent" else cfg.init_actor
    try:
        team = load_team(spec, cfg.teams[0])
    except (OSError, ValueError, KeyError) as e:
        raise ConfigError(f"init_actor={str(e).splitlines()[0]}") from None
    if team.features != cfg.features:
        raise ConfigError(f"init_actor={spec!r} is not allowed: its agents were trained with features="
                          f"{team.features!r}, this run's learners observe features={cfg.features!r}")
    try:
        check_transfer(team.net, net)
    except ValueError as e:
        raise ConfigError(f"init_actor={spec!r} is not allowed: {e}") from None
    return team


def check_memory(cfg: TrainConfig, trainer) -> None:
    """ConfigError, before anything is compiled or written, if the run's state alone (matches,
    learners, replay buffers) does not fit the device's memory. The compiled chunk needs more
    besides, so a state that fits may still run out; this catches sizes off by far."""
    import jax

    from mjx_soccer.runtime import device_memory_bytes

    dev = next(d for d in trainer.mesh.devices.flat if d.process_index == jax.process_index())  # one of ours
    limit = device_memory_bytes(dev)
    state, buffers = trainer.state_bytes()
    shares = trainer.mesh.size if dev.platform == "cpu" else 1  # CPU devices share the host's RAM
    if limit is None or state * shares <= limit:
        return
    name = "buffer_size" if 2 * buffers >= state else "num_envs"  # the larger part of the state
    gib = lambda n: f"{n / 2**30:,.1f} GiB"  # noqa: E731
    where = "the host's RAM" if dev.platform == "cpu" else f"the {dev.device_kind}'s memory"
    raise ConfigError(f"{name}={getattr(cfg, name)} is not allowed with these sizes on this machine: the run's "
                      f"state needs {gib(state * shares)} (replay buffers {gib(buffers * shares)}), more than "
                      f"{where} ({gib(limit)}); a smaller buffer_size, num_envs or num_seeds")


def _bar(frac: float, width: int = 24) -> str:
    n = int(round(frac * width))
    return "#" * n + "." * (width - n)


def _eta(seconds: float) -> str:
    seconds = int(max(seconds, 0))
    return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m" if seconds >= 3600 else f"{seconds // 60}m{seconds % 60:02d}s"


def run(cfg: TrainConfig, *, max_chunks: int | None = None, log=print) -> dict:
    """Trains (or resumes) cfg's run. max_chunks stops early (tests: a run cut after a chunk).

    Returns a summary with the final evaluation.
    """
    import jax
    import numpy as np

    from mjx_soccer import checkpoint
    from mjx_soccer.training.loop import Trainer

    opponents, opponent_net, opponent_names, opponent_features = load_opponents(cfg)  # fails before any write
    run_dir = cfg.resolved_run_dir
    config_path = os.path.join(run_dir, "config.json")
    if os.path.exists(config_path):
        old = read_run_config(run_dir)  # ConfigError naming the file if it is not a run's
        changed = [k for k, v in to_dict(cfg).items() if to_dict(old).get(k) != v and k not in RESUME_FREE]
        if changed:
            raise ConfigError(f"run_dir={run_dir!r} holds a run with other settings ({', '.join(changed)}): "
                              f"use the same settings to resume or another run_dir")
    try:
        trainer = Trainer(cfg, opponent_net, opponent_features=opponent_features)
    except ValueError as e:  # devices that do not divide the sizes: refused before anything is written
        raise ConfigError(str(e)) from None
    check_memory(cfg, trainer)
    ckpt_dir = os.path.join(run_dir, "checkpoints")  # a run that resumes starts from its checkpoint instead
    resuming = os.path.isdir(ckpt_dir) and any(name.isdigit() for name in os.listdir(ckpt_dir))
    init_actor = None if resuming else load_init_actor(cfg, trainer.net)
    primary = is_primary()  # in a multi-host run only process 0 writes the run's files (orbax's checkpoints: all)
    os.makedirs(run_dir, exist_ok=True)
    if primary:
        checkpoint.write_json(config_path, to_dict(cfg))
    layout_path = os.path.join(run_dir, "layout.json")  # the checkpoint's shapes depend on the device count
    away = trainer.env.cfg.other_away_features  # and on whether the opponent keeps an observation of its own
    if os.path.exists(layout_path):
        saved, saved_away = read_json_file(layout_path, 'a run\'s layout.json ({"devices": N})', _layout)
        if saved != trainer.num_devices:
            raise ConfigError(f"run_dir={run_dir!r} was trained on {saved} devices, this machine gives "
                              f"{trainer.num_devices}: resume with devices={saved}")
        if saved_away != away:
            raise ConfigError(f"opponent={cfg.opponent!r} is not allowed to resume run_dir={run_dir!r}: its agents "
                              f"act on features={away or cfg.features!r}, the run's opponent acted on "
                              f"features={saved_away or cfg.features!r}; resume against that opponent")
    if primary:
        checkpoint.write_json(layout_path, {"devices": trainer.num_devices, "away_features": away})
    mngr = checkpoint.manager(ckpt_dir, cfg.keep_checkpoints)
    if (mngr.latest_step() or 0) < cfg.num_iters:  # chunks to run: their program compiles while
        trainer.compile_chunk_ahead(opponents)  # init (the env's reset) compiles and runs
    runner = trainer.init(jax.random.PRNGKey(cfg.seed), start=init_actor)
    metrics_path = os.path.join(run_dir, "metrics.jsonl")
    if mngr.latest_step() is not None:
        step, runner = checkpoint.restore(mngr, runner)
        log(f"resuming {run_dir} from iteration {step} ({step * cfg.num_envs:,} env steps)")
        if primary:
            _truncate_metrics(metrics_path, step * cfg.num_envs)
    elif primary and os.path.exists(metrics_path):
        os.remove(metrics_path)

    from tensorboardX import SummaryWriter
    # purge_step hides events a killed run wrote after the checkpoint it resumes from.
    board = SummaryWriter(os.path.join(run_dir, "tensorboard"), purge_step=int(runner.iteration) * cfg.num_envs + 1,
                          write_to_disk=primary)
    dev = jax.devices()[0]
    if primary:
        with open(os.path.join(run_dir, "sessions.jsonl"), "a") as f:  # which machine ran which part
            f.write(json.dumps({"started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "device": dev.device_kind,
                                "platform": dev.platform, "jax": jax.__version__,
                                "processes": jax.process_count(),
                                "from_env_steps": int(runner.iteration) * cfg.num_envs}) + "\n")
    eval_key = jax.random.PRNGKey(cfg.seed + 1_000_003)
    total_iters = cfg.num_iters
    # Chunks are iters_per_chunk long, and snapshot_every long in the last snapshot_fraction of
    # training, so that snapshots land every snapshot_every env steps (one compiled program: the
    # chunk's length is an argument, not a constant of the program).
    snap_from = int(total_iters * (1.0 - cfg.snapshot_fraction))
    snap_iters = max(1, cfg.snapshot_every // cfg.num_envs)
    eval_iters = max(1, cfg.eval_every // cfg.num_envs)
    ckpt_iters = max(1, cfg.checkpoint_every // cfg.num_envs)
    it = int(runner.iteration)
    last_eval = None
    if it < total_iters and max_chunks is None:  # this session evaluates at least once: its last chunk
        trainer.compile_evaluate_ahead(runner.learners.actor, cfg.eval_episodes, opponents)
    t_start, chunks = time.time(), 0
    try:  # closing waits for a checkpoint still being written, also when the loop raises
        while it < total_iters and (max_chunks is None or chunks < max_chunks):
            if it < snap_from:
                n = min(cfg.iters_per_chunk, snap_from - it)
            else:
                n = min(snap_iters, total_iters - it)
            t0 = time.time()
            runner, m = trainer.run_chunk(runner, opponents, n)
            m = {k: np.asarray(v).tolist() for k, v in jax.device_get(m).items()}  # /seed keys: a list per seed
            prev, it = it, it + n
            chunks += 1
            wall = time.time() - t0
            env_steps = it * cfg.num_envs
            row = {"env_steps": env_steps, "iteration": it, "wall_s": round(wall, 3),
                   "env_steps_per_s": n * cfg.num_envs * cfg.num_seeds / wall, **m}
            final = it >= total_iters
            if it // eval_iters > prev // eval_iters or final:
                ev = trainer.evaluate(runner.learners.actor, jax.random.fold_in(eval_key, it), cfg.eval_episodes,
                                      opponents)
                ev = {k: np.asarray(v).tolist() for k, v in jax.device_get(ev).items()}
                row.update({f"eval/{k}": v for k, v in ev.items()})
                last_eval = ev
            if primary:
                with open(metrics_path, "a") as f:
                    f.write(json.dumps(row) + "\n")
            for tag, value in scalars(row).items():
                board.add_scalar(tag, value, global_step=env_steps)
            board.flush()
            if it > snap_from and primary:
                checkpoint.save_params(os.path.join(run_dir, "snapshots", f"{env_steps:012d}.msgpack"),
                                       runner.learners.actor, _meta(cfg, trainer, env_steps, opponent_names))
            if it // ckpt_iters > prev // ckpt_iters or final:
                checkpoint.save(mngr, it, runner)
            succ = "" if last_eval is None else f" | success {np.mean(last_eval['success_rate']):.2f}"
            rate = row["env_steps_per_s"]
            log(f"[{cfg.stage} {_bar(it / total_iters)}] {env_steps:,}/{total_iters * cfg.num_envs:,} steps | "
                f"{rate:,.0f} steps/s{succ} | ETA {_eta((total_iters - it) * cfg.num_envs * cfg.num_seeds / rate)}")
        if it >= total_iters and primary:
            checkpoint.save_params(os.path.join(run_dir, "final_policy.msgpack"), runner.learners.actor,
                                   _meta(cfg, trainer, it * cfg.num_envs, opponent_names))
    finally:
        mngr.close()
        board.close()
    return {"run_dir": run_dir, "iteration": it, "env_steps": it * cfg.num_envs, "eval": last_eval,
            "wall_s": time.time() - t_start, "finished": it >= total_iters}


def is_primary() -> bool:
    """Whether this process writes the run's own files: always on one host; process 0 of a
    multi-host run (distributed=true), whose other processes train and checkpoint alongside."""
    import jax
    return jax.process_index() == 0


def _meta(cfg: TrainConfig, trainer, env_steps: int, opponent_names: list[str]) -> dict:
    from mjx_soccer.agents.policy import RUN_AXES, net_meta
    return {"stage": cfg.stage, "env_steps": env_steps, "num_seeds": cfg.num_seeds, "seed": cfg.seed,
            "num_learners": trainer.num_learners, "axes": list(RUN_AXES), **net_meta(trainer.net),
            "control_timestep": cfg.control_timestep, "physics_timestep": cfg.physics_timestep,
            "features": cfg.features, "opponent": cfg.opponent,
            "opponent_names": opponent_names, "opponent_features": trainer.opponent_features}


def scalars(row: dict) -> dict[str, float]:
    """TensorBoard tags of one metrics row: train/KEY and eval/KEY, where a per-seed list gives
    its mean over seeds (unless the row has that total already) and KEY/seedI for each seed."""
    tags = {key: (key if key.startswith("eval/") else f"train/{key}").removesuffix("/seed")
            for key in row if key not in ("env_steps", "iteration")}
    out = {tags[k]: float(v) for k, v in row.items() if k in tags and isinstance(v, (int, float))}
    for key, value in row.items():
        if key in tags and isinstance(value, list) and value and all(isinstance(v, (int, float)) for v in value):
            out.setdefault(tags[key], sum(value) / len(value))
            if len(value) > 1:
                out.update({f"{tags[key]}/seed{i}": float(v) for i, v in enumerate(value)})
    return out


def _truncate_metrics(path: str, upto_env_steps: int) -> None:
    """Drops metric rows written after the checkpoint a resumed run restarts from."""
    if not os.path.exists(path):
        return
    with open(path) as f:
        rows = [line for line in f if line.strip() and json.loads(line)["env_steps"] <= upto_env_steps]
    from mjx_soccer.checkpoint import write_atomic
    write_atomic(path, "".join(rows).encode())


def main(argv: list[str] | None = None) -> int:
    def body(args):
        cfg = parse_overrides(args)
        if cfg.distributed:  # before any JAX computation (run's first step loads the opponents)
            import jax
            try:
                jax.distributed.initialize()
            except ValueError as e:  # no cluster found in the environment
                raise ConfigError(f"distributed=true is not allowed here: {str(e).splitlines()[0]} (a multi-host "
                                  f"launcher such as SLURM sets it; one machine needs distributed=false)") from None
        print(json.dumps(run(cfg), default=str))
    return command(__doc__, body, argv, needs_args=False)


if __name__ == "__main__":
    sys.exit(main())
