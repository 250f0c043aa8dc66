"""Device-resident ring buffers of transitions, with uniform and experience-sharing sampling.

Pure functions over a `Buffer` pytree (struct of arrays, each field keeping its dtype), in the
style of flashbax: `init_buffer(capacity, example)`, `add(buf, batch)`, `sample(buf, key, n)`,
`sample_shared(buffers, key, batch_size)`, and n-step sampling (`sample_nstep`) for buffers
written one row of parallel matches at a time. No Python-side counters: `ptr` and `size` are arrays,
so a buffer can live in a jitted training carry and be donated.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import jax
import jax.numpy as jnp


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Buffer:
    data: Any  # pytree of arrays [capacity, ...]
    ptr: jax.Array  # i32: next slot to write
    size: jax.Array  # i32: number of valid slots (<= capacity)

    @property
    def capacity(self) -> int:
        return jax.tree.leaves(self.data)[0].shape[0]


def init_buffer(capacity: int, example: Any) -> Buffer:
    """An empty buffer for transitions shaped like `example` (a pytree of one transition)."""
    if capacity < 1:
        raise ValueError(f"capacity={capacity} is not allowed: a positive number of transitions")
    data = jax.tree.map(lambda x: jnp.zeros((capacity,) + jnp.shape(x), jnp.asarray(x).dtype), example)
    return Buffer(data=data, ptr=jnp.zeros((), jnp.int32), size=jnp.zeros((), jnp.int32))


def add(buf: Buffer, batch: Any) -> Buffer:
    """Writes a batch of n transitions (leading axis n <= capacity) at the ring position."""
    cap = buf.capacity
    n = jax.tree.leaves(batch)[0].shape[0]
    if n > cap:
        raise ValueError(f"a batch of {n} transitions does not fit a buffer of capacity {cap}")
    idx = (buf.ptr + jnp.arange(n)) % cap
    data = jax.tree.map(lambda store, x: store.at[idx].set(x.astype(store.dtype)), buf.data, batch)
    return Buffer(data=data, ptr=(buf.ptr + n) % cap, size=jnp.minimum(buf.size + n, cap))


def sample(buf: Buffer, key: jax.Array, n: int) -> Any:
    """n transitions drawn uniformly, with replacement, from the written slots."""
    idx = jax.random.randint(key, (n,), 0, jnp.maximum(buf.size, 1))
    return jax.tree.map(lambda store: store[idx], buf.data)


def nstep_at(buf: Buffer, idx: jax.Array, n_step: int, stride: int, gamma: float):
    """The n-step transitions starting at slots idx of a buffer of `Transition`s (with `truncated`)
    written `stride` parallel matches at a time, so that slot i + stride holds the same match's
    next step. Folds up to n_step rewards, r_0 + gamma r_1 + ..., stopping after the step that
    ended the match (terminated or truncated) and before steps not written yet; the result's
    next_obs and terminated are the last folded step's and `steps` counts the folded rewards."""
    cap = buf.capacity
    age = (buf.ptr - 1 - idx) % cap  # 0: the newest slot
    d = buf.data
    ret = jnp.zeros(idx.shape, d.reward.dtype)
    steps = jnp.zeros(idx.shape, jnp.int32)
    going = jnp.ones(idx.shape, bool)
    for k in range(n_step):
        at = (idx + k * stride) % cap
        going = going & (age >= k * stride)  # the match's k-th next step has been written
        ret = ret + jnp.where(going, gamma ** k * d.reward[at], 0.0)
        steps = steps + going
        going = going & ~(d.terminated[at] | d.truncated[at])
    last = (idx + (steps - 1) * stride) % cap
    return d._replace(obs=d.obs[idx], action=d.action[idx], reward=ret, next_obs=d.next_obs[last],
                      terminated=d.terminated[last], truncated=None, steps=steps.astype(ret.dtype))


def sample_nstep(buf: Buffer, key: jax.Array, n: int, n_step: int, stride: int, gamma: float):
    """n n-step transitions (nstep_at) from slots drawn uniformly, with replacement, from the
    written ones; the newest slots fold fewer steps, those of their matches written so far."""
    idx = jax.random.randint(key, (n,), 0, jnp.maximum(buf.size, 1))
    return nstep_at(buf, idx, n_step, stride, gamma)


def shared_counts(batch_size: int, n_buffers: int) -> int:
    """Transitions from each buffer under experience sharing: floor(M / (N_total - N_train + 1))."""
    return batch_size // n_buffers


def shared_split(batch_size: int, n_buffers: int, opponent_share: float | None = None) -> list[int]:
    """Transitions from each buffer of an experience-sharing batch, the learner's own first.
    opponent_share None: the paper's equal parts (shared_counts from each); a share s in (0, 1):
    floor(s M / n_opponents) from each opponent's buffer and the rest of the M from the own."""
    if opponent_share is None or n_buffers == 1:
        return [shared_counts(batch_size, n_buffers)] * n_buffers
    per_opponent = int(round(opponent_share * batch_size, 6)) // (n_buffers - 1)  # 0.29 * 100: 29, not 28
    return [batch_size - per_opponent * (n_buffers - 1)] + [per_opponent] * (n_buffers - 1)


def sample_shared(buffers: list[Buffer], key: jax.Array, batch_size: int, n_step: int = 1, stride: int = 1,
                  gamma: float = 1.0, opponent_share: float | None = None) -> Any:
    """Experience sharing: parts from the learner's own buffer (first) and each frozen opponent's
    buffer, concatenated, as shared_split counts them (by default the paper's equal parts,
    floor(batch_size / len(buffers)) from each). n_step > 1 draws n-step transitions
    (sample_nstep, with stride and gamma) from every buffer."""
    counts = shared_split(batch_size, len(buffers), opponent_share)
    keys = jax.random.split(key, len(buffers))
    if n_step > 1:
        parts = [sample_nstep(b, k, n, n_step, stride, gamma) for b, k, n in zip(buffers, keys, counts)]
    else:
        parts = [sample(b, k, n) for b, k, n in zip(buffers, keys, counts)]
    return jax.tree.map(lambda *xs: jnp.concatenate(xs), *parts)
