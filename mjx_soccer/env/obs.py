"""Observations of paper Table I (shared/REFERENCE.md §2), computed from qpos, qvel and qacc.

Every vector is expressed in the player's own frame (dm_control's head_body frame, whose yaw is
HEAD_BODY_YAW - q_steer) and turned into polar form. Layout for player i, 18 + 6 (n - 1) floats:

    [0:2]   ball position               (dist / diagonal, angle / 2pi)
    [2:4]   own velocity                (tanh magnitude, angle / 2pi)    velocimeter
    [4:6]   own acceleration            (tanh magnitude, angle / 2pi)    accelerometer
    [6:8]   opponent goal position      (dist, angle)
    [8:10]  own goal position           (dist, angle)
    [10:12] ball velocity               (tanh magnitude, angle)          relative, in the own frame
    [12:14] ball -> opponent goal       (dist, angle)
    [14:16] ball -> own goal            (dist, angle)
    [16:18] sigmoid(ball velocity projected on ball -> opponent goal), kickable-ever flag
    then for each other player j (opponents first, then teammates), 6 floats:
            j position (dist, angle), j velocity (tanh magnitude, angle), j -> ball (dist, angle)

The diagonal is the pitch's (v1) or the field's (features='authors': EnvConfig.features, which
also negates the position vectors and projects the ball's world velocity in the sigmoid feature).
Velocities of other bodies are relative to the player's rotating frame, as dm_control's
framelinvel sensors with a reference frame report them. Everything is clipped to [-1, 1].
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from mjx_soccer.env.arena import GOAL_HALF_DEPTH, GOAL_HALF_HEIGHT, HEAD_BODY_YAW, ArenaLayout

OWN_FEATURES = 18
OTHER_FEATURES = 6


class Kinematics(NamedTuple):
    """What observations, rewards and statistics need, for one match.

    All planar (x, y) and in the world frame unless named otherwise.
    """

    pos: jax.Array  # f32[A, 2] walker root positions
    vel: jax.Array  # f32[A, 2]
    acc: jax.Array  # f32[A, 2]
    yaw: jax.Array  # f32[A]   heading of the player's frame
    yaw_rate: jax.Array  # f32[A]
    ball_pos: jax.Array  # f32[3] ball centre
    ball_vel: jax.Array  # f32[3]


def kinematics(layout: ArenaLayout, qpos: jax.Array, qvel: jax.Array, qacc: jax.Array) -> Kinematics:
    root_q = layout.root_qpos[:, :2]
    root_v = layout.root_dof[:, :2]
    return Kinematics(
        pos=qpos[root_q],
        vel=qvel[root_v],
        acc=qacc[root_v],
        yaw=HEAD_BODY_YAW - qpos[layout.steer_qpos],
        yaw_rate=-qvel[layout.steer_dof],
        ball_pos=qpos[layout.ball_qpos:layout.ball_qpos + 3],
        ball_vel=qvel[layout.ball_dof:layout.ball_dof + 3],
    )


def goal_centres(pitch: jax.Array) -> jax.Array:
    """f32[2, 2]: centres (x, y) of the home goal (x < 0) and the away goal (x > 0)."""
    x = pitch[0] - GOAL_HALF_DEPTH
    return jnp.array([[-x, 0.0], [x, 0.0]])


def pitch_diagonal(pitch: jax.Array) -> jax.Array:
    """The longest distance on the pitch (both half-extents doubled)."""
    return 2.0 * jnp.sqrt(pitch[0] ** 2 + pitch[1] ** 2)


def field_diagonal(pitch: jax.Array) -> jax.Array:
    """The diagonal of dm_control's field detector (half-size pitch - 2 GOAL_HALF_DEPTH): the
    authors' max_dist, |field_front_left - field_back_right|."""
    return 2.0 * jnp.sqrt((pitch[0] - 2 * GOAL_HALF_DEPTH) ** 2 + (pitch[1] - 2 * GOAL_HALF_DEPTH) ** 2)


def diagonal(pitch: jax.Array, features: str) -> jax.Array:
    """What distances are divided by under EnvConfig.features."""
    return field_diagonal(pitch) if features == "authors" else pitch_diagonal(pitch)


def _angle(v: jax.Array) -> jax.Array:
    """atan2 mapped to [0, 1); a (near-)zero vector has angle 0 whatever the signs of its zeros."""
    angle = jnp.mod(jnp.arctan2(v[..., 1], v[..., 0]), 2 * jnp.pi) / (2 * jnp.pi)
    tiny = jnp.max(jnp.abs(v), axis=-1) < 1e-9
    return jnp.where(tiny | (angle >= 1.0), 0.0, angle)


def polar_position(v: jax.Array, diagonal: jax.Array) -> jax.Array:
    """[..., 2] -> [..., 2]: (|v| / diagonal, angle / 2pi)."""
    return jnp.stack([jnp.linalg.norm(v, axis=-1) / diagonal, _angle(v)], axis=-1)


def polar_velocity(v: jax.Array) -> jax.Array:
    """[..., 2] -> [..., 2]: (sqrt((tanh^2 vx + tanh^2 vy) / 2), angle / 2pi)."""
    mag = jnp.sqrt((jnp.tanh(v[..., 0]) ** 2 + jnp.tanh(v[..., 1]) ** 2) / 2.0)
    return jnp.stack([mag, _angle(v)], axis=-1)


def to_frame(v: jax.Array, yaw: jax.Array) -> jax.Array:
    """Rotates world vectors v[..., 2] into a frame of heading yaw (broadcast)."""
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    return jnp.stack([c * v[..., 0] + s * v[..., 1], -s * v[..., 0] + c * v[..., 1]], axis=-1)


def _relative_velocity(k: Kinematics, i, target_pos, target_vel):
    """Velocity of a point relative to player i's rotating frame, in world axes."""
    r = target_pos - k.pos[i]
    w = k.yaw_rate[i]
    return target_vel - k.vel[i] - w * jnp.stack([-r[..., 1], r[..., 0]], axis=-1)


def observe(layout: ArenaLayout, k: Kinematics, pitch: jax.Array, kickable_ever: jax.Array,
            features: str, players: range | None = None) -> jax.Array:
    """Returns f32[P, 18 + 6 (A - 1)] observations (features: EnvConfig's) of `players` (indices
    into the A players; all of them by default, P = A)."""
    authors = features == "authors"
    diag = diagonal(pitch, features)
    goals = goal_centres(pitch)
    ball = k.ball_pos[:2]
    num = k.pos.shape[0]
    sign = -1.0 if authors else 1.0  # the authors negate every position vector

    def position(v):
        return polar_position(sign * v, diag)

    def one(i):
        yaw = k.yaw[i]
        team = layout.team[i]
        opp_goal, own_goal = goals[1 - team], goals[team]
        ego = lambda v: to_frame(v, yaw)  # noqa: E731
        ball_vel = ego(_relative_velocity(k, i, ball, k.ball_vel[:2]))
        if authors:  # the ball's world velocity, 3-D direction to the goal's centre (stats_vel_ball_to_goal)
            to_goal = jnp.concatenate([opp_goal, jnp.array([GOAL_HALF_HEIGHT])]) - k.ball_pos
            proj = jnp.dot(k.ball_vel, to_goal) / (jnp.linalg.norm(to_goal) + 1e-6)
        else:  # v1: its velocity relative to the player's rotating frame, in the plane
            to_opp = ego(opp_goal - ball)
            proj = jnp.dot(ball_vel, to_opp) / (jnp.linalg.norm(to_opp) + 1e-6)
        own = jnp.concatenate([
            position(ego(ball - k.pos[i])),
            polar_velocity(ego(k.vel[i])),
            polar_velocity(ego(k.acc[i])),
            position(ego(opp_goal - k.pos[i])),
            position(ego(own_goal - k.pos[i])),
            polar_velocity(ball_vel),
            position(ego(opp_goal - ball)),
            position(ego(own_goal - ball)),
            jnp.stack([jax.nn.sigmoid(proj), kickable_ever[i].astype(jnp.float32)]),
        ])
        if num == 1:
            return own
        j = layout.others[i]
        pos_j = k.pos[j]
        vel_j = _relative_velocity(k, i, pos_j, k.vel[j])
        other = jnp.concatenate([
            position(ego(pos_j - k.pos[i])),
            polar_velocity(ego(vel_j)),
            position(ego(ball[None] - pos_j)),
        ], axis=-1)  # [A-1, 6]
        return jnp.concatenate([own, other.reshape(-1)])

    obs = jnp.stack([one(i) for i in (range(num) if players is None else players)])
    return jnp.clip(obs, -1.0, 1.0)
