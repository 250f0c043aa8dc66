"""What the benchmarks share: timing a blocking call, where compilation's time goes, the
trainer of a benchmark shape, and the argparse types of their sizes (bad settings are refused
with mjx_soccer.cli.refuse, as the commands refuse them)."""

from __future__ import annotations

import argparse
import collections
import contextlib
import statistics
import time


def _int_at_least(text: str, minimum: int, kind: str) -> int:
    try:
        value = int(text.replace("_", ""))
    except ValueError:
        value = minimum - 1
    if value < minimum:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: {kind}")
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1 (argparse prints its usage and the error, exit code 2)."""
    return _int_at_least(text, 1, "a positive integer")


def non_negative_int(text: str) -> int:
    """argparse type: an integer >= 0 (0 to skip a part)."""
    return _int_at_least(text, 0, "0 or a positive integer")


def positive_ints(text: str) -> list[int]:
    """argparse type: comma-separated positive integers (1024,4096)."""
    values = [positive_int(t) for t in text.split(",") if t.strip()]
    if not values:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: comma-separated positive integers")
    return values

# jax.monitoring's duration events of one compilation, as (event, column name): tracing to a jaxpr
# (Python), lowering it to StableHLO, XLA's compilation for the backend.
COMPILE_EVENTS = (("/jax/core/compile/jaxpr_trace_duration", "trace"),
                  ("/jax/core/compile/jaxpr_to_mlir_module_duration", "lower"),
                  ("/jax/core/compile/backend_compile_duration", "xla"))
_compile_totals: list[collections.Counter] = []  # the open compile_clock blocks, innermost last


def _on_event(event: str, seconds: float, **_) -> None:
    for totals in _compile_totals:
        totals[event] += seconds


@contextlib.contextmanager
def compile_clock():
    """Yields a dict that, once the block ends, holds the seconds of the block's compilations by
    stage: trace, lower, xla (jax.monitoring's events; a cached program adds nothing)."""
    import jax

    if not getattr(compile_clock, "listening", False):
        jax.monitoring.register_event_duration_secs_listener(_on_event)
        compile_clock.listening = True
    totals, out = collections.Counter(), {}
    _compile_totals.append(totals)
    try:
        yield out
    finally:
        _compile_totals.remove(totals)
        out.update({name: totals[event] for event, name in COMPILE_EVENTS})


def timed(fn, repeats: int) -> tuple[float, float]:
    """(seconds of the first call, median seconds of `repeats` further calls) of fn(), which must
    block until its device work is done (jax.block_until_ready). The first call compiles."""
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return first, statistics.median(times)


def bench_trainer(stage: str, num_envs: int, batch_size: int, updates: int, *, num_seeds: int = 1,
                  buffer_size: int | None = None, overrides=()):
    """The Trainer of a benchmark shape: learning from the first iteration (no random phase, no
    wait for learning_starts); buffer_size None keeps the stage's (configs/); overrides are
    further key=value tokens. Its frozen opponents have random parameters of the learner's
    network but act on the observation of the stage's opponent (cfg.opponent's features: the
    shipped v1 agents by default), as a run against that opponent does."""
    from mjx_soccer.agents.policy import spec_features
    from mjx_soccer.training.loop import Trainer

    cfg = bench_config(stage, num_envs, batch_size, updates, num_seeds=num_seeds, buffer_size=buffer_size,
                       overrides=overrides)
    return Trainer(cfg, opponent_features=spec_features(cfg.opponent) if cfg.teams[1] and cfg.opponent else None)


def bench_config(stage: str, num_envs: int, batch_size: int, updates: int, *, num_seeds: int = 1,
                 buffer_size: int | None = None, overrides=()):
    """bench_trainer's TrainConfig (ConfigError, a ValueError, naming a bad setting). Every shape
    trains at the paper's 0.05 s control step unless an override names another (the 1v1 and 2v2
    stage files train with HCT, 0.1 s), so that rows of any stage compare with the earlier ones."""
    from mjx_soccer.config import parse_overrides

    tokens = [f"stage={stage}", f"num_envs={num_envs}", f"batch_size={batch_size}", f"updates_per_iter={updates}",
              f"num_seeds={num_seeds}", *([f"buffer_size={buffer_size}"] if buffer_size else []),
              "random_steps=0", "learning_starts=0", f"total_steps={num_envs * 1000}", "control_timestep=0.05"]
    given = {t.partition("=")[0] for t in overrides}  # an override replaces the shape's own setting
    return parse_overrides([t for t in tokens if t.partition("=")[0] not in given] + list(overrides))
