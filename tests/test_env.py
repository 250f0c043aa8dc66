"""The MJX soccer env: shapes, determinism, rules, rewards, statistics, symmetry, stability."""

import math

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

from mjx_soccer.env import METRIC_NAMES, EnvConfig, make
from mjx_soccer.env import arena
from mjx_soccer.parity import FIELD, PITCH, Setup, scripted_state, steer_angle

SHAPES = [(1, 0), (1, 1), (2, 2)]


def diagonal(features: str) -> float:
    """What the test pitch's distances are divided by: the field's diagonal under the authors'
    features, the pitch's under v1 (written out here, not read from mjx_soccer.env.obs)."""
    return 2 * math.hypot(*(FIELD if features == "authors" else PITCH))


PITCH_DIAG = diagonal("v1")


def placed(c, setup):
    return scripted_state(c.env, c.reset(jax.random.PRNGKey(0)), setup)


def still(c):
    return jnp.zeros((c.env.num_players, c.env.action_size))


@pytest.mark.parametrize("home,away", SHAPES)
def test_shapes_and_ranges(compiled, home, away):
    c = compiled(home, away)
    env = c.env
    a, d = home + away, 18 + 6 * (home + away - 1)
    assert (env.num_players, env.observation_size, env.action_size) == (a, d, 2)
    s = c.reset(jax.random.PRNGKey(1))
    s = c.step(s, jax.random.uniform(jax.random.PRNGKey(2), (a, 2), minval=-1, maxval=1))
    assert s.obs.shape == s.next_obs.shape == (a, d) and s.obs.dtype == jnp.float32
    assert s.reward.shape == (a,) and s.terminated.shape == () and s.truncated.shape == ()
    assert set(s.metrics) == set(METRIC_NAMES)
    assert all(v.shape == () for v in s.metrics.values())
    assert np.all(np.abs(np.asarray(s.obs)) <= 1.0) and np.all(np.isfinite(np.asarray(s.obs)))
    assert list(env.team) == [0] * home + [1] * away


# README "Coming from another tool": dm_control soccer.load(team_size=2)'s rules.
DM_CONTROL_LIKE = dict(control_timestep=0.025, time_limit=45.0, pitch="dm_control", keep_aspect_ratio=False,
                       walker_contacts=True, walker_post_contacts=True, ball_head_contacts=True,
                       full_ball_condim=True, action_dim=3, reward="sparse")


def _pairs(env) -> dict[tuple[str, str], int]:
    """The model's contact pairs: (geom, geom) names, sorted -> condim."""
    m = env.mj_model
    name = lambda g: mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g)  # noqa: E731
    return {tuple(sorted((name(g1), name(g2)))): int(d) for g1, g2, d in zip(m.pair_geom1, m.pair_geom2, m.pair_dim)}


@pytest.mark.slow  # the default suite's time: one more env compiled
def test_dm_control_like_options_build_and_play(compiled):
    """The options reach the model (walker-walker, walker-post and ball-head pairs; condim 6 for
    the ball on walkers and posts), two walkers rolling at each other collide instead of passing
    through each other as in the default arena, and the game plays with 3-D actions and +-1
    rewards on dm_control's pitches."""
    c, plain = compiled(2, 2, **DM_CONTROL_LIKE), compiled(2, 2)
    env = c.env
    assert (env.action_size, env.cfg.n_substeps, env.cfg.max_episode_steps) == (3, 5, 1800)
    pairs, plain_pairs = _pairs(env), _pairs(plain.env)
    added = set(pairs) - set(plain_pairs)
    assert set(plain_pairs) <= set(pairs) and len(added) == 6 + 4 * 4 + 4
    count = lambda *parts: sum(sorted(x.split("/")[-1] for x in p) == sorted(parts) for p in added)  # noqa: E731
    assert count("shell", "shell") == 6 and count("shell", "left_post") + count("shell", "right_post") == 16
    assert count("ball", "head") == 4
    ball = lambda ps: {d for p, d in ps.items() if "ball" in p}  # noqa: E731
    assert ball(pairs) == {6} and ball(plain_pairs) == {3, 6}  # the ball-ground pair is condim 6 in both

    walkers = ((-1.5, 0.0, 0.0), (-6.0, -6.0, 0.0), (1.5, 0.0, math.pi), (6.0, 6.0, math.pi))
    gaps = {}
    for name, e in (("dm_control", c), ("default", plain)):
        s = placed(e, Setup(walkers, (0.0, 8.0, 0.35)))
        roll = jnp.zeros((4, e.env.action_size)).at[0, 0].set(1.0).at[2, 0].set(1.0)
        gap = []
        for _ in range(round(1.5 / e.env.cfg.control_timestep)):  # 3 m apart: they meet within 1 s
            s = e.step(s, roll)
            q = np.asarray(s.data.qpos)[e.env.layout.root_qpos[:, :2]]
            gap.append(np.linalg.norm(q[0] - q[2]))
        gaps[name] = min(gap)
    assert gaps["dm_control"] > 1.5 * arena.SHELL_RADIUS and gaps["default"] < 0.5 * arena.SHELL_RADIUS
    # Colliding walkers kick off apart (without that rule 0.58 % of pairs would start within reach:
    # measured over 4,096 kick-offs).
    qpos = c.vreset(jax.random.split(jax.random.PRNGKey(16), 256)).data.qpos
    xy = np.asarray(qpos)[:, env.layout.root_qpos[:, :2]]  # [256, 4, 2]
    apart = np.linalg.norm(xy[:, :, None] - xy[:, None], axis=-1) + 1e3 * np.eye(4)
    assert apart.min() > 2 * arena.WALKER_REACH
    s = c.vreset(jax.random.split(jax.random.PRNGKey(14), 8))
    pitch = np.asarray(s.pitch)
    assert np.all(pitch >= np.array([32.0, 24.0]) - 1e-4) and np.all(pitch <= np.array([48.0, 36.0]) + 1e-4)
    assert np.ptp(pitch[:, 0] / pitch[:, 1]) > 0.05  # length and width drawn apart
    for k in jax.random.split(jax.random.PRNGKey(15), 10):
        s = c.vstep(s, jax.random.uniform(k, (8, 4, 3), minval=-1, maxval=1))
        assert set(np.unique(np.asarray(s.reward))) <= {-1.0, 0.0, 1.0}
    assert np.all(np.isfinite(np.asarray(s.obs))) and int(s.nonfinite_resets.sum()) == 0


def test_same_key_same_result(compiled):
    c = compiled(1, 1)
    actions = jax.random.uniform(jax.random.PRNGKey(3), (5, 2, 2), minval=-1, maxval=1)

    def play(seed):
        s = c.reset(jax.random.PRNGKey(seed))
        for a in actions:
            s = c.step(s, a)
        return s

    s1, s2, s3 = play(7), play(7), play(8)
    for x, y in zip(jax.tree.leaves(s1), jax.tree.leaves(s2)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    assert not np.allclose(np.asarray(s1.data.qpos), np.asarray(s3.data.qpos))


@pytest.mark.parametrize("kwargs,needle", [
    (dict(home=3, away=0), "(3, 0)"),
    (dict(home=1, away=3), "(1, 3)"),
    (dict(home=1, away=1, control_timestep=0.033), "control_timestep=0.033"),
    (dict(home=1, away=1, reward="shaped"), "reward='shaped'"),
    (dict(home=1, away=1, pitch="huge"), "pitch='huge'"),
    (dict(home=1, away=1, colour="red"), "'colour'"),
    (dict(home=1, away=1, solver="pgs"), "solver='pgs' is not allowed: one of ('newton', 'cg')"),
    (dict(home=1, away=1, nearest_contacts="false"), "nearest_contacts='false' is not allowed: True or False"),
    (dict(home=1, away=1, time_limit=float("inf")), "time_limit=inf is not allowed"),
    (dict(home=1, away=1, physics_timestep=0.0), "physics_timestep=0.0 is not allowed: a positive number of seconds"),
    (dict(home=1, away=1, action_dim=4), "action_dim=4 is not allowed: 2 (roll, steer) or 3 (roll, steer, kick)"),
    (dict(home=1, away=1, impl="warp"), "impl='warp' is not allowed: one of ('jax',)"),
    (dict(home=1, away=1, solver_iterations=0), "solver_iterations=0 is not allowed: a positive integer"),
    (dict(home=1, away=1, ls_iterations=0), "ls_iterations=0 is not allowed: a positive integer"),
    (dict(home=1, away=1, kickable_distance=1.5), "kickable_distance=1.5 is not allowed: a normalised distance"),
    (dict(home=1, away=1, spawn_ratio=1.0), "spawn_ratio=1.0 is not allowed: a fraction in (0, 1)"),
    (dict(home=1, away=1, kickoff_candidates=0), "kickoff_candidates=0 is not allowed: a positive integer"),
    (dict(home=1, away=1, away_features="paper"), "away_features='paper' is not allowed: None or one of ('v1', 'authors')"),
    (dict(home=1, away=0, away_features="v1"), "away_features='v1' is not allowed: None in a 1v0 match (no away team)"),
])
def test_bad_arguments_are_named(kwargs, needle):
    with pytest.raises(ValueError) as err:
        make(**kwargs)
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_bad_action_shape(compiled):
    c = compiled(1, 1)
    s = c.reset(jax.random.PRNGKey(0))
    with pytest.raises(ValueError, match=r"actions of shape \(2, 3\).*expected \(2, 2\)"):
        c.env.step(s, jnp.zeros((2, 3)))


def test_solver_option_reaches_the_model():
    from mjx_soccer.env.arena import build_model
    from mjx_soccer.env.config import EnvConfig

    default = build_model(EnvConfig(home=1, away=1)).opt
    assert (default.solver, default.iterations, default.ls_iterations) == (mujoco.mjtSolver.mjSOL_CG, 3, 2)
    newton = build_model(EnvConfig(home=1, away=1, solver="newton", solver_iterations=5, ls_iterations=3))
    assert (newton.opt.solver, newton.opt.iterations, newton.opt.ls_iterations) == (mujoco.mjtSolver.mjSOL_NEWTON, 5, 3)


@pytest.mark.slow  # the default suite's time (about 10 min): long on the CPU
def test_the_physics_step_is_mjx_step_bit_for_bit(compiled):
    """physics.step keeps the solver's chosen start context instead of rebuilding it: the same
    numbers as mjx.step. Matches mid-play (the warm start usually wins), fresh (warm start zero) and
    with a warm start far off (the smooth start wins), so both of the solver's starts are taken."""
    from mujoco import mjx

    from mjx_soccer.env import physics

    c = compiled(1, 1)
    s = c.vreset(jax.random.split(jax.random.PRNGKey(5), 6))
    for i in range(3):
        s = c.vstep(s, jax.random.uniform(jax.random.PRNGKey(i), (6, 2, 2), minval=-1.0, maxval=1.0))
    fresh = c.vreset(jax.random.split(jax.random.PRNGKey(6), 6))
    far = s.data.qacc_warmstart + 1e3
    data = jax.tree.map(lambda a, b: jnp.concatenate([a[:4], b[4:]]), s.data, fresh.data)
    data = data.replace(qacc_warmstart=data.qacc_warmstart.at[2:4].set(far[2:4]),
                        ctrl=jax.random.uniform(jax.random.PRNGKey(7), data.ctrl.shape, minval=-1.0, maxval=1.0))
    model = jax.vmap(c.env.place_stand_ins)(jax.vmap(c.env.match_model)(s.pitch), data.qpos)
    ours = jax.jit(jax.vmap(physics.step))(model, data)
    theirs = jax.jit(jax.vmap(mjx.step))(model, data)
    for field in ("qpos", "qvel", "qacc", "qfrc_constraint"):
        np.testing.assert_array_equal(np.asarray(getattr(ours, field)), np.asarray(getattr(theirs, field)), field)
    np.testing.assert_array_equal(np.asarray(ours._impl.efc_force), np.asarray(theirs._impl.efc_force))


@pytest.mark.slow  # the default suite's time (about 10 min): long on the CPU
def test_the_mass_matrix_tree_by_tree(compiled):
    """block_factor / block_solve: the ball's and each walker's block of M, the same factor and
    solution as a dense Cholesky; the default (block_mass) steps as MJX's dense path to float noise
    (the dense path's parity with dm_control: benchmarks/parity_table.py --variant block_mass=false)."""
    from mjx_soccer.env import physics

    c, blocks = compiled(1, 1, block_mass=False), compiled(1, 1)  # MJX's dense path; the default
    assert {n: list(f) for n, f in physics._trees(make(2, 2).mjx_model).items()} == {6: [0], 5: [6, 11, 16, 21]}
    s = c.vreset(jax.random.split(jax.random.PRNGKey(8), 3))
    actions = jax.random.uniform(jax.random.PRNGKey(9), (3, 2, 2), minval=-1.0, maxval=1.0)
    a, b = c.vstep(s, actions), blocks.vstep(s, actions)
    # one control step, 10 physics steps: the 3-iteration CG carries rounding differences in its
    # start to about 2e-5 m/s (2-core CPU)
    for x, y, tol in ((a.data.qpos, b.data.qpos, 1e-5), (a.data.qvel, b.data.qvel, 1e-4), (a.obs, b.obs, 1e-4)):
        np.testing.assert_allclose(np.asarray(x), np.asarray(y), atol=tol)
    assert float(jnp.abs(a.data.qvel - s.data.qvel).max()) > 0.1  # the step moved the matches
    mass = a.data._impl.M  # [3, nv, nv], dense; the walkers' blocks couple their slides and steer
    assert float(jnp.abs(mass[:, 6, 9]).max()) > 1e-4
    model = c.env.mjx_model
    upper = jax.vmap(lambda m: physics.block_factor(model, m))(mass)
    np.testing.assert_allclose(np.asarray(upper), np.asarray(jnp.triu(jnp.linalg.cholesky(mass).mT)), rtol=1e-5, atol=1e-6)
    x = jax.random.normal(jax.random.PRNGKey(10), mass.shape[:2])
    solved = jax.vmap(lambda u, v: physics.block_solve(model, u, v))(upper, x)
    np.testing.assert_allclose(np.asarray(jnp.einsum("bij,bj->bi", mass, solved)), np.asarray(x), atol=1e-5)


@pytest.mark.slow  # the default suite's time: one more env compiled
@pytest.mark.parametrize("solver", ["cg", "newton"])
def test_unrolled_solver_steps_as_mjx_step(compiled, solver):
    """unroll_solver=True: the solver's while loop written out, the same physics to float noise."""
    options = {} if solver == "cg" else {"solver": solver}  # cg: the default env the other tests share
    loop, unrolled = compiled(1, 1, **options), compiled(1, 1, unroll_solver=True, **options)
    s = loop.vreset(jax.random.split(jax.random.PRNGKey(3), 3))
    actions = jax.random.uniform(jax.random.PRNGKey(4), (3, 2, 2), minval=-1.0, maxval=1.0)
    a, b = loop.vstep(s, actions), unrolled.vstep(s, actions)
    for x, y in ((a.data.qpos, b.data.qpos), (a.data.qvel, b.data.qvel), (a.obs, b.obs)):
        np.testing.assert_allclose(np.asarray(x), np.asarray(y), atol=1e-5)
    assert float(jnp.abs(a.data.qvel - s.data.qvel).max()) > 0.1  # the step moved the matches
    jaxpr = lambda c: str(jax.make_jaxpr(c.env.step)(jax.tree.map(lambda x: x[0], s), actions[0]))
    assert "while[" in jaxpr(loop) and "while[" not in jaxpr(unrolled)  # the loop is gone


def test_lean_carry_steps_as_the_full_carry(compiled):
    """lean_carry: only qpos, qvel, the warm start and the clock cross substeps; the physics, the
    observations and rewards are the full carry's to the bit (the same arithmetic), and the state's
    derived fields are never written back (the reset's)."""
    full, lean = compiled(1, 1), compiled(1, 1, lean_carry=True)
    s = full.vreset(jax.random.split(jax.random.PRNGKey(5), 3))
    actions = jax.random.uniform(jax.random.PRNGKey(6), (3, 2, 2), minval=-1.0, maxval=1.0)
    a, b = s, s
    for _ in range(3):
        a, b = full.vstep(a, actions), lean.vstep(b, actions)
    for x, y in ((a.data.qpos, b.data.qpos), (a.data.qvel, b.data.qvel), (a.data.qacc, b.data.qacc),
                 (a.data.qacc_warmstart, b.data.qacc_warmstart), (a.data.time, b.data.time),
                 (a.obs, b.obs), (a.reward, b.reward)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    assert float(jnp.abs(a.data.qvel - s.data.qvel).max()) > 0.1  # the steps moved the matches
    # the full carry's contact positions are the last substep's; the lean state keeps the reset's
    assert not np.array_equal(np.asarray(a.data._impl.contact.pos), np.asarray(s.data._impl.contact.pos))
    np.testing.assert_array_equal(np.asarray(b.data._impl.contact.pos), np.asarray(s.data._impl.contact.pos))


def test_derived_config():
    cfg = EnvConfig(home=1, away=0)
    assert cfg.max_episode_steps == 600 and cfg.n_substeps == 10
    assert cfg.alpha == pytest.approx(60.1) and cfg.beta == pytest.approx(6.01)
    assert EnvConfig(home=2, away=2).episode_time_limit == 45.0
    assert EnvConfig(home=2, away=2, control_timestep=0.1).max_episode_steps == 450


def test_heading_matches_mujoco_frame(compiled):
    """The yaw used for observations equals head_body's frame in MuJoCo's own kinematics."""
    c = compiled(1, 1)
    s = c.reset(jax.random.PRNGKey(4))
    m = c.env.mj_model
    d = mujoco.MjData(m)
    d.qpos[:] = np.asarray(s.data.qpos)
    mujoco.mj_forward(m, d)
    for i, name in enumerate(["home0", "away0"]):
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"{name}/head_body")
        yaw = arena.HEAD_BODY_YAW - float(s.data.qpos[c.env.layout.steer_qpos[i]])
        np.testing.assert_allclose(d.xmat[body].reshape(3, 3)[:2, 0], [math.cos(yaw), math.sin(yaw)], atol=1e-5)


def test_observation_layout(compiled):
    """features='v1': ball straight ahead at 6 m: ego angle 0.5 (forward is the frame's -x),
    distance 6 / the pitch's diagonal (the authors' features: test_authors_features_...)."""
    c = compiled(1, 0, features="v1")
    s = placed(c, Setup(((0.0, 0.0, 0.0),), (6.0, 0.0, 0.35)))
    o = np.asarray(s.obs[0])
    np.testing.assert_allclose(o[0:2], [6.0 / PITCH_DIAG, 0.5], atol=1e-5)
    goal_x = PITCH[0] - arena.GOAL_HALF_DEPTH
    np.testing.assert_allclose(o[6:8], [goal_x / PITCH_DIAG, 0.5], atol=1e-5)  # opponent goal ahead
    np.testing.assert_allclose(o[8:10], [goal_x / PITCH_DIAG, 0.0], atol=1e-5)  # own goal behind
    assert o[17] == 0.0  # not kickable
    s = placed(c, Setup(((0.0, 0.0, 0.0),), (1.2, 0.0, 0.35)))
    assert float(s.obs[0, 17]) == 1.0  # 1.2 m < 0.03 * diagonal = 1.8 m


@pytest.mark.parametrize("features", ["v1", "authors"])
def test_observe_gives_any_players_rows(features):
    """observe(players=range(2, 4)) (the away team's observation under other features) is the
    whole observation's rows 2 and 3, for 2v2 kinematics drawn at random."""
    from mjx_soccer.env import obs as obs_lib

    env = make(2, 2, features=features)
    m = env.mj_model
    qpos, qvel, qacc = (jax.random.normal(jax.random.PRNGKey(i), (n,)) for i, n in enumerate((m.nq, m.nv, m.nv)))
    k = obs_lib.kinematics(env.layout, qpos, qvel, qacc)
    pitch, kickable = jnp.asarray(PITCH), jnp.array([True, False, False, True])
    full = obs_lib.observe(env.layout, k, pitch, kickable, features)
    rows = obs_lib.observe(env.layout, k, pitch, kickable, features, players=range(2, 4))
    assert full.shape == (4, env.observation_size) and rows.shape == (2, env.observation_size)
    np.testing.assert_array_equal(np.asarray(rows), np.asarray(full[2:]))


@pytest.mark.parametrize("sign", [1, -1])
def test_goal_terminates_and_pays_alpha(compiled, sign):
    c = compiled(1, 1)
    goal_x = sign * (PITCH[0] - 1.0)
    s = placed(c, Setup(((0.0, -8.0, 0.0), (0.0, 8.0, math.pi)), (goal_x, 0.0, 0.35)))
    s2 = c.step(s, still(c))
    alpha = c.env.cfg.alpha
    assert bool(s2.terminated) and not bool(s2.truncated)
    np.testing.assert_allclose(np.asarray(s2.reward), [sign * alpha, -sign * alpha])
    assert float(s2.metrics["goals/home"]) == (sign == 1) and float(s2.metrics["goals/away"]) == (sign == -1)
    assert int(s2.t) == 0 and not np.allclose(np.asarray(s2.obs), np.asarray(s2.next_obs))  # auto-reset
    sparse = compiled(1, 1, reward="sparse")
    s3 = sparse.step(placed(sparse, Setup(((0.0, -8.0, 0.0), (0.0, 8.0, math.pi)), (goal_x, 0.0, 0.35))),
                     still(sparse))
    np.testing.assert_allclose(np.asarray(s3.reward), [sign, -sign])


def test_goal_needs_the_mouth(compiled):
    """A ball beyond the goal line but outside the goal's width is not a goal (it is thrown in)."""
    c = compiled(1, 1)
    s = placed(c, Setup(((0.0, -8.0, 0.0), (0.0, 8.0, math.pi)), (PITCH[0] - 1.0, 0.5 * PITCH[1] + 2.0, 0.35)))
    s = c.step(s, still(c))
    assert float(s.metrics["throw_in"]) == 1.0 and not bool(s.terminated)


@pytest.mark.parametrize("features", ["authors", "v1"])
def test_moving_towards_the_ball_earns_minus_delta_d(compiled, features):
    """Distances over the field's diagonal (authors) or the pitch's (v1)."""
    c = compiled(1, 0, features=features)
    diag = diagonal(features)
    s = placed(c, Setup(((0.0, 0.0, 0.0),), (10.0, 0.0, 0.35), walker_vel=((3.0, 0.0),)))
    s2 = c.step(s, still(c))
    q = np.asarray(s2.data.qpos)
    lay = c.env.layout
    d_new = np.linalg.norm(q[lay.ball_qpos:lay.ball_qpos + 2] - q[lay.root_qpos[0, :2]]) / diag
    expected = -(d_new - 10.0 / diag) - 0.1
    assert d_new < 10.0 / diag - 0.1 / diag  # it did move towards the ball
    np.testing.assert_allclose(float(s2.reward[0]), expected, atol=1e-5)
    assert float(s2.reward[0]) > -0.1


def test_first_kickable_step_earns_beta_once(compiled):
    """features='v1' (the authors': test_authors_features_...)."""
    c = compiled(1, 0, features="v1")
    # 1.95 m away moving at 6 m/s: 0.03 * diagonal = 1.8 m is crossed during the first step.
    s = placed(c, Setup(((0.0, 0.0, 0.0),), (1.95, 0.0, 0.35), walker_vel=((6.0, 0.0),)))
    assert not bool(s.kickable_ever[0])
    s2 = c.step(s, still(c))
    np.testing.assert_allclose(float(s2.reward[0]), c.env.cfg.beta - 0.1, atol=1e-6)
    assert bool(s2.kickable_ever[0]) and float(s2.obs[0, 17]) == 1.0
    s3 = c.step(s2, still(c))
    assert float(s3.reward[0]) < 1.0  # the kickable-before branch, not beta again


def test_team_reward_is_each_teams_mean_of_the_dense_reward():
    """reward='team' by hand (2v2: players 0, 1 home, 2, 3 away; no env compiled): the shaped
    terms of every branch averaged within each team, the goal term unchanged, and the dense
    reward in 1v1."""
    import dataclasses

    from mjx_soccer.env import reward as reward_lib

    env = make(2, 2, reward="team")
    dense_cfg = dataclasses.replace(env.cfg, reward="dense")
    beta = env.cfg.beta
    assert env.cfg.kickable_distance > 0.02
    # Player 1 comes within reach (first kickable); player 2, kickable before, sees the ball move
    # 0.02 nearer the goal where the away team scores (D: [0.60, 0.40] -> [0.62, 0.38]).
    kw = dict(d=jnp.array([0.30, 0.02, 0.20, 0.40]), prev_d=jnp.array([0.35, 0.50, 0.25, 0.30]),
              big_d=jnp.array([0.62, 0.38]), prev_big_d=jnp.array([0.60, 0.40]),
              kickable_before=jnp.array([False, False, True, False]))
    dense = reward_lib.reward(dense_cfg, env.layout, scored=jnp.int32(0), **kw)
    by_hand = [0.05 - 0.1,                        # -dd - 0.1
               beta - 0.1,                        # first kickable
               1.2 * (0.02 + 0.02) + 0.05 - 0.1,  # 1.2 (dD^home - dD^away) - dd - 0.1
               -0.1 - 0.1]
    np.testing.assert_allclose(np.asarray(dense), by_hand, atol=1e-6)
    team = reward_lib.reward(env.cfg, env.layout, scored=jnp.int32(0), **kw)
    home, away = (by_hand[0] + by_hand[1]) / 2, (by_hand[2] + by_hand[3]) / 2
    np.testing.assert_allclose(np.asarray(team), [home, home, away, away], atol=1e-6)
    goal = reward_lib.reward(env.cfg, env.layout, scored=jnp.int32(-1), **kw)  # away scored
    alpha = env.cfg.alpha
    np.testing.assert_allclose(np.asarray(goal), [-alpha, -alpha, alpha, alpha])
    one = make(1, 1, reward="team")
    kw1 = {k: v[::2] if k in ("d", "prev_d", "kickable_before") else v for k, v in kw.items()}
    np.testing.assert_array_equal(
        np.asarray(reward_lib.reward(one.cfg, one.layout, scored=jnp.int32(0), **kw1)),
        np.asarray(reward_lib.reward(dataclasses.replace(one.cfg, reward="dense"), one.layout,
                                     scored=jnp.int32(0), **kw1)))


@pytest.mark.slow
def test_team_reward_in_a_2v2_step(compiled):
    """The env pays reward='team': one step from the same placed state, each player's reward is its
    team's mean of the dense env's rewards (each player moving at its own speed, so they differ)."""
    from mjx_soccer.env.reward import team_mean

    dense, team = compiled(2, 2), compiled(2, 2, reward="team")
    walkers = ((-6.0, 0.0, 0.0), (-4.0, 5.0, 0.0), (6.0, 3.0, math.pi), (7.0, -4.0, math.pi))
    setup = Setup(walkers, (0.0, 0.0, 0.35), walker_vel=((3.0, 0.0), (0.0, -1.0), (-2.0, 0.0), (0.0, 0.0)))
    rd = np.asarray(dense.step(placed(dense, setup), still(dense)).reward)
    rt = np.asarray(team.step(placed(team, setup), still(team)).reward)
    assert np.ptp(rd[:2]) > 1e-3 and np.ptp(rd[2:]) > 1e-3
    np.testing.assert_allclose(rt, team_mean(team.env.layout.team) @ rd, atol=1e-6)
    np.testing.assert_allclose(rt, [rd[:2].mean()] * 2 + [rd[2:].mean()] * 2, atol=1e-6)


def test_authors_features_measure_the_field_and_flag_kickable_a_step_late(compiled):
    """features='authors' (the default): distances over the field's diagonal (0.03 x 45.1 m =
    1.35 m kickable on this pitch, 1.8 m under v1), nothing kickable at kick-off, and the observed
    flag one step behind the reward's (the authors' wrapper observes before it rewards)."""
    c = compiled(1, 0, features="authors")
    field_diag = diagonal("authors")
    s = placed(c, Setup(((0.0, 0.0, 0.0),), (1.2, 0.0, 0.35)))
    assert not bool(s.kickable_ever[0]) and float(s.obs[0, 17]) == 0.0  # within reach at kick-off
    np.testing.assert_allclose(float(s.obs[0, 0]), 1.2 / field_diag, atol=1e-5)
    s2 = c.step(s, still(c))
    np.testing.assert_allclose(float(s2.reward[0]), c.env.cfg.beta - 0.1, atol=1e-6)
    assert bool(s2.kickable_ever[0]) and float(s2.obs[0, 17]) == 0.0
    assert float(c.step(s2, still(c)).obs[0, 17]) == 1.0
    far = c.step(placed(c, Setup(((0.0, 0.0, 0.0),), (1.5, 0.0, 0.35))), still(c))  # v1 would pay beta
    assert not bool(far.kickable_ever[0]) and abs(float(far.reward[0]) + 0.1) < 1e-3


@pytest.mark.parametrize("features,away", [("authors", "v1"), ("v1", "authors")])
def test_an_away_team_of_other_features_acts_on_its_own_observation(compiled, features, away):
    """away_features: obs, rewards and kickable flags stay `features`', while away_obs and
    away_kickable_ever are what an env of the away team's features has for the same physics: at
    a kick-off with the away walker 1.5 m from the ball (kickable under v1's 1.8 m, not the
    authors' 1.35 m), as a ball rolls into reach under both, through a goal's auto-reset and a
    non-finite step's. Without the option away_obs is empty and away_view gives obs's away rows."""
    mixed = compiled(1, 1, features=features, away_features=away)
    ref = compiled(1, 1, features=away)
    setup = Setup(((0.0, -8.0, 0.0), (0.0, 0.0, 0.0)), (1.5, 0.0, 0.35))
    a, b = placed(mixed, setup), placed(ref, setup)
    assert mixed.env.cfg.other_away_features == away and ref.env.cfg.other_away_features is None
    assert b.away_obs.shape == (0, ref.env.observation_size) and b.away_kickable_ever.shape == (0,)
    np.testing.assert_array_equal(np.asarray(b.away_view(1)), np.asarray(b.obs[1:]))

    def same_view(a, b):
        np.testing.assert_allclose(np.asarray(a.data.qpos), np.asarray(b.data.qpos), atol=1e-5)
        np.testing.assert_allclose(np.asarray(a.away_view(1)), np.asarray(b.obs[1:]), atol=1e-5)
        np.testing.assert_array_equal(np.asarray(a.away_kickable_ever), np.asarray(b.kickable_ever))

    same_view(a, b)
    assert a.away_obs.shape == (1, ref.env.observation_size)
    assert (bool(a.kickable_ever[1]), bool(a.away_kickable_ever[1])) == (features == "v1", away == "v1")
    diag = diagonal(features)
    np.testing.assert_allclose(float(a.obs[1, 0]), 1.5 / diag, atol=1e-4)  # obs keeps `features`
    assert not np.allclose(np.asarray(a.obs[1]), np.asarray(a.away_obs[0]), atol=1e-3)

    # A ball rolling at the away walker from 2.2 m: kickable under v1 after about 4 steps, under
    # the authors' after about 9 (whose observed flag follows a step later).
    roll = Setup(((0.0, -8.0, 0.0), (0.0, 0.0, 0.0)), (2.2, 0.0, 0.35), ball_vel=(-3.0, 0.0, 0.0))
    a, b = placed(mixed, roll), placed(ref, roll)
    flags = []
    for _ in range(12):
        a, b = mixed.step(a, still(mixed)), ref.step(b, still(ref))
        same_view(a, b)
        flags.append((bool(a.away_kickable_ever[1]), float(a.away_obs[0, 17]), bool(a.kickable_ever[1])))
    assert not flags[0][0] and flags[-1][0] and flags[-1][1] == 1.0 and flags[-1][2]  # both flags rose
    lag = 1 if away == "authors" else 0  # the authors' observed flag is the previous step's
    first = [f[0] for f in flags].index(True)
    assert [f[1] for f in flags].index(1.0) == first + lag

    goal = Setup(((0.0, -8.0, 0.0), (0.0, 8.0, math.pi)), (PITCH[0] - 1.0, 0.0, 0.35))
    a, b = mixed.step(placed(mixed, goal), still(mixed)), ref.step(placed(ref, goal), still(ref))
    assert bool(a.terminated) and int(a.t) == 0  # auto-reset to the same fresh kick-off
    same_view(a, b)
    blow = lambda c, s: c.env.place(s, qpos=s.data.qpos, qvel=jnp.full(c.env.mj_model.nv, 1e30))  # noqa: E731
    a, b = mixed.step(blow(mixed, a), still(mixed)), ref.step(blow(ref, b), still(ref))
    assert bool(a.truncated) and int(a.nonfinite_resets) == 1 and np.all(np.isfinite(np.asarray(a.away_obs)))
    same_view(a, b)


def test_throw_in_moves_the_ball_inwards(compiled):
    c = compiled(1, 1)
    start = np.array([3.0, -(FIELD[1] + 1.5)])
    s = placed(c, Setup(((0.0, -8.0, 0.0), (0.0, 8.0, math.pi)), (start[0], start[1], 0.35)))
    s = c.step(s, still(c))
    b = c.env.layout.ball_qpos
    ball = np.asarray(s.data.qpos[b:b + 3])
    assert float(s.metrics["throw_in"]) == 1.0
    assert np.all((ball[:2] / start >= 0.7) & (ball[:2] / start <= 0.9))
    assert 0.80 < ball[2] < 0.86 and int(s.last_hit) == -1


def test_time_limit_truncates_and_resets_freshly(compiled):
    c = compiled(1, 1, time_limit=0.5)
    s = c.reset(jax.random.PRNGKey(5))
    first_pitch, first_ball = np.asarray(s.pitch), np.asarray(s.data.qpos[:3])
    for i in range(10):
        assert not bool(s.truncated)
        s = c.step(s, still(c))
    assert bool(s.truncated) and not bool(s.terminated)
    assert int(s.t) == 0 and float(s.metrics["episode_length"]) == 10.0
    assert not np.allclose(np.asarray(s.obs), np.asarray(s.next_obs))
    assert not np.allclose(np.asarray(s.data.qpos[:3]), first_ball)
    assert not np.allclose(np.asarray(s.pitch), first_pitch)


def test_non_finite_physics_resets_and_counts_the_match(compiled):
    """A match whose state goes non-finite is truncated (not terminated) and reset to a fresh
    kick-off; its reward and statistics are zero and its next_obs is the observation it started
    the step from, so that nothing non-finite reaches a learner; the reset match plays on."""
    c = compiled(1, 1)
    s = c.reset(jax.random.PRNGKey(13))
    # Velocities of 1e30 m/s: a finite state and observation (tanh saturates) whose physics
    # step overflows.
    s = c.env.place(s, qpos=s.data.qpos, qvel=jnp.full(c.env.mj_model.nv, 1e30))
    assert np.all(np.isfinite(np.asarray(s.obs)))
    s2 = c.step(s, still(c))
    assert bool(s2.truncated) and not bool(s2.terminated)
    assert int(s2.nonfinite_resets) == 1 and float(s2.metrics["nonfinite"]) == 1.0
    np.testing.assert_array_equal(np.asarray(s2.reward), 0.0)
    np.testing.assert_array_equal(np.asarray(s2.next_obs), np.asarray(s.obs))
    assert all(np.isfinite(float(v)) for v in s2.metrics.values())
    assert int(s2.t) == 0 and np.all(np.isfinite(np.asarray(s2.obs)))
    assert np.all(np.isfinite(np.asarray(s2.data.qpos))) and np.all(np.asarray(s2.data.qvel) == 0.0)
    s3 = c.step(s2, still(c))
    assert float(s3.metrics["nonfinite"]) == 0.0 and int(s3.nonfinite_resets) == 1
    assert np.all(np.isfinite(np.asarray(s3.obs))) and np.all(np.isfinite(np.asarray(s3.data.qvel)))


def test_kickoffs_are_fresh_and_clear(compiled):
    c = compiled(2, 2)
    s = c.vreset(jax.random.split(jax.random.PRNGKey(6), 32))
    lay, cfg = c.env.layout, c.env.cfg
    q = np.asarray(s.data.qpos)
    pitch = np.asarray(s.pitch)
    (lo, hi) = cfg.pitch_range
    assert np.all(pitch >= np.array(lo) - 1e-4) and np.all(pitch <= np.array(hi) + 1e-4)
    np.testing.assert_allclose(pitch[:, 0] / pitch[:, 1], 20.0 / 15.0, rtol=1e-5)  # aspect ratio kept
    ball = q[:, lay.ball_qpos:lay.ball_qpos + 2]
    walkers = q[:, lay.root_qpos[:, :2]]
    gap = np.linalg.norm(walkers - ball[:, None], axis=-1)
    assert gap.min() > arena.BALL_RADIUS + arena.WALKER_REACH
    assert np.all(np.abs(ball) <= 0.6 * pitch + 1e-4) and np.all(np.abs(walkers) <= 0.6 * pitch[:, None] + 1e-4)
    assert len(np.unique(ball[:, 0])) == 32 and np.ptp(q[:, lay.steer_qpos]) > 4.0


def _touching(c, toucher, last_hit, dist_since):
    """2v2 with the ball against `toucher`'s shell, as if last touched by `last_hit`."""
    walkers = ((-6.0, -6.0, 0.0), (0.0, 0.0, 0.0), (6.0, 6.0, math.pi), (6.0, -6.0, math.pi))
    x, y, heading = walkers[toucher]
    ball = (x + 0.69 * math.cos(heading), y + 0.69 * math.sin(heading), 0.35)
    s = placed(c, Setup(walkers, ball))
    return s.replace(last_hit=jnp.asarray(last_hit, jnp.int32), dist_since_hit=jnp.asarray(dist_since, jnp.float32))


def test_pass_and_interception_statistics(compiled):
    c = compiled(2, 2)
    s = c.step(_touching(c, toucher=1, last_hit=0, dist_since=12.0), still(c))  # teammate's long pass
    m = {k: float(v) for k, v in s.metrics.items()}
    assert (m["pass/home"], m["pass_10m/home"], m["interception/home"], m["interception/away"]) == (1, 1, 0, 0)
    assert int(s.last_hit) == 1 and float(s.dist_between_hits) == pytest.approx(12.0)
    s = c.step(_touching(c, toucher=1, last_hit=2, dist_since=3.0), still(c))  # short ball from away0
    m = {k: float(v) for k, v in s.metrics.items()}
    assert (m["pass/home"], m["interception/home"], m["interception_10m/home"]) == (0, 1, 0)
    s = c.step(_touching(c, toucher=1, last_hit=-1, dist_since=0.0), still(c))  # first touch: neither
    m = {k: float(v) for k, v in s.metrics.items()}
    assert m["pass/home"] == 0 and m["interception/home"] == 0 and int(s.last_hit) == 1


def test_vel_to_ball_and_spread_out(compiled):
    c = compiled(2, 2)
    walkers = ((-6.0, 0.0, 0.0), (4.0, 0.0, 0.0), (6.0, 8.0, math.pi), (6.0, 10.0, math.pi))
    s = placed(c, Setup(walkers, (0.0, -5.0, 0.35), walker_vel=((2.0, 0.0), (0.0, 0.0), (0, 0), (0, 0))))
    s = c.step(s, still(c))
    m = {k: float(v) for k, v in s.metrics.items()}
    lay = c.env.layout
    q, v = np.asarray(s.data.qpos), np.asarray(s.data.qvel)
    to_ball = q[lay.ball_qpos:lay.ball_qpos + 2] - q[lay.root_qpos[:2, :2]]
    vel = v[lay.root_dof[:2, :2]]
    expected = np.mean(np.sum(vel * to_ball / np.linalg.norm(to_ball, axis=-1, keepdims=True), axis=-1))
    assert vel[0, 0] > 1.0 and m["vel_to_ball/home"] == pytest.approx(expected, rel=1e-4)
    assert m["teammate_spread_out/home"] == 1.0 and m["teammate_spread_out/away"] == 0.0


def _mirror(env, s):
    """Swap home i <-> away i and rotate the field by pi: every player sees the same game."""
    lay = env.layout
    n = env.cfg.home
    perm = list(range(n, 2 * n)) + list(range(n))
    q, v = np.array(s.data.qpos), np.array(s.data.qvel)
    q2, v2 = q.copy(), v.copy()
    b, bd = lay.ball_qpos, lay.ball_dof
    q2[b:b + 2], v2[bd:bd + 2], v2[bd + 3:bd + 5] = -q[b:b + 2], -v[bd:bd + 2], -v[bd + 3:bd + 5]
    for i, j in enumerate(perm):  # player i of the mirror is player j of the original
        q2[lay.root_qpos[i, :2]] = -q[lay.root_qpos[j, :2]]
        q2[lay.root_qpos[i, 2]] = q[lay.root_qpos[j, 2]]
        v2[lay.root_dof[i, :2]] = -v[lay.root_dof[j, :2]]
        q2[lay.steer_qpos[i]] = q[lay.steer_qpos[j]] + math.pi
        v2[lay.steer_dof[i]] = v[lay.steer_dof[j]]
    return env.place(s, qpos=q2, qvel=v2), perm


def _assert_same_obs(a, b, atol):
    """Observations equal up to atol, angles (odd features) compared on the circle."""
    diff = np.abs(np.asarray(a) - np.asarray(b))
    diff[..., 1::2] = np.minimum(diff[..., 1::2], 1.0 - diff[..., 1::2])
    assert diff.max() <= atol, (diff.max(), np.unravel_index(diff.argmax(), diff.shape))


def _play(c, setup, action, steps):
    """Ball positions [steps, 3] and the walkers' root positions [steps, A, 2] under a fixed action."""
    s, lay = placed(c, setup), c.env.layout
    balls, walkers = [], []
    for _ in range(steps):
        s = c.step(s, jnp.asarray(action, jnp.float32))
        q = np.asarray(s.data.qpos)
        balls.append(q[lay.ball_qpos:lay.ball_qpos + 3])
        walkers.append(q[lay.root_qpos[:, :2]])
    return np.array(balls), np.array(walkers)


@pytest.mark.parametrize("sx,sy", [(1, 1), (1, -1), (-1, 1), (-1, -1)])
def test_the_stand_in_post_plays_every_goalpost(compiled, sx, sy):
    """nearest_contacts: a ball rolled along the goal line into any of the four posts is stopped by
    the stand-in post as by that post with all four colliding: the same ball path to 1 mm over
    the 1 s of roll and impact. (The resting contact that follows turns the rounding of the
    solver's sums over fewer constraint rows into tenths of a millimetre and then millimetres, as
    in test_mirror_symmetry.)"""
    near, every = compiled(1, 1), compiled(1, 1, nearest_contacts=False)
    assert near.env.mj_model.npair == every.env.mj_model.npair - 3 - 2  # 3 posts and 2 arms fewer
    px = PITCH[0] - 2 * arena.GOAL_HALF_DEPTH
    py = arena.GOAL_WIDTH_RATIO * PITCH[1]
    setup = Setup(((0.0, -8.0, 0.0), (0.0, 8.0, math.pi)), (sx * (px - 0.2), sy * (py - 2.5), 0.35),
                  ball_vel=(0.0, sy * 6.0, 0.0))
    action = np.zeros((2, 2))
    (b1, w1), (b2, w2) = _play(near, setup, action, 20), _play(every, setup, action, 20)
    reach = arena.BALL_RADIUS + arena.goal_post_radius(PITCH[1])
    assert np.all(sy * b2[:, 1] < py) and np.hypot(0.2, py - sy * b2[-1, 1]) < reach + 0.01  # stopped at it
    np.testing.assert_allclose(b1, b2, atol=1e-3)
    np.testing.assert_allclose(w1, w2, atol=1e-3)


@pytest.mark.parametrize("side", [1, -1])
def test_the_stand_in_arm_plays_both_arms(compiled, side):
    """nearest_contacts: a spinning walker sweeps a ball beside it with the stand-in arm as with
    both arms colliding: the same ball and walker paths to 0.1 mm through the sweep (0.7 s),
    turning either way, and one of the two turns moves the ball (so arm contacts are compared,
    not a ball at rest). Later the shell's ground contact turns rounding into millimetres."""
    near, every = compiled(1, 1), compiled(1, 1, nearest_contacts=False)
    setup = Setup(((0.0, 0.0, 0.0), (0.0, 8.0, math.pi)), (0.55, side * 0.75, 0.35))
    moved = []
    for steer in (1.0, -1.0):
        action = np.array([[0.3, steer], [0.0, 0.0]])
        (b1, w1), (b2, w2) = _play(near, setup, action, 14), _play(every, setup, action, 14)
        np.testing.assert_allclose(b1, b2, atol=1e-4)
        np.testing.assert_allclose(w1, w2, atol=1e-4)
        moved.append(float(np.linalg.norm(b2[-1, :2] - np.array(setup.ball[:2]))))
    assert max(moved) > 0.3, moved


@pytest.mark.parametrize("home,away", [(1, 1), (2, 2)])
def test_mirror_symmetry(compiled, home, away):
    """Swap the teams and rotate the field by pi: observations and rewards swap.

    Observations are compared exactly on the same states; rewards (1e-3) and positions (5 mm)
    after steps loosely, since the two copies' physics differ by rounding (the solver couples every
    constraint of a match, and a permuted match rounds differently: seen 0.2 % on one turn rate).
    """
    c = compiled(home, away)
    s = c.reset(jax.random.PRNGKey(9))
    s = c.env.place(s, qpos=s.data.qpos)
    lay = c.env.layout
    actions = jax.random.uniform(jax.random.PRNGKey(10), (6, home + away, 2), minval=-1, maxval=1)
    for a in actions:
        m, perm = _mirror(c.env, s)
        _assert_same_obs(m.obs, np.asarray(c.env.place(s, qpos=s.data.qpos, qvel=s.data.qvel).obs)[perm], 1e-5)
        s2, m2 = c.step(s, a), c.step(m, a[np.array(perm)])
        np.testing.assert_allclose(np.asarray(m2.reward), np.asarray(s2.reward)[perm], atol=1e-3)
        pos, mpos = np.asarray(s2.data.qpos)[lay.root_qpos[:, :2]], np.asarray(m2.data.qpos)[lay.root_qpos[:, :2]]
        np.testing.assert_allclose(-mpos, pos[perm], atol=5e-3)
        s = s2


@pytest.mark.slow  # the default suite's time (about 10 min): long on the CPU
def test_no_nan_over_long_random_rollouts(compiled):
    """Default solver settings (3 CG iterations) stay finite over 30 s of random play."""
    c = compiled(2, 2)
    env = c.env

    @jax.jit
    def rollout(s, key):
        def body(s, k):
            a = jax.random.uniform(k, (8, env.num_players, 2), minval=-1, maxval=1)
            s = jax.vmap(env.step)(s, a)
            return s, (s.metrics["nonfinite"], jnp.all(jnp.isfinite(s.obs)), s.terminated | s.truncated)
        return jax.lax.scan(body, s, jax.random.split(key, 600))

    s = c.vreset(jax.random.split(jax.random.PRNGKey(11), 8))
    s, (bad, finite, done) = rollout(s, jax.random.PRNGKey(12))
    assert float(bad.sum()) == 0 and bool(finite.all())
    assert int(s.nonfinite_resets.sum()) == 0
    assert np.all(np.isfinite(np.asarray(s.data.qpos)))


def test_step_traces_once(compiled):
    c = compiled(1, 1)
    traces = []

    def counted(s, a):
        traces.append(1)
        return c.env.step(s, a)

    f = jax.jit(counted)
    s = c.reset(jax.random.PRNGKey(0))
    for _ in range(3):
        s = f(s, still(c))
    assert len(traces) == 1


def test_steer_angle_round_trip():
    for heading in (-2.0, 0.0, 1.0, 3.0):
        yaw = arena.HEAD_BODY_YAW - steer_angle(heading)
        assert math.isclose(math.cos(yaw + math.pi), math.cos(heading), abs_tol=1e-9)


def test_vmap_matches_is_nested_vmaps_in_one():
    """vmap_matches(f, 2) over [2, 3, ...] computes what vmap(vmap(f)) does, keeps the leading
    axes of every output (empty leaves included) and batches a scan whose carry starts unbatched."""
    from mjx_soccer.env import vmap_matches

    def f(x, tree):
        def body(c, _):
            return c * 1.5 + x, c
        total, ys = jax.lax.scan(body, jnp.zeros(()), None, length=4)
        return {"total": total, "ys": ys, "empty": tree["empty"] + 1.0, "pair": (tree["v"] * x, x.astype(jnp.int32))}

    x = jnp.arange(6.0).reshape(2, 3)
    tree = {"empty": jnp.zeros((2, 3, 0, 5)), "v": jnp.ones((2, 3, 7))}
    got, want = jax.jit(vmap_matches(f, 2))(x, tree), jax.jit(jax.vmap(jax.vmap(f)))(x, tree)
    assert jax.tree.structure(got) == jax.tree.structure(want)
    for g, w in zip(jax.tree.leaves(got), jax.tree.leaves(want)):
        assert g.shape == w.shape and g.dtype == w.dtype
        np.testing.assert_array_equal(np.asarray(g), np.asarray(w))
    assert got["ys"].shape == (2, 3, 4) and got["empty"].shape == (2, 3, 0, 5)
    np.testing.assert_allclose(np.asarray(got["total"])[1, 2], 5.0 * (1 + 1.5 + 1.5 ** 2 + 1.5 ** 3))
