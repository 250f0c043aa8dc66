"""What the benchmarks share: timing a blocking call, and the trainer of a benchmark shape."""

from __future__ import annotations

import statistics
import time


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
    further key=value tokens."""
    from mjx_soccer.config import parse_overrides
    from mjx_soccer.training.loop import Trainer

    tokens = [f"stage={stage}", f"num_envs={num_envs}", f"batch_size={batch_size}", f"updates_per_iter={updates}",
              f"num_seeds={num_seeds}", *([f"buffer_size={buffer_size}"] if buffer_size else []),
              "random_steps=0", "learning_starts=0", f"total_steps={num_envs * 1000}", *overrides]
    return Trainer(parse_overrides(tokens))
