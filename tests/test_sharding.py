"""Data-parallel training over devices (2 CPU host devices, tests/conftest.py)."""

import jax
import numpy as np
import pytest

from mjx_soccer.config import parse_overrides
from mjx_soccer.training.loop import Trainer


@pytest.fixture(scope="module")
def two_runs():
    """The 1v1 smoke loop sharded over 2 devices, and simulated on one device (same total batch),
    with 2-step targets (the buffers then keep the truncated flag)."""
    assert len(jax.devices()) >= 2
    cfg = parse_overrides(["stage=1v1", "preset=smoke", "random_steps=8", "learning_starts=8", "devices=2",
                           "n_step=2"])
    runs = {}
    for simulate in (False, True):
        trainer = Trainer(cfg, simulate_devices=simulate)
        opponents = trainer.random_opponents(jax.random.PRNGKey(1))
        runner, metrics = trainer.train_chunk(trainer.init(jax.random.PRNGKey(0)), opponents, 3)
        ev = trainer.evaluate(runner.learners.actor, jax.random.PRNGKey(2), 4, opponents)
        runs[simulate] = (trainer, runner, metrics, ev)
    return runs


@pytest.mark.slow
def test_matches_and_buffers_are_sharded_and_learners_replicated(two_runs):
    trainer, runner, metrics, _ = two_runs[False]
    assert trainer.num_devices == 2
    assert runner.env.obs.shape[:3] == (2, 1, 4)  # [devices, seeds, matches per device]
    assert len(runner.env.obs.sharding.device_set) == 2 and not runner.env.obs.sharding.is_fully_replicated
    assert runner.buffers.data.obs.shape[3] == 4096 // 2  # capacity per device
    assert np.asarray(runner.buffers.size).tolist() == [[[12, 12]], [[12, 12]]]  # 3 iterations x 4 matches
    # Each device stepped its own matches (keys split per device, not copied).
    qpos = np.asarray(runner.env.data.qpos)
    assert not np.allclose(qpos[0], qpos[1])
    for leaf in jax.tree.leaves(runner.learners):
        assert leaf.sharding.is_fully_replicated
        copies = [np.asarray(s.data) for s in leaf.addressable_shards]
        assert len(copies) == 2 and all(np.array_equal(c, copies[0]) for c in copies)
    assert np.isfinite(float(metrics["critic_loss"])) and float(metrics["critic_loss"]) > 0
    # Each buffer gets its device's 4 matches per iteration: slot i + 4 holds slot i's next step.
    data = runner.buffers.data
    obs, next_obs = np.asarray(data.obs)[..., :12, :], np.asarray(data.next_obs)[..., :12, :]
    ended = (np.asarray(data.terminated) | np.asarray(data.truncated))[..., :12]
    follows = np.isclose(obs[..., 4:, :], next_obs[..., :-4, :]).all(-1)
    assert follows[~ended[..., :-4]].all() and not follows[ended[..., :-4]].any()  # after an end: a kick-off


@pytest.mark.slow
def test_the_second_chunk_does_not_compile_again(two_runs):
    """The runner init places (empty MJX leaves included) is the one a chunk returns, so a
    chunk's program compiles once for the whole run."""
    trainer, *_ = two_runs[False]
    opponents = trainer.random_opponents(jax.random.PRNGKey(1))
    runner = trainer.init(jax.random.PRNGKey(5))
    for _ in range(2):
        runner, _ = trainer.train_chunk(runner, opponents, 3)
    assert trainer.train_chunk._cache_size() == 1


@pytest.mark.slow
def test_sharded_training_matches_the_single_device_run_of_the_same_total_batch(two_runs):
    _, sharded, m_sharded, ev_sharded = two_runs[False]
    _, single, m_single, ev_single = two_runs[True]
    assert len(single.env.obs.sharding.device_set) == 1
    for x, y in zip(jax.tree.leaves(sharded.learners), jax.tree.leaves(single.learners)):
        np.testing.assert_allclose(np.asarray(x), np.asarray(y), rtol=1e-4, atol=2e-5)
    # The matches after 3 control steps: the two programs' rounding (the learners agree to the
    # tolerance above) grows through the contacts and the unconverged CG solver to 2.1e-3 in one
    # walker's joints on one 2-core machine (the fifty-fifth session's CI) and stays under 1e-4 on
    # another (the fifty-fourth's). A sharding error (a device's keys copied, its matches stepped
    # with another's actions) gives other kick-offs or other actions: differences of the order of
    # the positions themselves (metres).
    np.testing.assert_allclose(np.asarray(sharded.env.data.qpos), np.asarray(single.env.data.qpos), atol=1e-2)
    for k in ("critic_loss", "actor_loss", "q", "reward"):
        np.testing.assert_allclose(float(m_sharded[k]), float(m_single[k]), rtol=1e-4, atol=1e-6)
    assert float(ev_sharded["episodes"][0]) == float(ev_single["episodes"][0]) == 4
    # Whole 30 s matches: the two programs' rounding drifts over 600 steps (seen with the CG solver:
    # 1.4e-5 on a mean of per-step speeds of order 1 that cancels to -0.003).
    np.testing.assert_allclose(np.asarray(ev_sharded["vel_to_ball/home"]), np.asarray(ev_single["vel_to_ball/home"]),
                               rtol=1e-4, atol=1e-4)


def test_device_counts_that_do_not_divide_the_sizes_are_refused():
    with pytest.raises(ValueError, match="num_envs=7 is not allowed with 2 devices"):
        Trainer(parse_overrides(["stage=1v0", "preset=smoke", "num_envs=7", "devices=2"]))
    with pytest.raises(ValueError, match="devices=64 is not allowed"):
        Trainer(parse_overrides(["stage=1v0", "preset=smoke", "devices=64"]))
