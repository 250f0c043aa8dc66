"""Jitted matches between frozen teams: expected goal differences and behaviour statistics.

`Matches(env_cfg, home_net, away_net)(home, away, key, episodes)` plays `episodes` complete
matches for every pairing p of home team home[p] against away team away[p] (parameters stacked
[P, team size, ...]) in one compiled call, and returns per-pairing means.

Every pairing gets `slots` parallel match slots. A slot that finishes a match starts the
pairing's next one while fewer than `episodes` have been started; the loop stops when every
started match has finished. Each pairing's result is therefore the mean over exactly its first
`episodes` kick-offs, each played to its end (a goal or the time limit), which is unbiased; and a
long match holds up only its own slot instead of a whole batch of fixed-length rollouts.
"""

from __future__ import annotations

import functools
import math

import jax
import jax.numpy as jnp
import numpy as np

from mjx_soccer.agents.networks import NetworkConfig
from mjx_soccer.agents.policy import match_actions
from mjx_soccer.env import SoccerEnv, vmap_matches
from mjx_soccer.env.config import EnvConfig
from mjx_soccer.env.soccer import TEAMS

RATE_STATS = ("vel_to_ball", "teammate_spread_out")  # per-step values: per-episode means
EVENT_STATS = ("pass", "interception", "pass_10m", "interception_10m", "goals")  # per-episode counts
RESULT_NAMES = ("goal_diff", "episode_length", "episodes") + tuple(
    f"{s}/{t}" for s in ("success",) + RATE_STATS + EVENT_STATS for t in TEAMS)


def success_se(rate: float, matches: float) -> float:
    """The standard error of a success rate measured over `matches` independent matches, each
    scored in or not: sqrt(p (1 - p) / n) (0 without matches)."""
    return math.sqrt(max(rate * (1.0 - rate), 0.0) / matches) if matches > 0 else 0.0


def payoff_se(c: int, pairings: dict, ordered: bool) -> list[list[float]] | None:
    """[c][c] standard errors of the payoff entries. A match ends at its first goal (sudden
    death), so its goal difference is -1, 0 or 1 and a pairing's variance per match is
    s_home + s_away - goal_diff^2 from its rates; None if a pairing's rates contradict that.
    Unordered: A[i, j] is the pairing's mean; ordered: (R[i, j] - R[j, i]) / 2, and 0 on the diagonal."""
    var = np.zeros((c, c))  # of each played pairing's mean
    for n, (i, j) in enumerate(pairings["pairs"]):
        home, away, diff = (pairings[k][n] for k in ("success/home", "success/away", "goal_diff"))
        if home + away > 1 + 1e-6:
            return None
        var[i, j] = max(home + away - diff ** 2, 0.0) / max(pairings["episodes"][n], 1.0)
    v = (var + var.T) / 4 if ordered else var + var.T
    np.fill_diagonal(v, 0.0)
    return np.sqrt(v).tolist()


class Matches:
    """Compiled matches of one format (env_cfg.home vs env_cfg.away players)."""

    def __init__(self, env_cfg: EnvConfig, home_net: NetworkConfig, away_net: NetworkConfig | None = None,
                 slots: int = 16384):
        if env_cfg.away and away_net is None:
            raise ValueError(f"a {env_cfg.home}v{env_cfg.away} match needs the away team's network")
        self.env = SoccerEnv(env_cfg)
        self.home_net, self.away_net = home_net, away_net
        self.slots = slots
        self._play = jax.jit(self.play, static_argnums=(3, 4))

    def slots_per_pairing(self, pairings: int, episodes: int) -> int:
        return max(1, min(episodes, math.ceil(self.slots / pairings)))

    def __call__(self, home, away, key: jax.Array, episodes: int) -> dict[str, jax.Array]:
        """home: [P, home size, ...] actor parameters; away: [P, away size, ...] (None in 1v0).

        Returns {name: f32[P]} for RESULT_NAMES: goal_diff (home minus away goals per match),
        success/<team> (share of matches the team scored in), episode_length (control steps), the
        per-step means vel_to_ball and teammate_spread_out, and per-match counts of passes,
        interceptions (plain and 10 m) and goals, each per team."""
        pairings = jax.tree.leaves(home)[0].shape[0]
        return self._play(home, away, key, episodes, self.slots_per_pairing(pairings, episodes))

    def _actions(self, home, away, state):  # params [pairings, ...], state [pairings, k]
        cfg = self.env.cfg
        return jax.vmap(functools.partial(match_actions, self.home_net, self.away_net, n_home=cfg.home,
                                          n_away=cfg.away))(home, away, state.obs, away_obs=state.away_view(cfg.home))

    def play(self, home, away, key, episodes: int, k: int):
        """The matches as a traceable function (k slots per pairing), for use inside other programs."""
        env = self.env
        pairings = jax.tree.leaves(home)[0].shape[0]
        state = vmap_matches(env.reset, 2)(jax.random.split(key, (pairings, k)))
        zeros = jnp.zeros((pairings, k))
        per_step = ("length",) + tuple(f"{s}/{t}" for s in RATE_STATS + EVENT_STATS for t in TEAMS)
        carry = dict(
            state=state,
            counted=jnp.broadcast_to(jnp.arange(k) < episodes, (pairings, k)),
            started=jnp.full((pairings,), min(k, episodes), jnp.int32),
            current={n: zeros for n in per_step},
            total={n: jnp.zeros(pairings) for n in RESULT_NAMES},
        )

        def body(c):
            s = vmap_matches(env.step, 2)(c["state"], self._actions(home, away, c["state"]))
            done = s.terminated | s.truncated
            m = s.metrics
            cur = {"length": c["current"]["length"] + 1.0}
            cur |= {n: c["current"][n] + m[n] for n in per_step[1:]}
            finished = (done & c["counted"]).astype(jnp.float32)
            length = cur["length"]
            ep = {"episode_length": length, "episodes": jnp.ones_like(length),
                  "goal_diff": cur["goals/home"] - cur["goals/away"]}
            for t in TEAMS:
                ep[f"success/{t}"] = (cur[f"goals/{t}"] > 0).astype(jnp.float32)
                ep |= {f"{st}/{t}": cur[f"{st}/{t}"] / length for st in RATE_STATS}
                ep |= {f"{st}/{t}": cur[f"{st}/{t}"] for st in EVENT_STATS}
            total = {n: c["total"][n] + jnp.sum(finished * ep[n], axis=1) for n in RESULT_NAMES}
            rank = jnp.cumsum(done, axis=1) - 1
            new_counted = done & (c["started"][:, None] + rank < episodes)
            started = jnp.minimum(c["started"] + jnp.sum(done, axis=1), episodes)
            counted = jnp.where(done, new_counted, c["counted"])
            cur = {n: jnp.where(done, 0.0, v) for n, v in cur.items()}
            return dict(state=s, counted=counted, started=started, current=cur, total=total)

        out = jax.lax.while_loop(lambda c: jnp.any(c["counted"]), body, carry)["total"]
        n = out["episodes"]
        return {name: (v if name == "episodes" else v / jnp.maximum(n, 1.0)) for name, v in out.items()}
