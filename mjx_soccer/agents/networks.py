"""The paper's actor and twin critics (shared/REFERENCE.md §4), in flax linen.

Each of the 9 own observation pairs and each other player's 6-feature block goes through its own
small MLP (32, 64); the outputs are concatenated and fed to (256, 256); leaky ReLU throughout.
The actor ends in tanh with a last layer initialised in U(+-3e-3); critics feed the action into
every head. With `pool_opponents` (the paper's 2v2 network) one head is shared by all opponents
and followed by element-wise min and max, so the network is invariant to the opponents' order.
`dtype` is the computation's dtype (flax's `dtype`): the parameters stay float32, and inputs and
parameters are cast to it for every layer but the output layers, which compute in float32 (a
bfloat16 Q of 60 would be rounded to steps of 0.25, coarser than the dense reward's terms).
"""

from __future__ import annotations

import contextlib
import dataclasses
from typing import Sequence

import flax.linen as nn
import jax
import jax.numpy as jnp

from mjx_soccer.env.obs import OTHER_FEATURES, OWN_FEATURES

_lrelu = nn.leaky_relu


@dataclasses.dataclass(frozen=True, kw_only=True)
class NetworkConfig:
    head_sizes: tuple[int, ...] = (32, 64)
    """Per-component MLP."""
    trunk_sizes: tuple[int, ...] = (256, 256)
    """MLP on the concatenated head outputs."""
    n_opponents: int = 0
    n_teammates: int = 0
    pool_opponents: bool = False
    """Share one head across opponents and pool with min and max (the paper's 2v2 network)."""
    action_dim: int = 2
    dtype: str = "float32"
    """The layers' computation dtype: float32, or bfloat16 (mixed precision: float32 parameters,
    bfloat16 products in the heads and trunk, float32 output layers)."""

    @property
    def observation_size(self) -> int:
        return OWN_FEATURES + OTHER_FEATURES * (self.n_opponents + self.n_teammates)


class GroupedMLP(nn.Module):
    """G independent MLPs on x[..., G, in] (one batched einsum per layer)."""

    features: Sequence[int]
    dtype: str = "float32"

    @nn.compact
    def __call__(self, x):
        groups = x.shape[-2]
        for i, f in enumerate(self.features):
            w = self.param(f"kernel_{i}", nn.initializers.lecun_normal(batch_axis=(0,)), (groups, x.shape[-1], f))
            b = self.param(f"bias_{i}", nn.initializers.zeros, (groups, f))
            x, w, b = (v.astype(self.dtype) for v in (x, w, b))
            x = _lrelu(jnp.einsum("...gi,gio->...go", x, w) + b)
        return x


class SharedMLP(nn.Module):
    features: Sequence[int]
    dtype: str = "float32"

    @nn.compact
    def __call__(self, x):
        for f in self.features:
            x = _lrelu(nn.Dense(f, dtype=self.dtype)(x))
        return x


def _components(cfg: NetworkConfig, obs, action=None):
    """Splits obs[..., D] into own pairs [..., 9, 2(+A)], opponents and teammates [..., n, 6(+A)]."""
    lead = obs.shape[:-1]
    own = obs[..., :OWN_FEATURES].reshape(lead + (OWN_FEATURES // 2, 2))
    others = obs[..., OWN_FEATURES:].reshape(lead + (cfg.n_opponents + cfg.n_teammates, OTHER_FEATURES))
    if action is not None:
        own = jnp.concatenate([own, jnp.broadcast_to(action[..., None, :], own.shape[:-1] + action.shape[-1:])], -1)
        others = jnp.concatenate(
            [others, jnp.broadcast_to(action[..., None, :], others.shape[:-1] + action.shape[-1:])], -1)
    return own, others[..., :cfg.n_opponents, :], others[..., cfg.n_opponents:, :]


class _Body(nn.Module):
    cfg: NetworkConfig

    @nn.compact
    def __call__(self, obs, action=None):
        cfg = self.cfg
        own, opp, mates = _components(cfg, obs, action)
        dt = cfg.dtype
        parts = [GroupedMLP(cfg.head_sizes, dt, name="own_heads")(own).reshape(own.shape[:-2] + (-1,))]
        if cfg.n_opponents:
            if cfg.pool_opponents:
                h = SharedMLP(cfg.head_sizes, dt, name="opponent_head")(opp)
                parts += [jnp.min(h, axis=-2), jnp.max(h, axis=-2)]
            else:
                h = GroupedMLP(cfg.head_sizes, dt, name="opponent_heads")(opp)
                parts.append(h.reshape(h.shape[:-2] + (-1,)))
        if cfg.n_teammates:
            h = GroupedMLP(cfg.head_sizes, dt, name="teammate_heads")(mates)
            parts.append(h.reshape(h.shape[:-2] + (-1,)))
        x = jnp.concatenate(parts, axis=-1)
        for f in cfg.trunk_sizes:
            x = _lrelu(nn.Dense(f, dtype=dt)(x))
        return x


class Actor(nn.Module):
    """obs[..., D] -> action[..., A] in [-1, 1]."""

    cfg: NetworkConfig

    @nn.compact
    def __call__(self, obs):
        x = _Body(self.cfg, name="body")(obs)
        init = nn.initializers.uniform(scale=6e-3)
        out = nn.Dense(self.cfg.action_dim, kernel_init=lambda k, s, d=jnp.float32: init(k, s, d) - 3e-3,
                       bias_init=lambda k, s, d=jnp.float32: init(k, s, d) - 3e-3, name="out")(x.astype(jnp.float32))
        return jnp.tanh(out)


class Critic(nn.Module):
    """(obs[..., D], action[..., A]) -> Q[...]."""

    cfg: NetworkConfig

    @nn.compact
    def __call__(self, obs, action):
        x = _Body(self.cfg, name="body")(obs, action)
        return nn.Dense(1, name="out")(x.astype(jnp.float32))[..., 0]


class TwinCritic(nn.Module):
    """Two independent critics with stacked parameters: (obs, action) -> Q[2, ...]."""

    cfg: NetworkConfig

    @nn.compact
    def __call__(self, obs, action):
        twins = nn.vmap(Critic, variable_axes={"params": 0}, split_rngs={"params": True},
                        in_axes=None, out_axes=0, axis_size=2)
        return twins(self.cfg, name="twins")(obs, action)


def init_params(cfg: NetworkConfig, key: jax.Array):
    """Returns (actor_params, critic_params) for one learner.

    The draws use JAX's original (non-partitionable) threefry, whatever the process's
    `jax_threefry_partitionable`: XLA compiles the initialisation of the 2v2 networks about 2.5x
    faster with it (a 2v2 smoke Trainer's build: 13-20 s against 31-45 s on the 2-core CPU;
    RESULTS.md, fourteenth session). The parameters are still a pure function of the key; nothing
    here is sharded, so partitionability buys nothing. A jax without the setting draws as it does."""
    mode = getattr(jax, "threefry_partitionable", None)
    with mode(False) if mode is not None else contextlib.nullcontext():
        k_a, k_c = jax.random.split(key)
        obs = jnp.zeros((1, cfg.observation_size))
        act = jnp.zeros((1, cfg.action_dim))
        return Actor(cfg).init(k_a, obs)["params"], TwinCritic(cfg).init(k_c, obs, act)["params"]
