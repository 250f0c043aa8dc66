"""The pure-functional MJX soccer environment: reset(key) and step(state, actions) for one match.

Both are jittable and vmappable over matches. A step applies the actions for
control_timestep / physics_timestep physics substeps, detects a goal at any substep (sudden
death: terminated), registers the first ball touch, throws the ball in when it left the field
(at the start of the next step, as dm_control), truncates at the time limit and auto-resets a
finished match with a fresh kick-off, keeping the pre-reset observation in `next_obs`. A match
whose physics goes non-finite is reset the same way and marked truncated, with zero reward and
statistics and its last finite observation in `next_obs`. With EnvConfig.away_features the state
also keeps `away_obs`, the away players' observation in those features, for away policies trained
with them (`EnvState.away_view` gives what the away team acts on either way).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from mujoco import mjx

from mjx_soccer.env import arena, obs as obs_lib, physics, reward as reward_lib
from mjx_soccer.env.config import EnvConfig

TEAMS = ("home", "away")
STAT_NAMES = ("vel_to_ball", "teammate_spread_out", "pass", "interception", "pass_10m",
              "interception_10m", "goals")
METRIC_NAMES = tuple(f"{s}/{t}" for s in STAT_NAMES for t in TEAMS) + (
    "episode_length", "throw_in", "nonfinite")


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class EnvState:
    """State of one match (add leading axes with vmap). Replace fields, never assign."""

    data: mjx.Data  # MJX state; qpos/qvel/qacc are current, derived fields may predate a reset
    # (with lean_carry they are never updated: mjx.make_data's, from the first reset)
    obs: jax.Array  # f32[A, D] observation to act on (after an auto-reset, the new kick-off's)
    next_obs: jax.Array  # f32[A, D] observation the last step reached, before any auto-reset
    away_obs: jax.Array  # f32[away, D]: the away players' obs in EnvConfig.away_features (else [0, D])
    reward: jax.Array  # f32[A]
    terminated: jax.Array  # bool: a goal ended the match (do not bootstrap)
    truncated: jax.Array  # bool: time limit or non-finite physics (bootstrap from next_obs)
    t: jax.Array  # i32: control steps played in the current match
    pitch: jax.Array  # f32[2]: pitch half-extents (length, width) of this match
    kickable_ever: jax.Array  # bool[A]: the ball has been kickable for the player this match
    away_kickable_ever: jax.Array  # bool[A]: the same as away_features counts it (else bool[0])
    prev_d: jax.Array  # f32[A]: normalised player-ball distance at the last step
    prev_big_d: jax.Array  # f32[2]: normalised ball distance to the goal each team scores in
    last_hit: jax.Array  # i32: last player to touch the ball, -1 for none since kick-off/throw-in
    dist_since_hit: jax.Array  # f32: ball path length since the last touch
    dist_between_hits: jax.Array  # f32: path length between the last two touches, -1 for none
    prev_ball_pos: jax.Array  # f32[3]: ball position at the end of the last step
    nonfinite_resets: jax.Array  # i32: matches of this slot reset because physics went non-finite
    key: jax.Array  # PRNG key of this match slot
    metrics: dict[str, jax.Array]  # scalars of the last step (see METRIC_NAMES)

    def replace(self, **changes) -> "EnvState":
        return dataclasses.replace(self, **changes)

    def away_view(self, home: int) -> jax.Array:
        """f32[..., away, D]: what the away team's policies act on, of a state with any leading
        axes: away_obs where the env keeps one (EnvConfig.away_features), else obs's away rows."""
        return self.away_obs if self.away_obs.shape[-2] else self.obs[..., home:, :]


class SoccerEnv:
    """Boxhead soccer in MJX. Build with `mjx_soccer.env.make(home, away, **options)`.

    Players are ordered home first, then away. Actions are f32[num_players, action_size] in
    [-1, 1]: (roll, steer) with the kick fixed to zero, or (roll, steer, kick) with action_dim=3.
    """

    def __init__(self, cfg: EnvConfig):
        self.cfg = cfg
        self.mj_model = arena.build_model(cfg)
        self.layout = arena.make_layout(cfg, self.mj_model)
        self.mjx_model = mjx.put_model(self.mj_model, impl=cfg.impl)
        self._data0 = mjx.make_data(self.mj_model, impl=cfg.impl)

    # Sizes.
    @property
    def num_players(self) -> int:
        return self.cfg.num_players

    @property
    def observation_size(self) -> int:
        return self.cfg.observation_size

    @property
    def action_size(self) -> int:
        return self.cfg.action_dim

    @property
    def team(self) -> np.ndarray:
        """i32[num_players]: 0 for home players, 1 for away players."""
        return self.layout.team

    # Per-match geometry.
    def match_model(self, pitch: jax.Array) -> mjx.Model:
        """The MJX model with goalposts and walker bounds placed for a pitch of half-extents pitch,
        and (nearest_contacts) the stand-ins in place_stand_ins's default places (physics_step
        places them for each substep's positions)."""
        m, lay = self.mjx_model, self.layout
        length, width = pitch[0], pitch[1]
        px = length - 2 * arena.GOAL_HALF_DEPTH
        py = arena.GOAL_WIDTH_RATIO * width
        post_pos = jnp.array([[-1.0, 1.0], [-1.0, -1.0], [1.0, 1.0], [1.0, -1.0]]) * jnp.stack([px, py])
        post_pos = jnp.concatenate([post_pos, jnp.full((4, 1), arena.GOAL_HALF_HEIGHT)], axis=1)
        radius = arena.goal_post_radius(width)
        post_size = jnp.stack([jnp.full(4, radius), jnp.full(4, arena.GOAL_HALF_HEIGHT), jnp.zeros(4)], -1)
        xr = length - arena.SHELL_RADIUS
        yr = width - arena.SHELL_RADIUS
        jnt_range = m.jnt_range.at[lay.root_x_joints].set(jnp.stack([-xr, xr]))
        jnt_range = jnt_range.at[lay.root_y_joints].set(jnp.stack([-yr, yr]))
        geom_size = m.geom_size.at[lay.post_geoms].set(post_size)
        if self.cfg.nearest_contacts:
            geom_size = geom_size.at[lay.post_proxy].set(post_size[0])
        m = m.replace(geom_pos=m.geom_pos.at[lay.post_geoms].set(post_pos), geom_size=geom_size, jnt_range=jnt_range)
        return self.place_stand_ins(m) if self.cfg.nearest_contacts else m

    def place_stand_ins(self, model: mjx.Model, qpos: jax.Array | None = None) -> mjx.Model:
        """nearest_contacts: model (a match_model) with the stand-in post on the goalpost nearest
        the ball of qpos and each walker's stand-in arm on its arm on the ball's side (without
        qpos: the first post and the left arms)."""
        lay = self.layout
        posts = model.geom_pos[lay.post_geoms]
        post, left = jnp.zeros((), jnp.int32), jnp.ones(self.num_players, bool)
        if qpos is not None:
            ball = qpos[lay.ball_qpos:lay.ball_qpos + 2]
            post = jnp.argmin(jnp.sum((posts[:, :2] - ball) ** 2, axis=-1))
            k = obs_lib.kinematics(lay, qpos, jnp.zeros(model.nv), jnp.zeros(model.nv))
            local = obs_lib.to_frame(ball - k.pos, k.yaw)  # [A, 2]: the ball in each player's frame
            gap = jnp.sum((local[:, None] - jnp.asarray(lay.arm_centres)) ** 2, axis=-1)  # [A, 2]
            left = gap[:, 0] <= gap[:, 1]
        arm = jnp.where(left, lay.arms[:, 0], lay.arms[:, 1])
        geom_pos = model.geom_pos.at[lay.post_proxy].set(posts[post])
        geom_pos = geom_pos.at[lay.arm_proxies].set(model.geom_pos[arm])
        return model.replace(geom_pos=geom_pos, geom_quat=model.geom_quat.at[lay.arm_proxies].set(model.geom_quat[arm]))

    # Reset.
    def _kickoff(self, key: jax.Array) -> tuple[jax.Array, jax.Array]:
        """Draws (pitch f32[2], qpos) for a fresh kick-off without overlapping bodies."""
        cfg, lay = self.cfg, self.layout
        (min_l, min_w), (max_l, max_w) = cfg.pitch_range
        k_size, k_ball, k_walk, k_yaw = jax.random.split(key, 4)
        u = jax.random.uniform(k_size, (2,))
        if cfg.keep_aspect_ratio:
            u = jnp.full((2,), u[0])
        pitch = jnp.array([min_l, min_w]) + u * jnp.array([max_l - min_l, max_w - min_w])
        spawn = cfg.spawn_ratio * pitch
        n, a = cfg.kickoff_candidates, cfg.num_players
        ball = jax.random.uniform(k_ball, (n, 2), minval=-spawn, maxval=spawn)
        walkers = jax.random.uniform(k_walk, (n, a, 2), minval=-spawn, maxval=spawn)
        yaw = jax.random.uniform(k_yaw, (n, a), minval=-jnp.pi, maxval=jnp.pi)
        clear = arena.BALL_RADIUS + arena.WALKER_REACH
        ok = jnp.all(jnp.linalg.norm(walkers - ball[:, None], axis=-1) > clear, axis=-1)
        if cfg.walker_contacts and a > 1:
            gap = jnp.linalg.norm(walkers[:, :, None] - walkers[:, None], axis=-1)
            gap = gap + jnp.eye(a) * 1e3
            ok &= jnp.all(gap > 2 * arena.WALKER_REACH, axis=(-1, -2))
        pick = jnp.argmax(ok)
        qpos = jnp.asarray(self.mj_model.qpos0, dtype=jnp.float32)
        b = lay.ball_qpos
        qpos = qpos.at[b:b + 3].set(jnp.append(ball[pick], arena.KICKOFF_BALL_Z + arena.BALL_RADIUS))
        qpos = qpos.at[b + 3:b + 7].set(jnp.array([1.0, 0.0, 0.0, 0.0]))
        qpos = qpos.at[lay.root_qpos[:, 0]].set(walkers[pick, :, 0])
        qpos = qpos.at[lay.root_qpos[:, 1]].set(walkers[pick, :, 1])
        qpos = qpos.at[lay.root_qpos[:, 2]].set(0.0)
        qpos = qpos.at[lay.steer_qpos].set(yaw[pick])
        return pitch, qpos

    def reset(self, key: jax.Array) -> EnvState:
        """A fresh match: pitch size and kick-off drawn from key."""
        key, k_kick = jax.random.split(key)
        pitch, qpos = self._kickoff(k_kick)
        zeros = jnp.zeros(self.mj_model.nv)
        data = self._data0.replace(qpos=qpos, qvel=zeros, qacc=zeros, qacc_warmstart=zeros,
                                   ctrl=jnp.zeros(self.mj_model.nu), time=jnp.zeros(()))
        return self._fresh_state(data, pitch, key, nonfinite_resets=jnp.zeros((), jnp.int32))

    def place(self, state: EnvState, *, qpos: jax.Array | None = None, qvel: jax.Array | None = None,
              pitch: jax.Array | None = None) -> EnvState:
        """Returns a fresh-match state with the given qpos, qvel and pitch (scripted scenarios).

        The episode clock, ball-touch trackers and kickable flags restart; qacc is zeroed.
        """
        data = state.data
        nv = self.mj_model.nv
        data = data.replace(qpos=data.qpos if qpos is None else jnp.asarray(qpos, jnp.float32),
                            qvel=jnp.zeros(nv) if qvel is None else jnp.asarray(qvel, jnp.float32),
                            qacc=jnp.zeros(nv), qacc_warmstart=jnp.zeros(nv))
        pitch = state.pitch if pitch is None else jnp.asarray(pitch, jnp.float32)
        return self._fresh_state(data, pitch, state.key, state.nonfinite_resets)

    def _fresh_state(self, data, pitch, key, nonfinite_resets) -> EnvState:
        lay = self.layout
        k = obs_lib.kinematics(lay, data.qpos, data.qvel, data.qacc)
        d, big_d = reward_lib.distances(lay, k, pitch, self.cfg.features)
        kickable, _ = self._kickable(d, None, self.cfg.features)
        observation = obs_lib.observe(lay, k, pitch, kickable, self.cfg.features)
        away_obs, away_kickable = self._away_observation(k, pitch, None)
        a = self.num_players
        return EnvState(
            data=data, obs=observation, next_obs=observation, away_obs=away_obs, reward=jnp.zeros(a),
            terminated=jnp.zeros((), bool), truncated=jnp.zeros((), bool), t=jnp.zeros((), jnp.int32),
            pitch=pitch, kickable_ever=kickable, away_kickable_ever=away_kickable, prev_d=d, prev_big_d=big_d,
            last_hit=jnp.full((), -1, jnp.int32), dist_since_hit=jnp.zeros(()),
            dist_between_hits=jnp.full((), -1.0, jnp.float32), prev_ball_pos=data.qpos[lay.ball_qpos:lay.ball_qpos + 3],
            nonfinite_resets=nonfinite_resets, key=key,
            metrics={name: jnp.zeros(()) for name in METRIC_NAMES},
        )

    def _kickable(self, d: jax.Array, before: jax.Array | None, features: str) -> tuple[jax.Array, jax.Array]:
        """(ever, seen): the kickable flags after this step and those the observation shows, as
        `features` counts them from d (its normalised player-ball distances). v1 counts this step
        and a ball within reach at kick-off; the authors' wrapper counts nothing at kick-off and
        observes before it rewards, so it shows the previous step's flag. before: the flags
        before this step; None at a kick-off."""
        near = d <= self.cfg.kickable_distance
        if before is None:
            ever = jnp.zeros_like(near) if features == "authors" else near
            return ever, ever
        ever = before | near
        return ever, (before if features == "authors" else ever)

    def _away_observation(self, k: obs_lib.Kinematics, pitch: jax.Array, kickable_before: jax.Array | None):
        """(away_obs, away_kickable_ever) under EnvConfig.other_away_features, empty without one:
        the away players' observation and every player's kickable flags as those features count
        them (_kickable, over their diagonal). kickable_before: the flags before this step; None
        at a kick-off."""
        f = self.cfg.other_away_features
        if f is None:
            return jnp.zeros((0, self.observation_size)), jnp.zeros((0,), bool)
        d, _ = reward_lib.distances(self.layout, k, pitch, f)
        ever, seen = self._kickable(d, kickable_before, f)
        away = range(self.cfg.home, self.num_players)
        return obs_lib.observe(self.layout, k, pitch, seen, f, players=away), ever

    # Step.
    def _check_actions(self, actions: jax.Array) -> None:
        want = (self.num_players, self.action_size)
        if tuple(actions.shape) != want:
            raise ValueError(f"actions of shape {tuple(actions.shape)} are not allowed: expected {want} "
                             f"(num_players, action_size) for one match; vmap over matches")

    def _ctrl(self, actions: jax.Array) -> jax.Array:
        return jnp.clip(actions, -1.0, 1.0).reshape(-1)  # actuators are per player: roll, steer[, kick]

    def _throw_in(self, key, data, pitch):
        """dm_control's throw-in: a ball outside the field is moved inwards, dropped, stopped.

        A ball inside a goal box (only possible when placed there) is left to be scored.
        """
        b, bd = self.layout.ball_qpos, self.layout.ball_dof
        ball = data.qpos[b:b + 3]
        field = pitch - 2 * arena.GOAL_HALF_DEPTH
        off = jnp.any(jnp.abs(ball[:2]) >= field) & (self._goal(ball, pitch) == 0)
        shrink = jax.random.uniform(key, (2,), minval=0.7, maxval=0.9)
        thrown = jnp.append(ball[:2] * shrink, arena.THROW_IN_BALL_Z + arena.BALL_RADIUS)
        qpos = data.qpos.at[b:b + 3].set(jnp.where(off, thrown, ball))
        qvel = data.qvel.at[bd:bd + 6].set(jnp.where(off, 0.0, data.qvel[bd:bd + 6]))
        return data.replace(qpos=qpos, qvel=qvel), off

    def _goal(self, ball: jax.Array, pitch: jax.Array) -> jax.Array:
        """i32: +1 if the ball centre is strictly inside the away goal (home scores), -1 if inside
        the home goal (away scores), else 0."""
        length, width = pitch[0], pitch[1]
        in_y = jnp.abs(ball[1]) < arena.GOAL_WIDTH_RATIO * width
        in_z = (ball[2] > 0.0) & (ball[2] < 2 * arena.GOAL_HALF_HEIGHT)
        depth = 2 * arena.GOAL_HALF_DEPTH
        in_away = (ball[0] > length - depth) & (ball[0] < length) & in_y & in_z
        in_home = (ball[0] < -(length - depth)) & (ball[0] > -length) & in_y & in_z
        return jnp.where(in_home, -1, jnp.where(in_away, 1, 0)).astype(jnp.int32)

    def _touches(self, data: mjx.Data) -> jax.Array:
        """bool[A]: players whose geoms touch the ball in data's contacts."""
        contact = data._impl.contact
        geom = contact.geom
        lay = self.layout
        with_ball = (geom[:, 0] == lay.ball_geom) | (geom[:, 1] == lay.ball_geom)
        other = jnp.where(geom[:, 0] == lay.ball_geom, geom[:, 1], geom[:, 0])
        owner = jnp.asarray(lay.geom_player)[other]
        active = with_ball & (contact.dist < 0) & (owner >= 0)
        players = jnp.arange(self.num_players)
        return jnp.any(active[None, :] & (owner[None, :] == players[:, None]), axis=1)

    def physics_step(self, data: mjx.Data, pitch: jax.Array):
        """Runs the substeps of one control step. Returns (data, scored i32, first_touch i32).

        The pitch's model is built once; with nearest_contacts each substep places the stand-in
        post and arms for its own positions (in 5 ms the ball moves millimetres).

        The scan carries all of mjx.Data (with lean_carry only qpos, qvel, the warm start and the
        clock, the rest rebuilt from data at each substep); each substep's goal and touches are scan outputs,
        reduced afterwards. (A scalar accumulator in the carry would start unbatched under vmap and
        make JAX batch the whole substep twice: 15-25 % of an env step's tracing, 2-core CPU.)"""
        match = self.match_model(pitch)

        def substep(d, _):
            model = self.place_stand_ins(match, d.qpos) if self.cfg.nearest_contacts else match
            d = physics.step(model, d, self.cfg.unroll_solver, self.cfg.block_mass)
            b = self.layout.ball_qpos
            return d, (self._goal(d.qpos[b:b + 3], pitch), self._touches(d))

        if self.cfg.lean_carry:  # only the state crosses substeps; the rest is rebuilt from data
            def lean(carry, x):
                qpos, qvel, warm, time = carry
                d, out = substep(data.replace(qpos=qpos, qvel=qvel, qacc_warmstart=warm, time=time), x)
                return (d.qpos, d.qvel, d.qacc_warmstart, d.time), out

            carry = (data.qpos, data.qvel, data.qacc_warmstart, data.time)
            (qpos, qvel, warm, time), (goals, touches) = jax.lax.scan(lean, carry, None, length=self.cfg.n_substeps)
            # Euler sets the warm start to the step's solved acceleration, so it is qacc too.
            data = data.replace(qpos=qpos, qvel=qvel, qacc=warm, qacc_warmstart=warm, time=time)
        else:
            data, (goals, touches) = jax.lax.scan(substep, data, None, length=self.cfg.n_substeps)
        scored = goals[jnp.argmax(goals != 0)]  # the first substep's goal (0 if none)
        touched = jnp.any(touches, axis=1)  # [substeps]
        first = jnp.where(jnp.any(touched), jnp.argmax(touches[jnp.argmax(touched)]), -1).astype(jnp.int32)
        return data, scored, first

    def step(self, state: EnvState, actions: jax.Array) -> EnvState:
        """One control step of one match; auto-resets a finished match (see module docstring)."""
        self._check_actions(actions)
        cfg, lay = self.cfg, self.layout
        key, k_throw, k_reset = jax.random.split(state.key, 3)
        data, thrown = self._throw_in(k_throw, state.data, state.pitch)
        last_hit = jnp.where(thrown, -1, state.last_hit)
        data = data.replace(ctrl=self._ctrl(actions))
        data, scored, first = self.physics_step(data, state.pitch)

        finite = jnp.all(jnp.isfinite(data.qpos)) & jnp.all(jnp.isfinite(data.qvel))
        k = obs_lib.kinematics(lay, data.qpos, data.qvel, data.qacc)
        d, big_d = reward_lib.distances(lay, k, state.pitch, cfg.features)
        rew = reward_lib.reward(cfg, lay, scored=scored, d=d, prev_d=state.prev_d, big_d=big_d,
                                prev_big_d=state.prev_big_d, kickable_before=state.kickable_ever)
        kickable_ever, seen = self._kickable(d, state.kickable_ever, cfg.features)
        observation = obs_lib.observe(lay, k, state.pitch, seen, cfg.features)
        away_obs, away_kickable_ever = self._away_observation(k, state.pitch, state.away_kickable_ever)

        # Ball-touch bookkeeping (dm_control SoccerBall.after_step) and behaviour statistics.
        ball_pos = k.ball_pos
        hit = first >= 0
        team = jnp.asarray(lay.team)
        had_hit = last_hit >= 0
        dist_between = jnp.where(hit, jnp.where(had_hit, state.dist_since_hit, -1.0), state.dist_between_hits)
        travelled = jnp.linalg.norm(ball_pos - state.prev_ball_pos)
        dist_since = jnp.where(hit, 0.0, jnp.where(had_hit, state.dist_since_hit + travelled, 0.0))
        new_team = team[jnp.maximum(first, 0)]
        old_team = team[jnp.maximum(last_hit, 0)]
        passed = hit & had_hit & (first != last_hit) & (new_team == old_team)
        intercepted = hit & had_hit & (new_team != old_team)
        far = dist_between > 10.0
        # A match whose physics went non-finite measured nothing: its statistics count zero, its
        # reward is zero and its next_obs is the last finite observation (the step's start), so
        # that a learner's target bootstraps from a state the match really was in.
        metrics = {name: jnp.where(finite, v, 0.0)
                   for name, v in self._metrics(k, scored, passed, intercepted, far, new_team).items()}
        metrics.update(episode_length=(state.t + 1).astype(jnp.float32), throw_in=thrown.astype(jnp.float32),
                       nonfinite=(~finite).astype(jnp.float32))

        terminated = (scored != 0) & finite
        t = state.t + 1
        truncated = ((t >= cfg.max_episode_steps) & ~terminated) | ~finite
        observation = jnp.where(finite, observation, state.obs)
        away_obs = jnp.where(finite, away_obs, state.away_obs)
        rew = jnp.where(finite, rew, 0.0)
        stepped = EnvState(
            data=data, obs=observation, next_obs=observation, away_obs=away_obs, reward=rew, terminated=terminated,
            truncated=truncated, t=t, pitch=state.pitch, kickable_ever=kickable_ever,
            away_kickable_ever=away_kickable_ever, prev_d=d,
            prev_big_d=big_d, last_hit=jnp.where(hit, first, last_hit), dist_since_hit=dist_since,
            dist_between_hits=dist_between, prev_ball_pos=ball_pos,
            nonfinite_resets=state.nonfinite_resets + (~finite).astype(jnp.int32), key=key, metrics=metrics)
        return self._auto_reset(stepped, k_reset)

    def _metrics(self, k, scored, passed, intercepted, far, new_team) -> dict[str, jax.Array]:
        lay = self.layout
        team = jnp.asarray(lay.team)
        to_ball = k.ball_pos[:2] - k.pos
        unit = to_ball / (jnp.linalg.norm(to_ball, axis=-1, keepdims=True) + 1e-7)
        vel_to_ball = jnp.sum(unit * k.vel, axis=-1)  # [A]
        gaps = jnp.linalg.norm(k.pos[:, None] - k.pos[None], axis=-1)
        mates = (team[:, None] == team[None]) & ~np.eye(self.num_players, dtype=bool)
        n_mates = jnp.maximum(mates.sum(-1), 1)
        spread = (jnp.where(mates, gaps, 0.0).sum(-1) / n_mates > 5.0) & (mates.sum(-1) > 0)
        out = {}
        for t_idx, t_name in enumerate(TEAMS):
            members = team == t_idx
            count = max(int(np.sum(lay.team == t_idx)), 1)
            mine = new_team == t_idx
            out[f"vel_to_ball/{t_name}"] = jnp.sum(jnp.where(members, vel_to_ball, 0.0)) / count
            out[f"teammate_spread_out/{t_name}"] = jnp.sum(jnp.where(members, spread, 0.0)) / count
            out[f"pass/{t_name}"] = (passed & mine).astype(jnp.float32)
            out[f"interception/{t_name}"] = (intercepted & mine).astype(jnp.float32)
            out[f"pass_10m/{t_name}"] = (passed & mine & far).astype(jnp.float32)
            out[f"interception_10m/{t_name}"] = (intercepted & mine & far).astype(jnp.float32)
            out[f"goals/{t_name}"] = (scored == (1 if t_idx == 0 else -1)).astype(jnp.float32)
        return out

    def _auto_reset(self, s: EnvState, key: jax.Array) -> EnvState:
        """Replaces a finished match by a fresh kick-off; reward, flags, next_obs and metrics stay."""
        done = s.terminated | s.truncated
        pitch, qpos = self._kickoff(key)
        nv = self.mj_model.nv
        data = s.data.replace(
            qpos=jnp.where(done, qpos, s.data.qpos),
            qvel=jnp.where(done, jnp.zeros(nv), s.data.qvel),
            qacc=jnp.where(done, jnp.zeros(nv), s.data.qacc),
            qacc_warmstart=jnp.where(done, jnp.zeros(nv), s.data.qacc_warmstart),
            time=jnp.where(done, 0.0, s.data.time))
        fresh = self._fresh_state(data, pitch, s.key, s.nonfinite_resets)
        keep = ("data", "next_obs", "reward", "terminated", "truncated", "nonfinite_resets", "key", "metrics")
        merged = {}
        for f in dataclasses.fields(EnvState):
            new, old = getattr(fresh, f.name), getattr(s, f.name)
            if f.name in keep:
                merged[f.name] = data if f.name == "data" else old
            else:
                merged[f.name] = jax.tree.map(lambda a, b: jnp.where(done, a, b), new, old)
        return EnvState(**merged)


def make(home: int = 1, away: int = 0, **options: Any) -> SoccerEnv:
    """Builds the soccer env for home-vs-away players; options are EnvConfig fields."""
    known = {f.name for f in dataclasses.fields(EnvConfig)} - {"home", "away"}
    unknown = sorted(set(options) - known)
    if unknown:
        raise ValueError(f"unknown env option {unknown[0]!r}: allowed options are {sorted(known)}")
    return SoccerEnv(EnvConfig(home=home, away=away, **options))


def vmap_matches(fn, ndim: int):
    """fn (of one match's arguments) mapped over ndim leading axes, e.g. [seeds, matches, ...], as
    ONE vmap over the flattened axes; returns the outputs with those axes restored.

    Equal to ndim nested jax.vmap calls, but each vmap level batches every scan and while loop of
    MJX's physics step again when it is traced (a 1v1 env step under two vmaps traced in 9.7 s
    against 5.6 s under one, 2-core CPU), and that tracing is part of every program's compilation."""
    def mapped(*args):
        lead = jax.tree.leaves(args)[0].shape[:ndim]
        flat = jax.tree.map(lambda x: x.reshape((math.prod(lead),) + x.shape[ndim:]), args)  # also empty leaves
        return jax.tree.map(lambda x: x.reshape(lead + x.shape[1:]), jax.vmap(fn)(*flat))
    return mapped
