"""Learner building blocks: replay ring buffer, experience sharing, networks, TD3 update."""

import re

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from mjx_soccer.agents import replay
from mjx_soccer.agents.networks import Actor, NetworkConfig, TwinCritic, init_params
from mjx_soccer.agents.td3 import TD3, TD3Config, Transition


def _example(d=4):
    return {"obs": jnp.zeros(d), "step": jnp.zeros((), jnp.int32), "done": jnp.zeros((), bool)}


def _batch(start, n, d=4):
    ids = jnp.arange(start, start + n)
    return {"obs": jnp.tile(ids[:, None].astype(jnp.float32), (1, d)), "step": ids, "done": ids % 2 == 0}


def test_buffer_wraps_around_and_keeps_dtypes():
    buf = replay.init_buffer(5, _example())
    buf = jax.jit(replay.add, donate_argnums=0)(buf, _batch(0, 3))
    assert int(buf.size) == 3 and int(buf.ptr) == 3
    buf = replay.add(buf, _batch(3, 4))  # 7 written into 5 slots: 5 and 6 overwrite 0 and 1
    assert int(buf.size) == 5 and int(buf.ptr) == 2
    assert list(np.asarray(buf.data["step"])) == [5, 6, 2, 3, 4]
    assert buf.data["step"].dtype == jnp.int32 and buf.data["done"].dtype == jnp.bool_
    with pytest.raises(ValueError, match="does not fit"):
        replay.add(buf, _batch(0, 6))


def test_samples_come_only_from_written_slots():
    buf = replay.add(replay.init_buffer(100, _example()), _batch(10, 7))
    s = jax.jit(replay.sample, static_argnums=2)(buf, jax.random.PRNGKey(0), 500)
    steps = np.asarray(s["step"])
    assert set(steps) == set(range(10, 17))  # all written slots seen, nothing else
    np.testing.assert_array_equal(np.asarray(s["obs"])[:, 0], steps)  # fields stay aligned


def test_experience_sharing_batch_composition():
    own = replay.add(replay.init_buffer(50, _example()), _batch(0, 20))
    opp1 = replay.add(replay.init_buffer(50, _example()), _batch(1000, 20))
    opp2 = replay.add(replay.init_buffer(50, _example()), _batch(2000, 20))
    one = replay.sample_shared([own, opp1], jax.random.PRNGKey(1), 256)  # 1v1: 128 + 128
    s = np.asarray(one["step"])
    assert len(s) == 256 and np.sum(s < 1000) == 128 and np.sum(s >= 1000) == 128
    two = replay.sample_shared([own, opp1, opp2], jax.random.PRNGKey(2), 256)  # 2v2: 85 x 3
    s = np.asarray(two["step"])
    assert len(s) == 255 and [np.sum(s < 1000), np.sum((s >= 1000) & (s < 2000)), np.sum(s >= 2000)] == [85] * 3
    assert replay.shared_counts(256, 3) == 85
    three = replay.sample_shared([own, opp1, opp2], jax.random.PRNGKey(3), 256, opponent_share=0.75)  # 96 x 2 + 64
    s = np.asarray(three["step"])
    assert [np.sum(s < 1000), np.sum((s >= 1000) & (s < 2000)), np.sum(s >= 2000)] == [64, 96, 96]
    assert replay.shared_split(256, 2, 0.75) == [64, 192] and replay.shared_split(256, 1, 0.75) == [256]
    assert replay.shared_split(256, 3, 0.5) == [128, 64, 64] and replay.shared_split(100, 2, 0.29) == [71, 29]


def test_nstep_transitions_fold_one_match_and_stop_where_it_ended():
    """3 matches written a row per step into 10 slots (5 rows: the ring wraps mid-row); every
    written slot's n-step transition against a walk through each match's own history."""
    E, rows, cap, n_step, gamma = 3, 5, 10, 3, 0.9
    rng = np.random.default_rng(0)
    reward = rng.normal(size=(rows, E)).astype(np.float32)
    terminated = np.zeros((rows, E), bool)
    truncated = np.zeros((rows, E), bool)
    terminated[2, 0] = True  # match 0 scores at row 2, match 1's time limit is at row 3
    truncated[3, 1] = True
    example = Transition(obs=jnp.zeros(2), action=jnp.zeros(1), reward=jnp.zeros(()), next_obs=jnp.zeros(2),
                         terminated=jnp.zeros((), bool), truncated=jnp.zeros((), bool))
    buf = replay.init_buffer(cap, example)
    for t in range(rows):  # obs = (row, match), next_obs = (row + 1, match), action = row
        ids = np.stack([np.full(E, t), np.arange(E)], -1).astype(np.float32)
        buf = replay.add(buf, Transition(obs=jnp.asarray(ids), action=jnp.full((E, 1), float(t)),
                                         reward=jnp.asarray(reward[t]), next_obs=jnp.asarray(ids + [1, 0]),
                                         terminated=jnp.asarray(terminated[t]), truncated=jnp.asarray(truncated[t])))
    out = jax.jit(replay.nstep_at, static_argnums=(2, 3, 4))(buf, jnp.arange(cap), n_step, E, gamma)
    assert out.truncated is None
    for slot in range(cap):
        t, e = (int(v) for v in np.asarray(out.obs[slot]))
        ret, k = 0.0, 0
        while k < n_step and t + k < rows:
            ret += gamma ** k * reward[t + k, e]
            k += 1
            if terminated[t + k - 1, e] or truncated[t + k - 1, e]:
                break
        assert float(out.action[slot, 0]) == t and float(out.steps[slot]) == k, (slot, t, e)
        assert float(out.reward[slot]) == pytest.approx(ret, rel=1e-5)
        assert np.asarray(out.next_obs[slot]).tolist() == [t + k, e]
        assert bool(out.terminated[slot]) == bool(terminated[t + k - 1, e])
    # The ring kept rows 2..4 whole and match 2 of row 1; row 1's n-step sums reach row 3.
    assert sorted(int(v) for v in np.asarray(out.obs[:, 0])) == [1] + [2] * 3 + [3] * 3 + [4] * 3
    s = replay.sample_shared([buf, buf], jax.random.PRNGKey(0), 64, n_step=n_step, stride=E, gamma=gamma)
    assert s.steps.shape == (64,) and s.truncated is None and float(jnp.max(s.steps)) == 3


@pytest.mark.parametrize("n_opp,n_mates,pool", [(0, 0, False), (1, 0, False), (2, 1, True)])
def test_network_shapes_and_init(n_opp, n_mates, pool):
    cfg = NetworkConfig(n_opponents=n_opp, n_teammates=n_mates, pool_opponents=pool)
    actor, critic = init_params(cfg, jax.random.PRNGKey(0))
    obs = jax.random.uniform(jax.random.PRNGKey(1), (7, cfg.observation_size))
    a = Actor(cfg).apply({"params": actor}, obs)
    q = TwinCritic(cfg).apply({"params": critic}, obs, a)
    assert a.shape == (7, 2) and q.shape == (2, 7)
    assert float(jnp.abs(a).max()) < 0.05  # small last layer: near-zero initial actions
    assert not np.allclose(np.asarray(q[0]), np.asarray(q[1]))  # independent twins


@pytest.mark.skipif(not hasattr(jax, "threefry_partitionable"), reason="this jax has one threefry mode")
def test_init_draws_the_same_parameters_whatever_the_process_threefry_mode():
    # init_params always draws with the original threefry (it compiles faster); a process that
    # sets jax_threefry_partitionable either way gets the same networks from the same key.
    cfg = NetworkConfig(n_opponents=1)
    key = jax.random.PRNGKey(3)
    with jax.threefry_partitionable(True):
        a = jax.jit(init_params, static_argnums=0)(cfg, key)
    with jax.threefry_partitionable(False):
        b = jax.jit(init_params, static_argnums=0)(cfg, key)
    jax.tree.map(np.testing.assert_array_equal, a, b)
    with jax.threefry_partitionable(True):  # the two modes draw different numbers: the test can fail
        bits = jax.random.bits(key, (4,))
    with jax.threefry_partitionable(False):
        assert not np.array_equal(bits, jax.random.bits(key, (4,)))


def test_pooled_network_ignores_opponent_order():
    cfg = NetworkConfig(n_opponents=2, n_teammates=1, pool_opponents=True)
    actor, critic = init_params(cfg, jax.random.PRNGKey(0))
    obs = jax.random.uniform(jax.random.PRNGKey(1), (3, cfg.observation_size))
    swapped = jnp.concatenate([obs[:, :18], obs[:, 24:30], obs[:, 18:24], obs[:, 30:]], axis=1)
    np.testing.assert_allclose(Actor(cfg).apply({"params": actor}, obs),
                               Actor(cfg).apply({"params": actor}, swapped), atol=1e-6)
    a = jnp.zeros((3, 2))
    np.testing.assert_allclose(TwinCritic(cfg).apply({"params": critic}, obs, a),
                               TwinCritic(cfg).apply({"params": critic}, swapped, a), atol=1e-5)
    plain = NetworkConfig(n_opponents=2, n_teammates=1)
    pa, _ = init_params(plain, jax.random.PRNGKey(0))
    assert not np.allclose(Actor(plain).apply({"params": pa}, obs), Actor(plain).apply({"params": pa}, swapped))


SOLO, DUEL = NetworkConfig(), NetworkConfig(n_opponents=1)
TEAM = NetworkConfig(n_opponents=2, n_teammates=1, pool_opponents=True)


@pytest.mark.parametrize("src,dst", [(SOLO, DUEL), (SOLO, TEAM), (DUEL, TEAM), (DUEL, DUEL), (TEAM, TEAM),
                                     (DUEL, NetworkConfig(n_opponents=2, n_teammates=1)),
                                     (NetworkConfig(trunk_sizes=(64,)), NetworkConfig(n_opponents=1, trunk_sizes=(64,))),
                                     (NetworkConfig(trunk_sizes=(64, 64, 64)),
                                      NetworkConfig(n_opponents=2, n_teammates=1, pool_opponents=True, trunk_sizes=(64, 64, 64)))],
                         ids=["1v0-1v1", "1v0-2v2", "1v1-2v2", "1v1-1v1", "2v2-2v2", "1v1-2v2-unpooled",
                              "1v0-1v1-one-layer-trunk", "1v0-2v2-three-layer-trunk"])
def test_a_transferred_actor_acts_as_its_source_on_the_source_s_view(src, dst):
    """transfer_actor: the dst actor's parameters (fresh's tree and shapes) act as the src agent
    does on its view of the match (policy.view_indices, member 0): exactly where dst's extra heads
    start with zero trunk rows, and where pooled opponents coincide (min = max); the players src
    does not read do not move the action; a head src lacks is fresh's."""
    from mjx_soccer.agents.policy import view_indices
    from mjx_soccer.agents.transfer import transfer_actor

    sp, fresh = init_params(src, jax.random.PRNGKey(0))[0], init_params(dst, jax.random.PRNGKey(1))[0]
    sp = jax.tree.map(lambda x: x + 0.05 * jax.random.normal(jax.random.PRNGKey(2), x.shape), sp)  # a non-zero output
    dp = transfer_actor(sp, src, dst, fresh)
    assert jax.tree.structure(dp) == jax.tree.structure(fresh)
    assert [x.shape for x in jax.tree.leaves(dp)] == [x.shape for x in jax.tree.leaves(fresh)]
    obs = jax.random.uniform(jax.random.PRNGKey(3), (64, dst.observation_size), minval=-1)
    if dst.pool_opponents and not src.pool_opponents:
        obs = obs.at[:, 24:30].set(obs[:, 18:24])  # the opponent src did not see is where the one it saw is
    idx = view_indices(src, 0, dst.n_opponents, dst.n_teammates)
    want = Actor(src).apply({"params": sp}, obs[:, idx])
    got = Actor(dst).apply({"params": dp}, obs)
    np.testing.assert_allclose(np.asarray(got), np.asarray(want), atol=1e-6)
    assert float(jnp.std(want)) > 1e-3  # actions that vary: the comparison can fail
    unseen = np.setdiff1d(np.arange(dst.observation_size), idx)
    if not dst.pool_opponents or src.pool_opponents:  # unseen players, moved, change nothing
        moved = obs.at[:, unseen].set(-obs[:, unseen])
        np.testing.assert_allclose(np.asarray(Actor(dst).apply({"params": dp}, moved)), np.asarray(want), atol=1e-6)
    if dst.n_teammates > src.n_teammates:
        jax.tree.map(np.testing.assert_array_equal, dp["body"]["teammate_heads"], fresh["body"]["teammate_heads"])


def test_a_pooled_actor_started_from_one_opponent_head_reads_two_by_their_midrange():
    """1v1 -> 2v2: with two different opponents the transferred actor acts on the midrange of their
    head outputs, not on either opponent alone: its actions differ from the source's on each."""
    from mjx_soccer.agents.policy import view_indices
    from mjx_soccer.agents.transfer import transfer_actor

    sp = jax.tree.map(lambda x: x + 0.05 * jax.random.normal(jax.random.PRNGKey(2), x.shape),
                      init_params(DUEL, jax.random.PRNGKey(0))[0])
    dp = transfer_actor(sp, DUEL, TEAM, init_params(TEAM, jax.random.PRNGKey(1))[0])
    obs = jax.random.uniform(jax.random.PRNGKey(3), (64, TEAM.observation_size), minval=-1)
    got = np.asarray(Actor(TEAM).apply({"params": dp}, obs))
    for member in (0, 1):
        alone = Actor(DUEL).apply({"params": sp}, obs[:, view_indices(DUEL, member, 2, 1)])
        assert not np.allclose(got, np.asarray(alone), atol=1e-4)


@pytest.mark.parametrize("src,dst,needle", [
    (NetworkConfig(head_sizes=(16, 16)), DUEL, "head_sizes=(16, 16) cannot start one with head_sizes=(32, 64)"),
    (DUEL, SOLO, "an actor for 1 opponents and 0 teammates cannot start one for 0 and 0"),
    (TEAM, NetworkConfig(n_opponents=2, n_teammates=1), "pools its opponents cannot start one with a head per"),
    (NetworkConfig(n_opponents=2), TEAM, "2 opponent heads cannot start one that pools"),
])
def test_transfer_actor_refuses_a_network_that_does_not_carry_over(src, dst, needle):
    from mjx_soccer.agents.transfer import transfer_actor

    with pytest.raises(ValueError, match=re.escape(needle)):
        transfer_actor(init_params(src, jax.random.PRNGKey(0))[0], src, dst, init_params(dst, jax.random.PRNGKey(1))[0])


def _transitions(key, n, d=18):
    k1, k2, k3 = jax.random.split(key, 3)
    return Transition(obs=jax.random.uniform(k1, (n, d)), action=jax.random.uniform(k2, (n, 2), minval=-1),
                      reward=jax.random.normal(k3, (n,)), next_obs=jax.random.uniform(k3, (n, d)),
                      terminated=jnp.arange(n) % 3 == 0)


def _constant(params, value):
    """Zero every weight; set the output layer's bias to `value` (per twin where stacked)."""
    params = jax.tree.map(jnp.zeros_like, params)
    out = params["twins"]["out"] if "twins" in params else params["out"]
    out["bias"] = jnp.asarray(value, jnp.float32).reshape(out["bias"].shape)
    return params


def test_td3_target_matches_hand_computation():
    """Critics whose outputs are the constants 3 and 5: y = r + 0.99 (1 - done) min(3, 5)."""
    agent = TD3(NetworkConfig(), TD3Config())
    state = agent.init(jax.random.PRNGKey(0))
    state = state.replace(target_critic=_constant(state.target_critic, [3.0, 5.0]))
    batch = _transitions(jax.random.PRNGKey(1), 6)
    y = agent.target(state, batch, jax.random.PRNGKey(2))
    expected = np.asarray(batch.reward) + 0.99 * (1 - np.asarray(batch.terminated)) * 3.0
    np.testing.assert_allclose(np.asarray(y), expected, rtol=1e-6)
    # An n-step batch bootstraps with gamma ** steps.
    steps = jnp.asarray([1.0, 2.0, 3.0, 3.0, 1.0, 2.0])
    y = agent.target(state, batch._replace(steps=steps), jax.random.PRNGKey(2))
    expected = np.asarray(batch.reward) + 0.99 ** np.asarray(steps) * (1 - np.asarray(batch.terminated)) * 3.0
    np.testing.assert_allclose(np.asarray(y), expected, rtol=1e-6)


def test_target_policy_smoothing_is_clipped():
    agent = TD3(NetworkConfig(), TD3Config(target_noise=10.0, noise_clip=0.5))
    state = agent.init(jax.random.PRNGKey(0))
    actor = _constant(state.target_actor, [0.0, 0.0])  # pi'(s') = tanh(0) = 0
    a = agent.smoothed_target_action(actor, jnp.zeros((1000, 18)), jax.random.PRNGKey(1))
    assert float(jnp.abs(a).max()) == pytest.approx(0.5) and float(jnp.abs(a).mean()) > 0.45


def test_policy_and_targets_update_every_d_steps():
    agent = TD3(NetworkConfig(), TD3Config(policy_delay=2))
    state = agent.init(jax.random.PRNGKey(0))
    update = jax.jit(agent.update)
    batch = _transitions(jax.random.PRNGKey(1), 32)
    changed = []
    for i in range(4):
        new, _ = update(state, batch, jax.random.PRNGKey(10 + i))
        actor_moved = not all(np.allclose(a, b) for a, b in zip(jax.tree.leaves(new.actor), jax.tree.leaves(state.actor)))
        target_moved = not all(np.allclose(a, b) for a, b in
                               zip(jax.tree.leaves(new.target_critic), jax.tree.leaves(state.target_critic)))
        critic_moved = not all(np.allclose(a, b) for a, b in zip(jax.tree.leaves(new.critic), jax.tree.leaves(state.critic)))
        changed.append((critic_moved, actor_moved, target_moved))
        state = new
    assert changed == [(True, False, False), (True, True, True), (True, False, False), (True, True, True)]


def test_soft_update_arithmetic():
    agent = TD3(NetworkConfig(), TD3Config(policy_delay=1, tau=0.25))
    state = agent.init(jax.random.PRNGKey(0))
    state = state.replace(target_critic=jax.tree.map(jnp.zeros_like, state.target_critic))
    new, _ = agent.update(state, _transitions(jax.random.PRNGKey(1), 8), jax.random.PRNGKey(2))
    for t, c in zip(jax.tree.leaves(new.target_critic), jax.tree.leaves(new.critic)):
        np.testing.assert_allclose(np.asarray(t), 0.25 * np.asarray(c), rtol=1e-5, atol=1e-7)


def test_the_anchor_term_pulls_the_actor_towards_the_anchor_by_the_critic_s_magnitude():
    """TD3State.anchor: the actor's loss adds weight * mean|Q_1| * mean((pi - pi_anchor)^2). With a
    critic that ignores the action (constant Q_1), only that term moves the actor: at Q_1 = 0 or
    weight 0 not at all; at Q_1 = 3 towards the anchor, the gap falling to a quarter. The actor
    at its own anchor steps as it does without one; anchor_gap is the mean square."""
    agent = TD3(NetworkConfig(), TD3Config(policy_delay=1, actor_lr=1e-3))
    state = agent.init(jax.random.PRNGKey(0))
    anchor = _constant(state.actor, [0.3, -0.7])  # acts (tanh 0.3, tanh -0.7) everywhere
    batch = _transitions(jax.random.PRNGKey(1), 64)
    update = jax.jit(agent.update_actor)
    leaves = lambda t: [np.asarray(x) for x in jax.tree.leaves(t)]  # noqa: E731
    gap0 = float(jnp.mean((agent.act(state.actor, batch.obs) - agent.act(anchor, batch.obs)) ** 2))
    assert gap0 > 0.1

    def run(q, weight, steps):
        s = state.replace(critic=_constant(state.critic, [q, q]), anchor=anchor)
        gaps = []
        for _ in range(steps):
            s, m = update(s, batch, weight)
            gaps.append(float(m["anchor_gap"]))
        return s, gaps

    for q, weight in ((0.0, 1.0), (3.0, 0.0)):
        s, gaps = run(q, weight, 1)
        assert gaps[0] == pytest.approx(gap0, rel=1e-5)
        assert all(np.array_equal(a, b) for a, b in zip(leaves(s.actor), leaves(state.actor)))
    s, gaps = run(3.0, 1.0, 20)
    assert all(b < a for a, b in zip(gaps[:6], gaps[1:6])) and max(gaps[6:]) < 0.25 * gap0  # Adam overshoots
    jax.tree.map(np.testing.assert_array_equal, s.anchor, anchor)  # frozen
    # at its anchor the term and its gradient vanish: the plain step, the plain loss
    plain, m_plain = update(state, batch)
    at_anchor, m = update(state.replace(anchor=state.actor), batch, 1.0)
    assert set(m_plain) == {"actor_loss"} and float(m["anchor_gap"]) == 0.0
    assert float(m["actor_loss"]) == pytest.approx(float(m_plain["actor_loss"]))
    for a, b in zip(leaves(plain.actor), leaves(at_anchor.actor)):
        np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-7)


def test_two_devices_step_the_anchored_actor_as_one_device_steps_the_whole_batch():
    """Data-parallel updates (axis_name) average the anchor term's mean|Q_1| over the devices as
    they average the gradients, so two halves of a batch (one with larger |Q|) step the actor as
    one device stepping the whole batch."""
    net, cfg = NetworkConfig(), TD3Config(policy_delay=1, actor_lr=1e-3)
    one, two = TD3(net, cfg), TD3(net, cfg, axis_name="d")
    state = one.init(jax.random.PRNGKey(0))
    state = state.replace(anchor=_constant(state.actor, [0.3, -0.7]))
    batch = _transitions(jax.random.PRNGKey(1), 64)
    batch = batch._replace(obs=batch.obs * jnp.where(jnp.arange(64) < 32, 1.0, 20.0)[:, None])  # uneven |Q|
    halves = jax.tree.map(lambda x: x.reshape((2, 32) + x.shape[1:]), batch)
    whole, _ = jax.jit(one.update_actor)(state, batch, 1.0)
    split, _ = jax.jit(jax.vmap(lambda b: two.update_actor(state, b, 1.0), axis_name="d"))(halves)
    for a, b in zip(jax.tree.leaves(whole.actor), jax.tree.leaves(split.actor)):
        np.testing.assert_allclose(np.asarray(b)[0], np.asarray(a), rtol=1e-5, atol=1e-5)  # 1 % of a step
        np.testing.assert_array_equal(np.asarray(b)[0], np.asarray(b)[1])


def test_critic_loss_falls_when_fitting_one_batch():
    agent = TD3(NetworkConfig(), TD3Config(critic_lr=1e-3))
    state = agent.init(jax.random.PRNGKey(0))
    batch = _transitions(jax.random.PRNGKey(1), 64)
    update = jax.jit(agent.update)
    losses = []
    for i in range(60):
        state, m = update(state, batch, jax.random.PRNGKey(i))
        losses.append(float(m["critic_loss"]))
    assert losses[-1] < 0.5 * losses[0]


def test_flat_optimizer_steps_as_the_per_array_one():
    """flat_optimizer runs Adam on one vector per network: the same parameters after several
    critic and actor updates, and its learning rates can still be set (with_learning_rates)."""
    batch = _transitions(jax.random.PRNGKey(1), 32)
    finals = []
    for flat in (False, True):
        agent = TD3(NetworkConfig(), TD3Config(policy_delay=1, flat_optimizer=flat))
        state = TD3.with_learning_rates(agent.init(jax.random.PRNGKey(0)), 2e-3, 1e-3)
        assert [float(x) for x in TD3.learning_rates(state)] == pytest.approx([2e-3, 1e-3])
        update = jax.jit(agent.update)
        for i in range(3):
            state, _ = update(state, batch, jax.random.PRNGKey(10 + i))
        finals.append(state)
    tree, flat = finals
    init = agent.init(jax.random.PRNGKey(0))
    # Adam's moments: one flat vector each instead of one array per parameter array
    assert len(jax.tree.leaves(flat.critic_opt)) < len(jax.tree.leaves(tree.critic_opt))
    for name in ("actor", "critic", "target_actor", "target_critic"):
        for a, b in zip(jax.tree.leaves(getattr(tree, name)), jax.tree.leaves(getattr(flat, name))):
            np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-5, atol=1e-6)
        moved = [not np.allclose(a, b) for a, b in zip(jax.tree.leaves(getattr(flat, name)),
                                                       jax.tree.leaves(getattr(init, name)))]
        assert any(moved), name


def test_td3_config_rejects_bad_values():
    with pytest.raises(ValueError, match="policy_delay=0"):
        TD3Config(policy_delay=0)
    with pytest.raises(ValueError, match="tau=2"):
        TD3Config(tau=2)
    with pytest.raises(ValueError, match="compute_dtype='float16' is not allowed: one of float32, bfloat16"):
        TD3Config(compute_dtype="float16")


def test_bfloat16_updates_compute_in_bfloat16_and_step_as_float32():
    """compute_dtype=bfloat16: the update's products run in bfloat16 (its program holds bf16 dots;
    acting's does not), parameters and optimiser states stay float32, and one critic and actor
    update moves the parameters as the float32 update does, to bfloat16's precision (Adam's first
    step is about sign(g), so gradients near zero may flip)."""
    net = NetworkConfig(n_opponents=2, n_teammates=1, pool_opponents=True)  # every kind of head
    batch = _transitions(jax.random.PRNGKey(1), 64, net.observation_size)
    key = jax.random.PRNGKey(2)
    agents = {dt: TD3(net, TD3Config(policy_delay=1, compute_dtype=dt)) for dt in ("float32", "bfloat16")}
    state = agents["float32"].init(jax.random.PRNGKey(0))
    programs = {dt: jax.jit(a.update).lower(state, batch, key).as_text() for dt, a in agents.items()}
    assert "bf16" in programs["bfloat16"] and "bf16" not in programs["float32"]
    assert "bf16" not in jax.jit(agents["bfloat16"].act).lower(state.actor, batch.obs).as_text()
    # the output layers compute in float32: a bfloat16 Q of 60.03 would come back as 60.0
    learn = agents["bfloat16"]
    q = learn.critic_net.apply({"params": _constant(state.critic, [60.03, 60.03])}, batch.obs, batch.action)
    np.testing.assert_allclose(np.asarray(q), 60.03, rtol=1e-7)
    acts = learn.learn_actor.apply({"params": _constant(state.actor, [0.3, -0.7])}, batch.obs)
    np.testing.assert_allclose(np.asarray(acts), np.tanh(np.float32([0.3, -0.7]))[None].repeat(64, 0), rtol=1e-6)
    ys = {dt: np.asarray(a.target(state, batch, key)) for dt, a in agents.items()}
    assert ys["bfloat16"].dtype == np.float32
    np.testing.assert_allclose(ys["bfloat16"], ys["float32"], rtol=0.05, atol=0.02)
    new = {dt: jax.jit(a.update)(state, batch, key)[0] for dt, a in agents.items()}
    kept = jax.tree.leaves((new["bfloat16"].critic, new["bfloat16"].actor, new["bfloat16"].critic_opt))
    assert {x.dtype for x in kept if jnp.issubdtype(x.dtype, jnp.floating)} == {jnp.dtype(jnp.float32)}
    for name in ("critic", "actor"):
        steps = [np.concatenate([np.ravel(n - o) for n, o in zip(jax.tree.leaves(getattr(new[dt], name)),
                                                                jax.tree.leaves(getattr(state, name)))])
                 for dt in ("float32", "bfloat16")]
        cos = steps[0] @ steps[1] / np.linalg.norm(steps[0]) / np.linalg.norm(steps[1])
        assert cos > 0.8, (name, cos)  # 0.96 and 0.97 (2-core CPU); unrelated steps: about 0
