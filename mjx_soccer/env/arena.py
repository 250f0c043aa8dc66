"""The boxhead soccer arena as a parameterised MJCF model, with its static index tables.

Geometry, masses, joints, damping, gears, frictions and condims follow dm_control 1.0.50's
`locomotion/soccer` (BoxHead walker, SoccerBall, RandomizedPitch); see shared/REFERENCE.md §1.
Speed choices, each covered by the parity tests (tests/test_parity.py):

* every geom has contype = conaffinity = 0 and only explicit <pair>s collide: ball-ground
  (condim 6: the ball's rolling friction is what stops it), shell-ground (condim 4: torsional
  friction sets the turn rate), ball-shell and ball-arms, ball-goalposts;
* the pitch walls are limits on the walkers' root slide joints (the ball never reaches a wall:
  it is thrown in as soon as it leaves the field, 5.3 m before the wall);
* with the paper's 2-D action the kick slide joint (which then rests on its limit) is welded;
* with `nearest_contacts` (the default) the ball collides with one invisible stand-in post, placed
  on the goalpost nearest the ball, and one invisible stand-in arm per walker, placed on the arm
  on the ball's side, instead of four posts and two arms each: `SoccerEnv.place_stand_ins` places
  them at every physics substep (tests/test_env.py checks the game is the same).

The pitch size is drawn per match, so the goalposts' positions and sizes and the root-joint
ranges are set per match by `SoccerEnv.match_model` (the model holds them for the largest pitch).
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from mjx_soccer.env.config import EnvConfig

# dm_control pitch constants (pitch.py).
GOAL_HALF_DEPTH = 32.0 / 6.0 / 2.0  # _SIDE_WIDTH / 2
GOAL_HALF_HEIGHT = 32.0 / 6.0 / 2.0
GOAL_WIDTH_RATIO = 0.33  # goal half-width / pitch half-width
GOALPOST_RELATIVE_SIZE = 0.07
# BoxHead and ball constants (boxhead.xml, soccer_ball.py).
BALL_RADIUS = 0.35
SHELL_RADIUS = 0.35
WALKER_REACH = float(np.hypot(0.8, 0.03) + 0.1)  # arm tip distance from the walker's axis
KICKOFF_BALL_Z = 0.5  # dm_control places the ball body's origin (its bottom) here
THROW_IN_BALL_Z = 0.5
ROLL_GEAR = -60.0  # BoxHead(roll_gear=-60) overrides the XML's -30
STEER_GEAR = 55.0
KICK_GEAR = 1200.0
HEAD_BODY_YAW = -np.pi / 2  # head_body quat '1 0 0 -1'; the steer axis is -z

_BALL_FRICTION = "0.7 0.7 0.075 0.075 0.075"  # the ball has priority 1: its values win
_SHELL_GROUND_FRICTION = "1 1 0.02 0.02 0.02"  # max(shell (.5,.02,.02), ground (1,.005,1e-4))
_SHELL_SHELL_FRICTION = "0.5 0.5 0.02 0.02 0.02"


def player_names(cfg: EnvConfig) -> list[str]:
    """Players in order: home first, then away (dm_control's names)."""
    return [f"home{i}" for i in range(cfg.home)] + [f"away{i}" for i in range(cfg.away)]


def goal_post_radius(width: float) -> float:
    return GOALPOST_RELATIVE_SIZE * (2 * GOAL_HALF_DEPTH + GOAL_WIDTH_RATIO * width) / 3.0


PROXY_RGBA = "0 0 0 0"  # stand-in contact geoms are invisible: the real ones are drawn
PROXY_GROUP = 4  # and in a group that MuJoCo's viewers hide by default


def _walker_xml(name: str, cfg: EnvConfig, rgba: str, x_range: float, y_range: float) -> str:
    proxy = ""
    if cfg.nearest_contacts:  # massless; place_stand_ins puts it on arm_l's or arm_r's place
        proxy = (f'\n          <geom name="{name}/arm_proxy" type="capsule" fromto="0 .35 -.7 .03 .8 -.7" '
                 f'size=".1" mass="0" rgba="{PROXY_RGBA}" group="{PROXY_GROUP}"/>')
    kick = ""
    if cfg.action_dim == 3:
        kick = (f'<joint name="{name}/kick" type="slide" axis="0 0 -1" damping="100" limited="true" '
                f'range="0 .4" solimplimit=".95 .99 .001" springref="-.4"/>')
    return f"""
    <body name="{name}/root">
      <inertial pos="0 0 0" mass="1e-5" diaginertia="1e-11 1e-11 1e-11"/>
      <joint name="{name}/root_x" type="slide" axis="1 0 0" limited="true" range="-{x_range} {x_range}"/>
      <joint name="{name}/root_y" type="slide" axis="0 1 0" limited="true" range="-{y_range} {y_range}"/>
      <joint name="{name}/root_z" type="slide" axis="0 0 1"/>
      <body name="{name}/head_body" pos="0 0 1" quat="1 0 0 -1">
        <joint name="{name}/steer" type="hinge" axis="0 0 -1" damping="4"/>
        <geom name="{name}/head" type="box" size=".2 .2 .1" mass="20" rgba="{rgba}"/>
        <body name="{name}/egocentric_camera" pos="0 0 0.4" xyaxes="0 -1 0 0 0 1">
          <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
          <geom name="{name}/eye_l" type="cylinder" pos="-.14 -.4 -.171" size=".06 .2" mass="0" rgba="1 1 1 1" group="1"/>
          <geom name="{name}/eye_r" type="cylinder" pos=".14 -.4 -.171" size=".06 .2" mass="0" rgba="1 1 1 1" group="1"/>
        </body>
        <body name="{name}/torso" pos="0 0 0.05">
          {kick}
          <geom name="{name}/arm_l" type="capsule" fromto="0 .35 -.7 .03 .8 -.7" size=".1" density="10" rgba="{rgba}"/>
          <geom name="{name}/arm_r" type="capsule" fromto="0 -.35 -.7 .03 -.8 -.7" size=".1" density="10" rgba="{rgba}"/>{proxy}
          <body name="{name}/ball" pos="0 0 -0.7">
            <joint name="{name}/roll" type="hinge" axis="0 1 0" damping="2"/>
            <geom name="{name}/shell" type="sphere" size="{SHELL_RADIUS}" density="100" rgba="{rgba}"/>
          </body>
        </body>
      </body>
    </body>"""


def build_mjcf(cfg: EnvConfig) -> str:
    """Returns the arena's MJCF for cfg's team sizes and options (largest pitch of its range)."""
    (_, _), (max_len, max_wid) = cfg.pitch_range
    names = player_names(cfg)
    cone = {"pyramidal": "pyramidal", "elliptic": "elliptic"}[cfg.cone]
    solver = {"newton": "Newton", "cg": "CG"}[cfg.solver]
    walkers = "".join(
        _walker_xml(n, cfg, "0.2 0.2 1 1" if n.startswith("home") else "1 0.2 0.2 1",
                    max_len - SHELL_RADIUS, max_wid - SHELL_RADIUS) for n in names)
    post_r = goal_post_radius(max_wid)
    posts, posts_xyz = [], []
    for goal, sx in (("home_goal", -1), ("away_goal", 1)):
        for side, sy in (("left_post", 1), ("right_post", -1)):
            pos = (sx * (max_len - 2 * GOAL_HALF_DEPTH), sy * GOAL_WIDTH_RATIO * max_wid, GOAL_HALF_HEIGHT)
            posts_xyz.append(f"{pos[0]} {pos[1]} {pos[2]}")
            posts.append(f'<geom name="{goal}/{side}" type="capsule" pos="{pos[0]} {pos[1]} {pos[2]}" '
                         f'size="{post_r} {GOAL_HALF_HEIGHT}" rgba="1 1 1 1"/>')
    all_posts = ("home_goal/left_post", "home_goal/right_post", "away_goal/left_post", "away_goal/right_post")
    if cfg.nearest_contacts:
        posts.append(f'<geom name="post_proxy" type="capsule" pos="{posts_xyz[0]}" size="{post_r} {GOAL_HALF_HEIGHT}" '
                     f'rgba="{PROXY_RGBA}" group="{PROXY_GROUP}"/>')
    ball_condim = 6 if cfg.full_ball_condim else 3
    pairs = ['<pair geom1="ball" geom2="ground" condim="6" friction="%s" solref="0.02 1"/>' % _BALL_FRICTION]
    for p in ("post_proxy",) if cfg.nearest_contacts else all_posts:
        pairs.append(f'<pair geom1="ball" geom2="{p}" condim="{ball_condim}" friction="{_BALL_FRICTION}" solref="0.02 1"/>')
    arms = ("arm_proxy",) if cfg.nearest_contacts else ("arm_l", "arm_r")
    ball_parts = ("shell",) + arms + (("head",) if cfg.ball_head_contacts else ())
    for n in names:
        pairs.append(f'<pair geom1="{n}/shell" geom2="ground" condim="4" friction="{_SHELL_GROUND_FRICTION}"/>')
        for part in ball_parts:
            pairs.append(f'<pair geom1="ball" geom2="{n}/{part}" condim="{ball_condim}" '
                         f'friction="{_BALL_FRICTION}" solref="0.02 1"/>')
        if cfg.walker_post_contacts:
            for p in ("home_goal/left_post", "home_goal/right_post", "away_goal/left_post", "away_goal/right_post"):
                pairs.append(f'<pair geom1="{n}/shell" geom2="{p}" condim="4" friction="{_SHELL_GROUND_FRICTION}"/>')
    if cfg.walker_contacts:
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                pairs.append(f'<pair geom1="{a}/shell" geom2="{b}/shell" condim="4" friction="{_SHELL_SHELL_FRICTION}"/>')
    pairs_xml = "\n    ".join(pairs)
    posts_xml = "\n    ".join(posts)
    return f"""<mujoco model="mjx_soccer_{cfg.home}v{cfg.away}">
  <compiler angle="radian" fusestatic="true" autolimits="true"/>
  <option timestep="{cfg.physics_timestep}" solver="{solver}" iterations="{cfg.solver_iterations}"
          ls_iterations="{cfg.ls_iterations}" cone="{cone}" integrator="Euler">
    <flag eulerdamp="{'enable' if cfg.implicit_damping else 'disable'}"/>
  </option>
  <default>
    <geom contype="0" conaffinity="0"/>
  </default>
  <visual><global offwidth="1280" offheight="960"/><map znear="0.05" zfar="200"/></visual>
  <worldbody>
    <light pos="0 0 40" dir="0 0 -1" directional="true"/>
    <camera name="top_down" pos="0 0 60" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <geom name="ground" type="plane" size="{max_len} {max_wid} 0.5" rgba="0.31 0.68 0.22 1"/>
    {posts_xml}
    <body name="ball" pos="0 0 {KICKOFF_BALL_Z + BALL_RADIUS}">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="{BALL_RADIUS}" mass="0.045" rgba="1 1 1 1"/>
    </body>{walkers}
  </worldbody>
  <contact>
    {pairs_xml}
  </contact>
  <actuator>
{_actuators_xml(cfg, names)}
  </actuator>
</mujoco>
"""


def _actuators_xml(cfg: EnvConfig, names: list[str]) -> str:
    lines = []
    for n in names:  # per player, in action order: roll, steer[, kick]
        lines.append(f'    <motor name="{n}/roll" joint="{n}/roll" gear="{ROLL_GEAR}" ctrlrange="-1 1"/>')
        lines.append(f'    <motor name="{n}/steer" joint="{n}/steer" gear="{STEER_GEAR}" ctrlrange="-1 1"/>')
        if cfg.action_dim == 3:
            lines.append(f'    <motor name="{n}/kick" joint="{n}/kick" gear="{KICK_GEAR}" ctrlrange="-1 1"/>')
    return "\n".join(lines)


@dataclasses.dataclass(frozen=True)
class ArenaLayout:
    """Static addresses into qpos, qvel and the geom table, worked out once from the MjModel."""

    team: np.ndarray  # i32[A]: 0 home, 1 away
    root_qpos: np.ndarray  # i32[A, 3]: root_x, root_y, root_z
    root_dof: np.ndarray  # i32[A, 3]
    steer_qpos: np.ndarray  # i32[A]
    steer_dof: np.ndarray  # i32[A]
    ball_qpos: int  # start of the ball's free joint (pos 3, quat 4)
    ball_dof: int  # start of the ball's free joint dofs (lin 3, ang 3)
    ball_geom: int
    post_geoms: np.ndarray  # i32[4]: home left, home right, away left, away right
    root_x_joints: np.ndarray  # i32[A]
    root_y_joints: np.ndarray  # i32[A]
    geom_player: np.ndarray  # i32[ngeom]: the player owning each geom, -1 for none
    others: np.ndarray  # i32[A, A-1]: for each player, opponents then teammates
    # The stand-in post and each walker's stand-in arm (nearest_contacts; else -1 and empty), each
    # walker's two arms (left, right), and the arms' centres in the player's frame (x: heading)
    post_proxy: int
    arm_proxies: np.ndarray  # i32[A]
    arms: np.ndarray  # i32[A, 2]
    arm_centres: np.ndarray  # f32[2, 2]

    def __hash__(self):  # the layout is derived from the (hashable) config it is built for
        return id(self)


def make_layout(cfg: EnvConfig, model: mujoco.MjModel) -> ArenaLayout:
    names = player_names(cfg)

    def jid(n):
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)

    def gid(n):
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n)

    root = np.array([[jid(f"{n}/root_{ax}") for ax in "xyz"] for n in names], dtype=np.int32)
    steer = np.array([jid(f"{n}/steer") for n in names], dtype=np.int32)
    ball = jid("ball")
    geom_player = np.full(model.ngeom, -1, dtype=np.int32)
    parts = ("head", "arm_l", "arm_r", "shell", "eye_l", "eye_r") + (("arm_proxy",) if cfg.nearest_contacts else ())
    for i, n in enumerate(names):
        for part in parts:
            geom_player[gid(f"{n}/{part}")] = i
    arms = np.array([[gid(f"{n}/arm_l"), gid(f"{n}/arm_r")] for n in names], dtype=np.int32)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)  # qpos0: walker 0's root at its body origin, heading HEAD_BODY_YAW - q_steer
    yaw = HEAD_BODY_YAW - data.qpos[model.jnt_qposadr[steer[0]]]
    rot = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])  # world -> player frame
    root_xy = data.xpos[model.jnt_bodyid[root[0, 0]]][:2]
    arm_centres = np.stack([rot @ (data.geom_xpos[g][:2] - root_xy) for g in arms[0]]).astype(np.float32)
    team = np.array([0] * cfg.home + [1] * cfg.away, dtype=np.int32)
    others = []
    for i in range(cfg.num_players):
        opp = [j for j in range(cfg.num_players) if team[j] != team[i]]
        mates = [j for j in range(cfg.num_players) if team[j] == team[i] and j != i]
        others.append(opp + mates)
    return ArenaLayout(
        team=team,
        root_qpos=model.jnt_qposadr[root].astype(np.int32),
        root_dof=model.jnt_dofadr[root].astype(np.int32),
        steer_qpos=model.jnt_qposadr[steer].astype(np.int32),
        steer_dof=model.jnt_dofadr[steer].astype(np.int32),
        ball_qpos=int(model.jnt_qposadr[ball]),
        ball_dof=int(model.jnt_dofadr[ball]),
        ball_geom=gid("ball"),
        post_geoms=np.array([gid(f"{g}/{s}") for g in ("home_goal", "away_goal")
                             for s in ("left_post", "right_post")], dtype=np.int32),
        root_x_joints=root[:, 0],
        root_y_joints=root[:, 1],
        geom_player=geom_player,
        others=np.array(others, dtype=np.int32).reshape(cfg.num_players, cfg.num_players - 1),
        post_proxy=gid("post_proxy") if cfg.nearest_contacts else -1,
        arm_proxies=np.array([gid(f"{n}/arm_proxy") for n in names] if cfg.nearest_contacts else [], dtype=np.int32),
        arms=arms,
        arm_centres=arm_centres,
    )


def build_model(cfg: EnvConfig) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(build_mjcf(cfg))
