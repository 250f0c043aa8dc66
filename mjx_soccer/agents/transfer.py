"""An actor of one match format as the starting actor of another (TrainConfig.init_actor).

The networks (mjx_soccer.agents.networks) read each observation component through its own head
and concatenate the heads' outputs into the trunk, so an agent trained with fewer opponents or
teammates carries over component by component: its own heads, trunk and output layer are copied;
an opponent or teammate head it has is copied to the same block of the larger network; a head
it lacks starts as the larger network's fresh one with zero trunk rows, so that it adds nothing
until training grows them. Where the larger network pools its opponents (2v2: one shared head,
element-wise min and max) and the agent has one opponent head, that head becomes the shared one
and its trunk rows are split half to the min and half to the max block.

The starting actor therefore acts exactly as the agent does on the agent's own view of the
match (its own features and its opponents and teammates in order, as a frozen agent reads a
larger match: policy.view_indices with member 0), when the pooled opponents it did not see
coincide with the one it did (min = max); otherwise it reads them by their midrange.

The paper trains every stage from scratch and carries knowledge across stages only through
experience sharing, since each stage has another observation space; this is not the paper's,
but a lever to try.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from mjx_soccer.agents.networks import NetworkConfig
from mjx_soccer.env.obs import OWN_FEATURES

OWN_HEADS = OWN_FEATURES // 2  # one head per own (x, y) pair


def _blocks(net: NetworkConfig) -> dict[str, int]:
    """Trunk-input blocks of head_sizes[-1] rows each, in the body's concatenation order."""
    return {"own": OWN_HEADS, "opponents": 2 if net.pool_opponents and net.n_opponents else net.n_opponents,
            "teammates": net.n_teammates}


def check_transfer(src: NetworkConfig, dst: NetworkConfig) -> None:
    """ValueError, naming what differs, if an actor of network `src` cannot start one of `dst`."""
    for name in ("head_sizes", "trunk_sizes", "action_dim"):
        if getattr(src, name) != getattr(dst, name):
            raise ValueError(f"an actor with {name}={getattr(src, name)} cannot start one with "
                             f"{name}={getattr(dst, name)}: the layer sizes must match")
    if src.n_opponents > dst.n_opponents or src.n_teammates > dst.n_teammates:
        raise ValueError(f"an actor for {src.n_opponents} opponents and {src.n_teammates} teammates cannot start "
                         f"one for {dst.n_opponents} and {dst.n_teammates}: it must read no more players")
    if src.pool_opponents and src.n_opponents and not dst.pool_opponents:
        raise ValueError("an actor that pools its opponents cannot start one with a head per opponent")
    if src.n_opponents > 1 and dst.pool_opponents and not src.pool_opponents:
        raise ValueError(f"an actor with {src.n_opponents} opponent heads cannot start one that pools its "
                         f"opponents: only a single opponent head becomes the shared one")


def transfer_actor(src_params, src: NetworkConfig, dst: NetworkConfig, fresh):
    """The actor parameters of network `dst` that start from `src_params` (one actor of network
    `src`, no leading axes); `fresh`: an initialised dst actor (networks.init_params) whose heads
    fill what src lacks. ValueError if src's layers differ or it reads more players than dst."""
    check_transfer(src, dst)
    if src == dst:
        return jax.tree.map(jnp.asarray, src_params)
    s, f = src_params["body"], fresh["body"]
    # the own heads and the trunk past its first layer (Dense_1, ...) as they are
    body = {k: v for k, v in s.items() if k == "own_heads" or (k.startswith("Dense_") and k != "Dense_0")}
    h = dst.head_sizes[-1]
    kernel = s["Dense_0"]["kernel"]
    src_rows = {}  # block name -> [n blocks, h, trunk] of src's first trunk layer
    start = 0
    for name, n in _blocks(src).items():
        src_rows[name] = kernel[start:start + n * h].reshape(n, h, kernel.shape[1])
        start += n * h
    rows = []
    for name, n in _blocks(dst).items():
        have = src_rows[name]
        if name == "opponents" and dst.pool_opponents and n:
            if src.pool_opponents:  # the same shared head, min and max
                body["opponent_head"], block = s["opponent_head"], have
            elif src.n_opponents:  # one head: shared; its rows half to min and half to max
                body["opponent_head"] = {f"Dense_{i}": {"kernel": s["opponent_heads"][f"kernel_{i}"][0],
                                                        "bias": s["opponent_heads"][f"bias_{i}"][0]}
                                         for i in range(len(dst.head_sizes))}
                block = jnp.concatenate([have, have]) / 2
            else:
                body["opponent_head"], block = f["opponent_head"], jnp.zeros((n, h, kernel.shape[1]))
        else:
            key = {"own": "own_heads", "opponents": "opponent_heads", "teammates": "teammate_heads"}[name]
            m = have.shape[0]
            if name != "own" and n:
                body[key] = {k: jnp.concatenate([s[key][k], f[key][k][m:]]) if m else f[key][k] for k in f[key]}
            block = jnp.concatenate([have, jnp.zeros((n - m, h, kernel.shape[1]))])
        rows.append(block.reshape(n * h, kernel.shape[1]))
    body["Dense_0"] = {"kernel": jnp.concatenate(rows), "bias": s["Dense_0"]["bias"]}
    return {"body": body, "out": src_params["out"]}
