"""Per-player rewards: the paper's dense reward (Eqs. 1-3), its sparse reward (Eq. 4), and 'team':
the dense reward shared within each team (every player gets its team's mean).

Team l (0 home, 1 away) scores in goal 1 - l. With d the player-ball distance and D^l the
ball's distance to the goal where team l scores, both divided by the pitch's diagonal (or the
field's: EnvConfig.features='authors'):

    goal scored        +alpha for the scoring team, -alpha for the other
    first kickable     beta - 0.1                      (d <= lambda, never kickable before)
    kickable before    1.2 (dD^{1-l} - dD^l) - dd - 0.1
    otherwise          -dd - 0.1

With 'team', each player's reward is the mean of these over its team's players (a cooperative
MARL team reward: a player is no longer paid for its own run at the ball alone, so one may hold
back while its teammate goes; the goal term is the team's already). With one player a team, as
in 1v0 and 1v1, it is the dense reward.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjx_soccer.env.arena import ArenaLayout
from mjx_soccer.env.config import EnvConfig
from mjx_soccer.env.obs import Kinematics, diagonal, goal_centres


def distances(layout: ArenaLayout, k: Kinematics, pitch: jax.Array, features: str) -> tuple[jax.Array, jax.Array]:
    """Returns (d f32[A], D f32[2]): normalised player-ball distances and ball-to-goal distances,
    D[l] being the distance to the goal where team l scores (over EnvConfig.features' diagonal)."""
    diag = diagonal(pitch, features)
    ball = k.ball_pos[:2]
    d = jnp.linalg.norm(k.pos - ball, axis=-1) / diag
    goals = goal_centres(pitch)  # [home goal, away goal]; home scores in the away goal
    scoring_goal = goals[::-1]
    big_d = jnp.linalg.norm(scoring_goal - ball, axis=-1) / diag
    return d, big_d


def reward(cfg: EnvConfig, layout: ArenaLayout, *, scored: jax.Array, d: jax.Array, prev_d: jax.Array,
           big_d: jax.Array, prev_big_d: jax.Array, kickable_before: jax.Array) -> jax.Array:
    """Returns f32[A] rewards.

    Args:
      scored: i32 scalar: 0 no goal, +1 home scored, -1 away scored.
      d, prev_d: f32[A] normalised player-ball distance after and before the step.
      big_d, prev_big_d: f32[2] normalised ball distance to the goal where team l scores.
      kickable_before: bool[A] the ball was kickable for the player at an earlier step.
    """
    team = jnp.asarray(layout.team)
    sign = jnp.where(team == 0, 1.0, -1.0)  # +1 for home, -1 for away
    goal = sign * scored.astype(jnp.float32)  # +1 if the player's team scored, -1 if conceded
    if cfg.reward == "sparse":
        return goal
    dd = d - prev_d
    d_big = big_d - prev_big_d  # [2]
    ball_term = 1.2 * (d_big[1 - team] - d_big[team])
    first_kickable = (~kickable_before) & (d <= cfg.kickable_distance)
    shaped = jnp.where(first_kickable, cfg.beta - 0.1,
                       jnp.where(kickable_before, ball_term - dd - 0.1, -dd - 0.1))
    if cfg.reward == "team":  # a weighted sum, not a matmul: exact f32 (no TF32 on a GPU)
        shaped = jnp.sum(jnp.asarray(team_mean(layout.team)) * shaped, axis=-1)
    return jnp.where(scored != 0, cfg.alpha * goal, shaped)


def team_mean(team: np.ndarray) -> np.ndarray:
    """f32[A, A]: row i averages over player i's team (team: i32[A], 0 home, 1 away)."""
    same = np.equal.outer(team, team).astype(np.float32)
    return same / same.sum(axis=1, keepdims=True)
