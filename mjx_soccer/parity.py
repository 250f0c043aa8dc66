"""Scripted scenarios played in dm_control's boxhead soccer and in mjx_soccer, side by side.

Needs the dev extra (dm-control). Each scenario places the walkers and the ball identically in
both engines on a fixed pitch, applies the same scripted actions, and measures what a player
would notice: walker top speed and time to reach it, turn rate, the ball's speed and travel
after a walker runs into it (from several starts), the ball's rolling deceleration, goal and
throw-in handling. MujocoRunner plays the physics scenarios with the arena's model in MuJoCo's C
engine instead, with any solver settings: with dm_control's (DM_CONTROL_SOLVER) it measures
the model's own differences from dm_control, apart from MJX's cheaper solver settings.
`tests/test_parity.py` asserts the tolerances; `benchmarks/parity_table.py` prints the table.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable

import mujoco
import numpy as np

PITCH = (24.0, 18.0)  # the authors' largest pitch, fixed so that both engines play the same field
FIELD = (PITCH[0] - 32.0 / 6.0, PITCH[1] - 32.0 / 6.0)  # throw-in boundary


@dataclasses.dataclass(frozen=True)
class Setup:
    """Initial placement. heading: direction (rad, world) a walker rolls to under roll=+1."""

    walkers: tuple[tuple[float, float, float], ...]  # (x, y, heading) per player, home then away
    ball: tuple[float, float, float]  # ball centre
    ball_vel: tuple[float, float, float] = (0.0, 0.0, 0.0)
    ball_angvel: tuple[float, float, float] = (0.0, 0.0, 0.0)
    walker_vel: tuple[tuple[float, float], ...] = ()  # initial (vx, vy) per player (default rest)


@dataclasses.dataclass
class Trace:
    """Per control step, after the step."""

    walker_pos: np.ndarray  # [T, A, 2]
    walker_vel: np.ndarray  # [T, A, 2]
    yaw_rate: np.ndarray  # [T, A]  (rad/s about +z)
    ball_pos: np.ndarray  # [T, 3]
    ball_vel: np.ndarray  # [T, 3]
    goal: np.ndarray  # [T] +1 home scored, -1 away scored, 0 none
    done: np.ndarray  # [T] episode ended


def steer_angle(heading: float) -> float:
    """The steer joint angle that makes a walker roll towards heading (see arena.HEAD_BODY_YAW)."""
    return math.pi / 2 - heading


# dm_control side.
def dm_control_env(home: int, away: int, control_timestep: float, time_limit: float = 30.0):
    from dm_control import composer
    from dm_control.locomotion import soccer

    players = [soccer.Player(soccer.Team.HOME, soccer.BoxHead(name=f"home{i}", walker_id=i,
                                                                marker_rgba=soccer.RGBA_BLUE))
               for i in range(home)]
    players += [soccer.Player(soccer.Team.AWAY, soccer.BoxHead(name=f"away{i}", walker_id=i,
                                                                 marker_rgba=soccer.RGBA_RED))
                for i in range(away)]
    task = soccer.Task(players=players, arena=soccer.RandomizedPitch(min_size=PITCH, max_size=PITCH),
                       disable_walker_contacts=True, control_timestep=control_timestep)
    return composer.Environment(task=task, time_limit=time_limit, random_state=0)


def place_dm_control(env, setup: Setup):
    """Resets a dm_control_env and places its walkers and ball as in setup; returns its physics."""
    env.reset()
    physics, task = env.physics, env.task
    for player, (x, y, heading) in zip(task.players, setup.walkers):
        walker = player.walker
        physics.bind(walker._root_joints).qpos = [x, y, 0.0]  # noqa: SLF001
        physics.bind(walker._root_joints).qvel = 0.0  # noqa: SLF001
        for joint in walker.mjcf_model.find_all("joint"):
            physics.bind(joint).qpos = 0.0
            physics.bind(joint).qvel = 0.0
        physics.bind(walker.mjcf_model.find("joint", "steer")).qpos = steer_angle(heading)
    for player, v in zip(task.players, setup.walker_vel):
        physics.bind(player.walker._root_joints).qvel = [v[0], v[1], 0.0]  # noqa: SLF001
    # The ball body's origin is 0.35 below its centre (soccer_ball.py).
    # Its free joint moves that origin, so the centre's velocity is v_origin + w x (0, 0, 0.35).
    offset = np.array([0.0, 0.0, 0.35])
    task.ball.set_pose(physics, np.array(setup.ball) - offset)
    angvel = np.array(setup.ball_angvel)
    task.ball.set_velocity(physics, velocity=np.array(setup.ball_vel) - np.cross(angvel, offset),
                           angular_velocity=angvel)
    physics.forward()
    return physics


def authors_features(env, physics) -> list[dict[int, tuple[float, float]]]:
    """The authors' wrapper (dm_soccer2gym's DmGoalWrapper.getObservation) computed from
    dm_control's own observables of a placed dm_control_env, for the features that
    EnvConfig.features='authors' changes: per player, {observation index: (value, value)} for the
    polar positions (distance over the field's diagonal, angle / 2pi) and at 16 (the sigmoid
    feature, the kickable flag: 0, as at every kick-off). The reference of tests/test_parity.py;
    each player's first opponent only."""
    def ob(walker, name):
        return np.asarray(walker.observables.as_dict(fully_qualified=False)[name]
                          .observation_callable(physics)(), np.float64).reshape(-1)

    first = env.task.players[0].walker
    max_dist = np.linalg.norm(ob(first, "field_front_left")[:2] - ob(first, "field_back_right")[:2])

    def polar(v):
        return float(np.linalg.norm(v) / max_dist), float(np.mod(np.arctan2(v[1], v[0]), 2 * np.pi) / (2 * np.pi))

    out = []
    for p in env.task.players:
        w = p.walker
        ball = -ob(w, "ball_ego_position")[:2]  # the authors negate dm_control's ego positions
        op_goal, tm_goal = -ob(w, "opponent_goal_mid")[:2], -ob(w, "team_goal_mid")[:2]
        f = {0: polar(ball), 6: polar(op_goal), 8: polar(tm_goal), 12: polar(-ball + op_goal),
             14: polar(-ball + tm_goal), 16: (float(1 / (1 + np.exp(-ob(w, "stats_vel_ball_to_goal")[0]))), 0.0)}
        if len(env.task.players) > 1:
            opp = -ob(w, "opponent_0_ego_position")[:2]
            f |= {18: polar(opp), 22: polar(-opp + ball)}
        out.append(f)
    return out


def run_dm_control(env, setup: Setup, actions: Callable[[int], np.ndarray], steps: int) -> Trace:
    physics, task = place_dm_control(env, setup), env.task
    rec = {k: [] for k in ("wp", "wv", "yr", "bp", "bv", "goal", "done")}
    for t in range(steps):
        ts = env.step([np.append(a, 0.0) for a in actions(t)])
        rec["wp"].append([physics.bind(p.walker._root_joints).qpos[:2].copy() for p in task.players])  # noqa: SLF001
        rec["wv"].append([physics.bind(p.walker._root_joints).qvel[:2].copy() for p in task.players])  # noqa: SLF001
        rec["yr"].append([-float(physics.bind(p.walker.mjcf_model.find("joint", "steer")).qvel[0])
                          for p in task.players])
        rec["bp"].append(physics.bind(task.ball.geom).xpos.copy())
        vel = np.zeros(6)  # [angular, linear] of the ball's centre, world frame
        mujoco.mj_objectVelocity(physics.model.ptr, physics.data.ptr, mujoco.mjtObj.mjOBJ_GEOM,
                                 physics.bind(task.ball.geom).element_id, vel, 0)
        rec["bv"].append(vel[3:])
        scorer = task.arena.detected_goal()
        rec["goal"].append(0 if scorer is None else (1 if scorer == scorer.HOME else -1))
        rec["done"].append(ts.last())
        if ts.last():
            break
    return _trace(rec)


def _trace(rec) -> Trace:
    return Trace(walker_pos=np.array(rec["wp"]), walker_vel=np.array(rec["wv"]), yaw_rate=np.array(rec["yr"]),
                 ball_pos=np.array(rec["bp"]), ball_vel=np.array(rec["bv"]), goal=np.array(rec["goal"]),
                 done=np.array(rec["done"]))


# mjx_soccer side.
def scripted_state(env, state, setup: Setup):
    """An EnvState of `env` (on the fixed PITCH) with walkers and ball placed as in setup."""
    lay = env.layout
    qpos = np.array(state.data.qpos)
    qvel = np.zeros(env.mj_model.nv)
    b, bd = lay.ball_qpos, lay.ball_dof
    qpos[b:b + 3] = setup.ball
    qpos[b + 3:b + 7] = (1.0, 0.0, 0.0, 0.0)
    qvel[bd:bd + 3] = setup.ball_vel
    qvel[bd + 3:bd + 6] = setup.ball_angvel
    for i, (x, y, heading) in enumerate(setup.walkers):
        qpos[lay.root_qpos[i]] = (x, y, 0.0)
        qpos[lay.steer_qpos[i]] = steer_angle(heading)
    for i, v in enumerate(setup.walker_vel):
        qvel[lay.root_dof[i, :2]] = v
    return env.place(state, qpos=qpos, qvel=qvel, pitch=np.array(PITCH))


class MjxRunner:
    """Compiles one env's step once and plays scripted setups with it."""

    def __init__(self, home: int, away: int, **options):
        import jax

        from mjx_soccer.env import make

        self.env = make(home, away, **options)
        self.control_timestep = self.env.cfg.control_timestep
        self._step = jax.jit(self.env.step)
        self._state = jax.jit(self.env.reset)(jax.random.PRNGKey(0))

    def initial_state(self, setup: Setup):
        return scripted_state(self.env, self._state, setup)

    def run(self, setup: Setup, actions: Callable[[int], np.ndarray], steps: int) -> Trace:
        lay = self.env.layout
        s = self.initial_state(setup)
        rec = {k: [] for k in ("wp", "wv", "yr", "bp", "bv", "goal", "done")}
        for t in range(steps):
            s = self._step(s, np.asarray(actions(t), np.float32))
            done = bool(s.terminated | s.truncated)
            # A finished match auto-resets, so the last row of a goal scenario is the new kick-off.
            q, v = np.asarray(s.data.qpos), np.asarray(s.data.qvel)
            rec["wp"].append(q[lay.root_qpos[:, :2]])
            rec["wv"].append(v[lay.root_dof[:, :2]])
            rec["yr"].append(-v[lay.steer_dof])
            rec["bp"].append(q[lay.ball_qpos:lay.ball_qpos + 3])
            rec["bv"].append(v[lay.ball_dof:lay.ball_dof + 3])
            m = s.metrics
            rec["goal"].append(int(m["goals/home"]) - int(m["goals/away"]))
            rec["done"].append(done)
            if done:
                break
        return _trace(rec)


class MujocoRunner:
    """The arena's model (mjx_soccer.env.arena, each post and arm its own contact: no stand-ins)
    stepped by MuJoCo's C engine, for the scenarios that only physics decides
    (PHYSICS_SCENARIOS: no goal, throw-in or time limit is played). With DM_CONTROL_SOLVER it
    separates the model's differences from dm_control from those of the solver settings."""

    # Options the scenarios fix: their pitch, control step and 2-D actions; no stand-ins.
    FIXED = ("nearest_contacts", "pitch", "control_timestep", "action_dim")
    # Options of MJX's step (mjx_soccer.env.physics), which MuJoCo's C engine does not run.
    MJX_ONLY = ("unroll_solver", "lean_carry", "block_mass", "impl")

    def __init__(self, home: int, away: int, noslip_iterations: int = 0, noslip_tolerance: float = 1e-6,
                 **options):
        from mjx_soccer.env import arena
        from mjx_soccer.env.config import EnvConfig

        for name in self.FIXED:
            if name in options:
                raise ValueError(f"{name}={options[name]!r} is not allowed: MujocoRunner plays the parity "
                                 f"scenarios, which fix {', '.join(self.FIXED)}")
        for name in self.MJX_ONLY:
            if name in options:
                raise ValueError(f"{name}={options[name]!r} is not allowed: an option of MJX's step, and "
                                 f"MujocoRunner runs MuJoCo's C engine")
        cfg = EnvConfig(home=home, away=away, nearest_contacts=False, **options)
        self.model = arena.build_model(cfg)
        self.model.opt.noslip_iterations = noslip_iterations
        self.model.opt.noslip_tolerance = noslip_tolerance
        self.data = mujoco.MjData(self.model)
        self.layout = arena.make_layout(cfg, self.model)
        self.substeps = int(round(cfg.control_timestep / cfg.physics_timestep))
        self.control_timestep = cfg.control_timestep

    def run(self, setup: Setup, actions: Callable[[int], np.ndarray], steps: int) -> Trace:
        m, d, lay = self.model, self.data, self.layout
        mujoco.mj_resetData(m, d)
        b, bd = lay.ball_qpos, lay.ball_dof
        d.qpos[b:b + 3] = setup.ball
        d.qpos[b + 3:b + 7] = (1.0, 0.0, 0.0, 0.0)
        d.qvel[bd:bd + 3] = setup.ball_vel
        d.qvel[bd + 3:bd + 6] = setup.ball_angvel
        for i, (x, y, heading) in enumerate(setup.walkers):
            d.qpos[lay.root_qpos[i]] = (x, y, 0.0)
            d.qpos[lay.steer_qpos[i]] = steer_angle(heading)
        for i, v in enumerate(setup.walker_vel):
            d.qvel[lay.root_dof[i, :2]] = v
        mujoco.mj_forward(m, d)
        rec = {k: [] for k in ("wp", "wv", "yr", "bp", "bv", "goal", "done")}
        for t in range(steps):
            d.ctrl[:] = np.asarray(actions(t)).reshape(-1)
            mujoco.mj_step(m, d, nstep=self.substeps)
            rec["wp"].append(d.qpos[lay.root_qpos[:, :2]].copy())
            rec["wv"].append(d.qvel[lay.root_dof[:, :2]].copy())
            rec["yr"].append(-d.qvel[lay.steer_dof].copy())
            rec["bp"].append(d.qpos[b:b + 3].copy())
            rec["bv"].append(d.qvel[bd:bd + 3].copy())
            rec["goal"].append(0)
            rec["done"].append(False)
        return _trace(rec)


# dm_control's solver: MuJoCo's defaults (Newton, 100 iterations, 50 line-search steps, Euler with
# implicit damping) and composer's arena.xml (elliptic cone, 5 noslip iterations, noslip tolerance 0).
DM_CONTROL_SOLVER = dict(solver="newton", solver_iterations=100, ls_iterations=50, implicit_damping=True,
                         noslip_iterations=5, noslip_tolerance=0.0)


# The scenarios.
def _const(*action):
    a = np.array(action, dtype=np.float64).reshape(-1, 2)
    return lambda t: a


FAR_BALL = (-PITCH[0] + 6.0, PITCH[1] - 7.0, 0.35)  # well away from every walker below


# The run-in is played from these distances (m) behind its start, and its quantities are the
# means over them: which substep the hit falls on moves the impact by up to 0.7 m/s in dm_control
# and by 0.1-0.7 m/s in MJX (benchmarks/RESULTS.md, eighteenth session), so a single start
# compares two phase-dependent samples.
RUN_IN_OFFSETS = (0.0, 0.03, 0.06, 0.09, 0.12, 0.15, 0.18, 0.21)
RUN_IN_SPEED = f"ball top speed after run-in, mean of {len(RUN_IN_OFFSETS)} starts (m/s)"
RUN_IN_TRAVEL = f"ball travel after 3 s, mean of {len(RUN_IN_OFFSETS)} starts (m)"


def run_in_setup(offset: float) -> Setup:
    """The run-in's start: the walker offset metres further behind its 3 m run-up to the ball."""
    return Setup(((-3.0 - offset, 0.0, 0.0),), (0.0, 0.0, 0.35))


def scenarios(control_timestep: float):
    """name -> (home, away, setups, actions, steps, measure(trace) -> dict of floats).

    setups is a tuple of Setups; a scenario's quantities are the means of measure over them.
    """
    dt = control_timestep
    n = lambda seconds: int(round(seconds / dt))  # noqa: E731

    def speed_stats(tr: Trace):
        speed = np.linalg.norm(tr.walker_vel[:, 0], axis=-1)
        top = speed[-1]
        reach = (np.argmax(speed >= 0.9 * top) + 1) * dt
        return {"speed after 1 s (m/s)": speed[n(1) - 1], "speed after 2 s (m/s)": speed[n(2) - 1],
                "speed after 4 s (m/s)": top, "time to 90% of 4-s speed (s)": reach}

    def turn_stats(tr: Trace):
        rate = tr.yaw_rate[:, 0]
        return {"turn rate, mean over 0.5-1 s (rad/s)": float(np.mean(rate[n(0.5):n(1.0)])),
                "yaw after 1 s (rad)": float(np.sum(rate[:n(1.0)]) * dt)}

    def hit_stats(tr: Trace):
        bspeed = np.linalg.norm(tr.ball_vel[:, :2], axis=-1)
        travel = np.linalg.norm(tr.ball_pos[-1, :2] - np.array([0.0, 0.0]))
        return {RUN_IN_SPEED: float(bspeed.max()), RUN_IN_TRAVEL: float(travel)}

    def roll_stats(tr: Trace):
        # The ball hops a few millimetres as it rolls (in both engines), so its horizontal speed
        # falls in steps, only while it touches the ground: the deceleration is the least-squares
        # slope of the speed over 0.5-2 s. (Until 2026-12-17 it was the difference of the two end
        # samples over 1.5 s, which moved by up to 0.03 m/s^2 with the rounding of one hop: the
        # reference's two-sample value is 1.370, its slope 1.467.)
        bspeed = np.linalg.norm(tr.ball_vel[:, :2], axis=-1)
        window = slice(n(0.5) - 1, n(2))
        t = (np.arange(len(bspeed)) + 1) * dt
        slope = np.polyfit(t[window], bspeed[window], 1)[0]
        return {"ball speed after 0.5 s (m/s)": bspeed[n(0.5) - 1], "ball speed after 2 s (m/s)": bspeed[n(2) - 1],
                "rolling deceleration 0.5-2 s (m/s^2)": float(-slope)}

    def goal_stats(tr: Trace):
        return {"goal step": float(np.argmax(tr.goal != 0) + 1 if np.any(tr.goal != 0) else -1),
                "scorer (+1 home)": float(tr.goal[tr.goal != 0][0] if np.any(tr.goal != 0) else 0),
                "episode ended": float(tr.done[-1])}

    def throw_in_stats(tr: Trace):
        # dm_control throws in at the first step after its field detector saw the ball outside;
        # mjx_soccer at the first step that starts with the ball outside: compare the jump itself.
        start = np.array([2.0, FIELD[1] + 1.0])
        k = int(np.argmax(np.abs(tr.ball_pos[:, 1]) < FIELD[1]))
        before = tr.ball_pos[k - 1, :2] if k > 0 else start
        return {"throw-in shrink x": float(tr.ball_pos[k, 0] / before[0]),
                "throw-in shrink y": float(tr.ball_pos[k, 1] / before[1]),
                "ball height after throw-in (m)": float(tr.ball_pos[k, 2]),
                "ball speed after throw-in (m/s)": float(np.linalg.norm(tr.ball_vel[k]))}

    away_walker = (PITCH[0] - 4.0, -PITCH[1] + 4.0, math.pi)  # parked in a corner
    run_in = tuple(run_in_setup(d) for d in RUN_IN_OFFSETS)
    return {
        "top speed": (1, 0, (Setup(((-16.0, -8.0, 0.0),), FAR_BALL),), _const(1, 0), n(4), speed_stats),
        "turn rate": (1, 0, (Setup(((0.0, 0.0, 0.0),), FAR_BALL),), _const(0, 1), n(1), turn_stats),
        "run into ball": (1, 0, run_in, lambda t: np.array([[1.0 if t < n(1.0) else 0.0, 0.0]]), n(3),
                          hit_stats),
        "ball rolling": (1, 0, (Setup(((-16.0, -14.0, 0.0),), (-10.0, 5.0, 0.35), ball_vel=(6.0, 0.0, 0.0),
                                      ball_angvel=(0.0, 6.0 / 0.35, 0.0)),), _const(0, 0), n(2), roll_stats),
        "goal": (1, 1, (Setup(((0.0, -10.0, 0.0), away_walker), (FIELD[0] - 1.0, 0.0, 0.35),
                              ball_vel=(5.0, 0.0, 0.0), ball_angvel=(0.0, 5.0 / 0.35, 0.0)),),
                 _const(0, 0, 0, 0), n(1), goal_stats),
        "throw-in": (1, 1, (Setup(((0.0, -10.0, 0.0), away_walker), (2.0, FIELD[1] + 1.0, 0.35)),),
                     _const(0, 0, 0, 0), 3, throw_in_stats),
    }


# The scenarios MujocoRunner plays: those that only physics decides.
PHYSICS_SCENARIOS = ("top speed", "turn rate", "run into ball", "ball rolling")

# The arena settings the parity tests cover (tests/test_parity.py) and the README's table shows
# (benchmarks/parity_table.py): the defaults, the solver before CG, and the coarser physics steps
# offered for speed. Each coarser step needs its own check: the run-in impact does not change
# steadily with the step (benchmarks/RESULTS.md, twelfth session).
VARIANTS = {
    "default": {},
    "Newton, 2 iterations": dict(solver="newton", solver_iterations=2),
    # 8 substeps per 0.05 s control step: passes with Newton's 2 iterations, not with CG's 3 or 4.
    "physics 0.00625 s, Newton 2": dict(physics_timestep=0.00625, solver="newton", solver_iterations=2),
    # 6 substeps with the default CG: passes, where 0.00625 s and 0.01 s fail.
    "physics 1/120 s": dict(physics_timestep=1 / 120),
    # The line search before 2026-12-15 (4 steps), which trained the shipped agents before 2026-12-23.
    "line search 4": dict(ls_iterations=4),
}

# Tolerances: absolute or relative bound per quantity, with the reason (see README's table).
TOLERANCES = {
    "speed after 1 s (m/s)": ("rel", 0.05, "same masses, gears, damping and shell-ground friction"),
    "speed after 2 s (m/s)": ("rel", 0.05, "same"),
    "speed after 4 s (m/s)": ("rel", 0.05, "same"),
    "time to 90% of 4-s speed (s)": ("abs", 0.15, "three control steps"),
    "turn rate, mean over 0.5-1 s (rad/s)": ("rel", 0.08, "condim-4 torsional friction kept; cone and "
                                             "solver iterations differ"),
    "yaw after 1 s (rad)": ("rel", 0.08, "same"),
    RUN_IN_SPEED: ("rel", 0.20, "an impact: contact softness and solver iterations change the restitution"),
    RUN_IN_TRAVEL: ("rel", 0.25, "follows the impact speed"),
    "ball speed after 0.5 s (m/s)": ("rel", 0.08, "condim-6 ball-ground rolling friction kept"),
    "ball speed after 2 s (m/s)": ("rel", 0.10, "same"),
    "rolling deceleration 0.5-2 s (m/s^2)": ("rel", 0.10, "same"),
    "goal step": ("abs", 0.0, "goal detected at any physics substep in both"),
    "scorer (+1 home)": ("abs", 0.0, "exact"),
    "episode ended": ("abs", 0.0, "sudden death"),
    "throw-in shrink x": ("range", (0.7, 0.9), "U(0.7, 0.9) per axis in both"),
    "throw-in shrink y": ("range", (0.7, 0.9), "same"),
    "ball height after throw-in (m)": ("range", (0.80, 0.86), "dropped from 0.85 m (centre), stopped"),
    "ball speed after throw-in (m/s)": ("range", (0.0, 0.6), "velocity zeroed, then one step of fall"),
}


# Relative bounds for the arena's model stepped by MuJoCo's C engine with dm_control's solver
# (MujocoRunner with DM_CONTROL_SOLVER; tests/test_parity.py), much tighter than TOLERANCES, which
# also cover MJX's cheaper solver settings: the same model with the same solver plays the same
# game. Measured (2026-12-22): the walker's speeds and turn within 0.04 %, the run-in impact +1.0 %
# and travel +3.1 %; the rolling ball +3.5 % after 0.5 s and a 3.0 % steeper slope. That is the
# ball's frame: dm_control's ball body has its origin at the ball's bottom, ours at its centre,
# and Euler integration moves a free joint's origin along its velocity, so a rolling ball's
# centre dips by r(1 - cos(w dt)) a substep in dm_control (with the origin moved to the bottom,
# the rolling rows match to 0.2 %: benchmarks/RESULTS.md, thirty-second session).
MODEL_TOLERANCES = {
    "speed after 1 s (m/s)": 0.005,
    "speed after 2 s (m/s)": 0.005,
    "speed after 4 s (m/s)": 0.005,
    "time to 90% of 4-s speed (s)": 0.02,  # one control step of 3.25 s is 1.5 %
    "turn rate, mean over 0.5-1 s (rad/s)": 0.005,
    "yaw after 1 s (rad)": 0.005,
    RUN_IN_SPEED: 0.02,
    RUN_IN_TRAVEL: 0.05,
    "ball speed after 0.5 s (m/s)": 0.05,
    "ball speed after 2 s (m/s)": 0.05,
    "rolling deceleration 0.5-2 s (m/s^2)": 0.05,
}


def within(name: str, ours: float, ref: float) -> bool:
    kind, bound, _ = TOLERANCES[name]
    if kind == "rel":
        return abs(ours - ref) <= bound * abs(ref)
    if kind == "abs":
        return abs(ours - ref) <= bound
    lo, hi = bound
    return lo <= ours <= hi and lo <= ref <= hi


def model_within(name: str, ours: float, ref: float) -> bool:
    """Whether a C-engine value with dm_control's solver is within MODEL_TOLERANCES of dm_control's."""
    return abs(ours - ref) <= MODEL_TOLERANCES[name] * abs(ref)


def compare(runners: dict, control_timestep: float, only=None, references: dict | None = None) -> list[dict]:
    """Plays every scenario in dm_control and in each runner.
    runners: label -> {(home, away): MjxRunner or MujocoRunner}, each stepping control_timestep.
    references: a dict that keeps dm_control's values per scenario, for another call to reuse.

    Returns one row per (scenario, quantity) with the reference value and each runner's value.
    """
    for label, by_teams in runners.items():
        for runner in by_teams.values():
            if abs(runner.control_timestep - control_timestep) > 1e-9:
                raise ValueError(f"control_timestep={control_timestep!r} is not allowed: runner {label!r} "
                                 f"steps {runner.control_timestep!r} s")
    rows = []
    dm_envs = {}
    references = {} if references is None else references

    def mean(run, setups, actions, steps, measure):
        per_setup = [measure(run(s, actions, steps)) for s in setups]
        return {q: float(np.mean([m[q] for m in per_setup])) for q in per_setup[0]}

    for name, (home, away, setups, actions, steps, measure) in scenarios(control_timestep).items():
        if only and name not in only:
            continue
        key = (home, away)
        if (name, control_timestep) not in references:
            if key not in dm_envs:
                dm_envs[key] = dm_control_env(home, away, control_timestep)
            references[name, control_timestep] = mean(lambda *a: run_dm_control(dm_envs[key], *a), setups,
                                                      actions, steps, measure)
        ref = references[name, control_timestep]
        ours = {label: mean(r[key].run, setups, actions, steps, measure) for label, r in runners.items()}
        for q, v in ref.items():
            rows.append(dict(scenario=name, quantity=q, dm_control=float(v),
                             **{label: float(o[q]) for label, o in ours.items()}))
    return rows
