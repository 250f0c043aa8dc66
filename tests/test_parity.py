"""Parity with dm_control's boxhead soccer: the same scripted scenarios in both engines.

Each quantity is compared within the tolerance listed (with its reason) in
mjx_soccer.parity.TOLERANCES; the README's table is printed by benchmarks/parity_table.py.
"""

import pytest

pytest.importorskip("dm_control")

from mjx_soccer import parity  # noqa: E402

# The defaults run in the default suite; the other settings (mjx_soccer.parity.VARIANTS) are slow.
VARIANTS = [pytest.param(options, marks=() if label == "default" else pytest.mark.slow, id=label)
            for label, options in parity.VARIANTS.items()]


@pytest.fixture(scope="module")
def references():
    """dm_control's values per scenario, played once for every test here (parity.compare)."""
    return {}


@pytest.mark.parametrize("options", VARIANTS)
def test_scripted_scenarios_match_dm_control(options, references):
    runners = {"mjx": {(1, 0): parity.MjxRunner(1, 0, **options), (1, 1): parity.MjxRunner(1, 1, **options)}}
    rows = parity.compare(runners, control_timestep=0.05, references=references)
    assert {r["quantity"] for r in rows} == set(parity.TOLERANCES)
    bad = [f"{r['scenario']}: {r['quantity']} = {r['mjx']:.3f}, dm_control {r['dm_control']:.3f}"
           for r in rows if not parity.within(r["quantity"], r["mjx"], r["dm_control"])]
    assert not bad, "; ".join(bad)


def test_the_arena_model_with_dm_controls_solver_matches_dm_control(references):
    """The arena's model alone: MuJoCo's C engine steps it with dm_control's solver settings
    (Newton 100, line search 50, implicit damping, 5 noslip iterations), and it must play the
    physics scenarios within parity.MODEL_TOLERANCES (0.5-5 %), where MJX's cheaper solver is
    allowed parity.TOLERANCES (5-25 %). A mass, gear, damping or friction off by a few per cent
    fails here even where the loose bounds would pass it."""
    runners = {"c": {(1, 0): parity.MujocoRunner(1, 0, **parity.DM_CONTROL_SOLVER)}}
    rows = parity.compare(runners, control_timestep=0.05, only=set(parity.PHYSICS_SCENARIOS), references=references)
    assert {r["quantity"] for r in rows} == set(parity.MODEL_TOLERANCES)
    bad = [f"{r['quantity']} = {r['c']:.3f}, dm_control {r['dm_control']:.3f}" for r in rows
           if not parity.model_within(r["quantity"], r["c"], r["dm_control"])]
    assert not bad, "; ".join(bad)


def test_the_model_tolerances_catch_a_gear_three_percent_high(references):
    """The model check can fail: the same C-engine run with the walkers' roll gear 3 % high
    misses the walker's speeds (MODEL_TOLERANCES: 0.5 %), which MJX's ±5 % would let pass."""
    runner = parity.MujocoRunner(1, 0, **parity.DM_CONTROL_SOLVER)
    runner.model.actuator_gear[0::2, 0] *= 1.03  # each walker's actuators: roll, then steer
    rows = parity.compare({"c": {(1, 0): runner}}, control_timestep=0.05, only={"top speed"}, references=references)
    speeds = [r for r in rows if r["quantity"].startswith("speed after")]
    assert speeds and not any(parity.model_within(r["quantity"], r["c"], r["dm_control"]) for r in speeds)
    assert all(parity.within(r["quantity"], r["c"], r["dm_control"]) for r in speeds)


def test_a_runner_of_another_control_step_is_refused():
    runners = {"c": {(1, 0): parity.MujocoRunner(1, 0)}}  # 0.05 s, the scenarios' fixed step
    with pytest.raises(ValueError, match=r"control_timestep=0.1 is not allowed: runner 'c' steps 0.05 s"):
        parity.compare(runners, control_timestep=0.1)


def test_pyramidal_cone_is_caught(references):
    """The check can fail: the pyramidal cone (our earlier choice) misses the rolling ball."""
    runners = {"mjx": {(1, 0): parity.MjxRunner(1, 0, cone="pyramidal")}}
    rows = parity.compare(runners, control_timestep=0.05, only={"ball rolling"}, references=references)
    assert not all(parity.within(r["quantity"], r["mjx"], r["dm_control"]) for r in rows)


def test_authors_features_match_the_authors_wrapper_on_dm_control():
    """features='authors' against the authors' wrapper's formulas applied to dm_control's own
    observables (parity.authors_features) in the same placed 1v1 state: distances over the
    field's diagonal, negated position vectors, the sigmoid of dm_control's stats_vel_ball_to_goal.
    Angles compare on the circle. v1 (the default until 2026-12-22) differs in all three."""
    import jax
    import numpy as np

    from mjx_soccer.env import make

    setup = parity.Setup(walkers=((-3.0, 2.0, 0.7), (4.0, -1.5, 2.5)), ball=(1.5, 1.0, 0.35),
                         ball_vel=(3.0, -1.0, 0.0), walker_vel=((1.0, 0.5), (-0.5, 2.0)))
    dm = parity.dm_control_env(1, 1, control_timestep=0.05)
    ref = parity.authors_features(dm, parity.place_dm_control(dm, setup))

    def worst(features):
        env = make(1, 1, features=features)
        obs = np.asarray(parity.scripted_state(env, jax.jit(env.reset)(jax.random.PRNGKey(0)), setup).obs)

        def gap(x, want, circular):
            d = abs(x - want)
            return min(d % 1, 1 - d % 1) if circular else d

        return max(max(gap(obs[i, k], a, False), gap(obs[i, k + 1], b, k != 16))  # 17: the kickable flag
                   for i, f in enumerate(ref) for k, (a, b) in f.items())

    assert worst("authors") < 1e-5
    assert worst("v1") > 0.1
