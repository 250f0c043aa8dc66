"""Frozen policies: how an agent trained in one match format reads another, and policy files.

An agent's network fixes how many opponent and teammate blocks it reads (NetworkConfig). Placed in
a larger match (a 1v0 agent as the 1v1 opponent, two 1v1 agents as the 2v2 opponent team), member
m of its team reads its own 18 features, the opponent blocks m, m+1, ... (cyclically: the paper's
1v1 agents in 2v2 each observe one fixed opponent) and its first teammates.

Policy files (msgpack, written atomically by mjx_soccer.checkpoint.save_params) hold actor
parameters with leading axes named by meta["axes"]: ("seed", "learner") for the snapshots and
final policies a run writes, ("agent",) for selected agents and teams.
"""

from __future__ import annotations

import os
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from mjx_soccer.agents.networks import Actor, NetworkConfig
from mjx_soccer.env.obs import OTHER_FEATURES, OWN_FEATURES

RUN_AXES = ("seed", "learner")
AGENT_AXES = ("agent",)
SELECTED_FILE = "selected.msgpack"
SHIPPED_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "shipped")
SHIPPED = "shipped:"  # spec prefix of the agents that come with the package (shipped/MANIFEST.json)


def view_indices(net: NetworkConfig, member: int, n_opponents: int, n_teammates: int) -> np.ndarray:
    """i32[net.observation_size]: the features of a match observation that `net` reads.

    The match observation has n_opponents then n_teammates blocks of OTHER_FEATURES after the
    player's own features (mjx_soccer.env.obs)."""
    if net.n_opponents > n_opponents or net.n_teammates > n_teammates:
        raise ValueError(f"a network for {net.n_opponents} opponents and {net.n_teammates} teammates cannot play "
                         f"a match with {n_opponents} opponents and {n_teammates} teammates")
    blocks = [(member + k) % n_opponents for k in range(net.n_opponents)]
    blocks += [n_opponents + k for k in range(net.n_teammates)]
    idx = list(range(OWN_FEATURES))
    for b in blocks:
        start = OWN_FEATURES + OTHER_FEATURES * b
        idx += list(range(start, start + OTHER_FEATURES))
    return np.asarray(idx, np.int32)


def team_actions(net: NetworkConfig, params, obs: jax.Array, n_opponents: int, n_teammates: int) -> jax.Array:
    """Deterministic actions of a team whose members all use `net`.

    params: [n, ...] one actor per member; obs: f32[..., n, D] the members' match observations.
    Returns f32[..., n, action_dim]."""
    actor = Actor(net)
    acts = []
    for m in range(obs.shape[-2]):
        idx = view_indices(net, m, n_opponents, n_teammates)
        p = jax.tree.map(lambda x, m=m: x[m], params)
        acts.append(actor.apply({"params": p}, obs[..., m, idx]))
    return jnp.stack(acts, axis=-2)


def match_actions(home_net: NetworkConfig, away_net: NetworkConfig | None, home, away, obs: jax.Array,
                  n_home: int, n_away: int, away_obs: jax.Array | None = None) -> jax.Array:
    """Deterministic actions of both teams of a match: obs f32[..., n_home + n_away, D] (home
    players first, as the env orders them) -> f32[..., n_home + n_away, action_dim]. away_obs:
    f32[..., n_away, D], what the away team acts on instead of obs's away rows (EnvState.away_view)."""
    acts = team_actions(home_net, home, obs[..., :n_home, :], n_opponents=n_away, n_teammates=n_home - 1)
    if not n_away:
        return acts
    away_obs = obs[..., n_home:, :] if away_obs is None else away_obs
    away_acts = team_actions(away_net, away, away_obs, n_opponents=n_home, n_teammates=n_away - 1)
    return jnp.concatenate([acts, away_acts], axis=-2)


def net_from_meta(meta: dict) -> NetworkConfig:
    return NetworkConfig(head_sizes=tuple(meta["head_sizes"]), trunk_sizes=tuple(meta["trunk_sizes"]),
                         n_opponents=meta["n_opponents"], n_teammates=meta["n_teammates"],
                         pool_opponents=meta["pool_opponents"])


def net_meta(net: NetworkConfig) -> dict:
    return {"head_sizes": list(net.head_sizes), "trunk_sizes": list(net.trunk_sizes), "n_opponents": net.n_opponents,
            "n_teammates": net.n_teammates, "pool_opponents": net.pool_opponents}


def load_agents(path: str):
    """Returns (params [N, ...] as jax arrays, NetworkConfig, meta, names) of a policy file.

    `names` describe the agents ("seed0/learner0" for run files, meta["names"] otherwise)."""
    from mjx_soccer.checkpoint import load_params
    from mjx_soccer.config import reason

    params, meta = load_params(path)
    try:  # a msgpack of params and meta that save_params did not write (no arrays, meta of another shape)
        axes = tuple(meta.get("axes", RUN_AXES))
        lead = tuple(np.shape(jax.tree.leaves(params)[0])[:len(axes)])
        n = int(np.prod(lead))
        flat = jax.tree.map(lambda x: jnp.asarray(np.reshape(x, (n,) + np.shape(x)[len(axes):])), params)
        if axes == RUN_AXES:
            names = [f"seed{s}/learner{l}" for s in range(lead[0]) for l in range(lead[1])]
        else:
            names = list(meta.get("names", [f"agent{i}" for i in range(n)]))
        net = net_from_meta(meta)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as e:
        raise ValueError(f"{path!r} is not a policy file (its params or meta are not a policy's): {reason(e)}") from None
    return flat, net, meta, names


def save_agents(path: str, params, net: NetworkConfig, names: list[str], meta: dict) -> None:
    """Saves agents stacked on a leading axis [N] (a selected agent, N=1, or team, N=2)."""
    from mjx_soccer.checkpoint import save_params

    save_params(path, params, {**meta, **net_meta(net), "axes": list(AGENT_AXES), "names": list(names)})


def shipped_names() -> list[str]:
    """The stages whose selected agent or team ships with the package ("1v0", "1v1", "2v2")."""
    return sorted(f[:-len(".msgpack")] for f in os.listdir(SHIPPED_DIR) if f.endswith(".msgpack"))


def resolve(spec: str) -> str:
    """A policy file path from `spec`: a file, a run directory holding a selection, or
    shipped:STAGE for the agent or team of that stage that ships with the package."""
    if spec.startswith(SHIPPED):
        stage, names = spec.removeprefix(SHIPPED), shipped_names()
        if stage not in names:
            raise FileNotFoundError(f"{spec!r} is not allowed: one of "
                                    f"{', '.join(SHIPPED + n for n in names)}")
        return os.path.join(SHIPPED_DIR, stage + ".msgpack")
    if os.path.isdir(spec):
        path = os.path.join(spec, SELECTED_FILE)
        if not os.path.exists(path):
            raise FileNotFoundError(f"{spec!r} is a directory without {SELECTED_FILE}: "
                                    f"run `python -m mjx_soccer.select {spec}` first, or name a policy file")
        return path
    if not os.path.isfile(spec):
        raise FileNotFoundError(f"{spec!r} does not exist: a run directory or a .msgpack policy file")
    return spec


def load_spec(spec: str):
    """(params [N, ...], NetworkConfig, meta, names) of a policy spec: a run directory (its
    selected agent or team), a policy file, shipped:STAGE (resolve), or SPEC@I for agent I of a
    file with several (a run's final_policy.msgpack@3: seed 3)."""
    path, _, pick = spec.partition("@")
    params, net, meta, names = load_agents(resolve(path))
    if pick:
        if not pick.isdigit() or int(pick) >= len(names):
            raise ValueError(f"{spec!r}: the index after @ must be an agent index below {len(names)}")
        i = int(pick)
        params, names = jax.tree.map(lambda x: x[i:i + 1], params), [names[i]]
    return params, net, meta, names


def features_of(meta: dict) -> str:
    """EnvConfig.features of the observation a policy file's agents were trained on ('v1' for the
    files written before the option, among them the agents shipped before 2026-12-23)."""
    return meta.get("features", "v1")


def spec_features(spec: str) -> str:
    """features_of the policy file a spec names (load_spec's specs)."""
    from mjx_soccer.checkpoint import load_params
    return features_of(load_params(resolve(spec.partition("@")[0]))[1])


class Team(NamedTuple):
    """A frozen team (load_team): actor params [size, ...], their NetworkConfig, one name per
    position, and the features (EnvConfig.features) the agents were trained with and act on
    (train.load_opponents' Team(None, None, [], None): no team, in 1v0)."""
    params: Any
    net: NetworkConfig | None
    names: list
    features: str | None


def load_team(spec: str, size: int) -> Team:
    """The Team of `size` from a policy spec (load_spec), with the features its agents were
    trained with (features_of), which it must act on. A single agent fills a team of two by
    playing both positions."""
    params, net, meta, names = load_spec(spec)
    features = features_of(meta)
    n = len(names)
    if n == size:
        return Team(params, net, names, features)
    if n == 1:
        return Team(jax.tree.map(lambda x: jnp.repeat(x, size, axis=0), params), net, names * size, features)
    either = "" if size == 1 else " (or one, who plays every position)"
    raise ValueError(f"{spec!r} holds {n} agents ({', '.join(names)}): a side of this match format "
                     f"plays {size}{either}; pick one with @0 to @{n - 1}")


def load_playing_team(spec: str, size: int, n_opponents: int) -> Team:
    """load_team, checked to play a match against n_opponents (ValueError naming spec if its
    network cannot read that match's observation)."""
    team = load_team(spec, size)
    try:
        view_indices(team.net, 0, n_opponents, size - 1)
    except ValueError as e:
        raise ValueError(f"{spec!r}: {e}") from None
    return team
