"""The compiled training loop: all seeds, matches, buffers and updates in one jitted lax.scan.

One iteration steps every parallel match once with the learners' noisy actions (uniform random
during warm-up) and the frozen opponents' deterministic actions, writes every player's transition
to that player's ring buffer, and runs `updates_per_iter` TD3 updates per learner (after
`learning_starts`). Seeds sit on a leading axis [S], learners on [L] after it: each seed has its
own learners, buffers and keys. The loop leaves the device only between chunks.
"""

from __future__ import annotations

import dataclasses
import jax
import jax.numpy as jnp

from mjx_soccer.agents import replay
from mjx_soccer.agents.networks import NetworkConfig
from mjx_soccer.agents.td3 import TD3, TD3State, Transition
from mjx_soccer.config import TrainConfig
from mjx_soccer.env import EnvState, SoccerEnv


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Runner:
    """Everything a run carries on the device (checkpointed whole)."""

    env: EnvState  # [S, E]
    learners: TD3State  # [S, L]
    buffers: replay.Buffer  # [S, P]: one per player, learners first
    key: jax.Array  # [S]
    iteration: jax.Array  # i32: iterations done (env steps per seed = iteration * num_envs)

    def replace(self, **changes) -> "Runner":
        return dataclasses.replace(self, **changes)


class Trainer:
    """The static parts of a run: env, networks and the compiled functions built from them."""

    def __init__(self, cfg: TrainConfig):
        self.cfg = cfg
        self.env = SoccerEnv(cfg.env_config())
        home, away = cfg.teams
        self.num_learners, self.num_opponents = home, away
        self.net = NetworkConfig(head_sizes=cfg.head_sizes, trunk_sizes=cfg.trunk_sizes, n_opponents=away,
                                 n_teammates=home - 1, pool_opponents=away > 1)
        self.agent = TD3(self.net, cfg.td3_config())
        self.train_chunk = jax.jit(self._train_chunk, static_argnums=2, donate_argnums=0)
        self.evaluate = jax.jit(self._evaluate, static_argnums=2)

    # Initial state.
    def init(self, key: jax.Array) -> Runner:
        cfg = self.cfg
        seeds = jax.vmap(lambda s: jax.random.fold_in(key, s))(jnp.arange(cfg.num_seeds))

        def one(k):
            k_env, k_learn, k_run = jax.random.split(k, 3)
            env = jax.vmap(self.env.reset)(jax.random.split(k_env, cfg.num_envs))
            learners = jax.vmap(self.agent.init)(jax.random.split(k_learn, self.num_learners))
            d, a = self.env.observation_size, self.env.action_size
            example = Transition(obs=jnp.zeros(d), action=jnp.zeros(a), reward=jnp.zeros(()),
                                 next_obs=jnp.zeros(d), terminated=jnp.zeros((), bool))
            buf = replay.init_buffer(cfg.buffer_size, example)
            buffers = jax.tree.map(lambda x: jnp.broadcast_to(x, (self.env.num_players,) + x.shape), buf)
            return env, learners, buffers, k_run

        env, learners, buffers, k_run = jax.jit(jax.vmap(one))(seeds)
        runner = Runner(env=env, learners=learners, buffers=buffers, key=k_run, iteration=jnp.zeros((), jnp.int32))
        # Distinct device buffers for every leaf (targets start equal to the online networks), so
        # that the whole runner can be donated; committed to the device as the chunk's outputs
        # are, so that the second chunk does not compile again.
        runner = jax.tree.map(lambda x: jnp.array(x, copy=True), runner)
        return jax.device_put(runner, jax.devices()[0])

    # One iteration.
    def _actions(self, runner: Runner, keys, opponents):
        """f32[S, E, A, action]: learners explore (uniform during warm-up), opponents act greedily.

        keys: [S], one per seed."""
        cfg, agent, L = self.cfg, self.agent, self.num_learners
        obs = runner.env.obs  # [S, E, A, D]
        warm = runner.iteration * cfg.num_envs < cfg.random_steps

        def one_seed(actors, o, k):  # actors: [L, ...]; o: [E, A, D]
            k_noise, k_uniform = jax.random.split(k)
            noisy = jax.vmap(agent.explore, in_axes=(0, 1, 0), out_axes=1)(
                actors, o[:, :L], jax.random.split(k_noise, L))  # [E, L, a]
            uniform = jax.random.uniform(k_uniform, noisy.shape, minval=-1.0, maxval=1.0)
            return jnp.where(warm, uniform, noisy)

        acts = jax.vmap(one_seed)(runner.learners.actor, obs, keys)
        if self.num_opponents:
            opp = jax.vmap(lambda p, o: agent.act(p, o), in_axes=(0, 2), out_axes=2)(opponents, obs[:, :, L:])
            acts = jnp.concatenate([acts, opp], axis=2)
        return acts

    def _update_learners(self, runner: Runner, keys):
        """updates_per_iter TD3 updates for every seed and learner (ES batches where switched on).

        keys: [S], one per seed."""
        cfg, L, P = self.cfg, self.num_learners, self.env.num_players
        sources = [[l] + (list(range(L, P)) if cfg.es else []) for l in range(L)]

        def one_seed(learners, buffers, k):
            def one_update(learners, k_upd):
                ks = jax.random.split(k_upd, 2 * L)
                new, metrics = [], []
                for l in range(L):
                    bufs = [jax.tree.map(lambda x, i=i: x[i], buffers) for i in sources[l]]
                    batch = replay.sample_shared(bufs, ks[2 * l], cfg.batch_size)
                    state_l = jax.tree.map(lambda x, l=l: x[l], learners)
                    s, m = self.agent.update(state_l, batch, ks[2 * l + 1])
                    new.append(s)
                    metrics.append(m)
                stacked = jax.tree.map(lambda *xs: jnp.stack(xs), *new)
                return stacked, jax.tree.map(lambda *xs: jnp.mean(jnp.stack(xs)), *metrics)

            return jax.lax.scan(one_update, learners, jax.random.split(k, cfg.updates_per_iter))

        learners, metrics = jax.vmap(one_seed)(runner.learners, runner.buffers, keys)
        return learners, jax.tree.map(jnp.mean, metrics)

    def iteration(self, runner: Runner, opponents=None) -> tuple[Runner, dict]:
        cfg = self.cfg
        keys = jax.vmap(lambda k: jax.random.split(k, 3))(runner.key)  # [S, 3]: next, act, update
        actions = self._actions(runner, keys[:, 1], opponents)
        prev = runner.env
        env = jax.vmap(jax.vmap(self.env.step))(prev, actions)
        trans = Transition(obs=prev.obs, action=actions, reward=env.reward, next_obs=env.next_obs,
                           terminated=jnp.broadcast_to(env.terminated[..., None], env.reward.shape))
        per_player = jax.tree.map(lambda x: jnp.swapaxes(x, 1, 2), trans)  # [S, A, E, ...]
        buffers = jax.vmap(jax.vmap(replay.add))(runner.buffers, per_player)
        runner = runner.replace(env=env, buffers=buffers)
        started = (runner.iteration + 1) * cfg.num_envs >= cfg.learning_starts
        zero = {"critic_loss": jnp.zeros(()), "actor_loss": jnp.zeros(()), "q": jnp.zeros(())}
        if cfg.updates_per_iter:
            learners, upd = jax.lax.cond(started, lambda r: self._update_learners(r, keys[:, 2]),
                                         lambda r: (r.learners, zero), runner)
        else:
            learners, upd = runner.learners, zero
        done = env.terminated | env.truncated
        home_goal = env.metrics["goals/home"]
        metrics = {
            "reward": jnp.mean(env.reward[..., : self.num_learners]),
            "episodes": jnp.sum(done.astype(jnp.float32)) / cfg.num_seeds,
            "goals": jnp.sum(home_goal) / cfg.num_seeds,
            "vel_to_ball": jnp.mean(env.metrics["vel_to_ball/home"]),
            "nonfinite": jnp.sum(env.metrics["nonfinite"]),
            **upd,
        }
        runner = runner.replace(learners=learners, key=keys[:, 0], iteration=runner.iteration + 1)
        return runner, metrics

    def _train_chunk(self, runner: Runner, opponents, n_iters: int):
        def body(r, _):
            return self.iteration(r, opponents)
        runner, metrics = jax.lax.scan(body, runner, None, length=n_iters)
        return runner, jax.tree.map(jnp.mean, metrics) | {
            "episodes": jnp.sum(metrics["episodes"]), "goals": jnp.sum(metrics["goals"]),
            "nonfinite": jnp.sum(metrics["nonfinite"])}

    # Evaluation.
    def _evaluate(self, actor_params, key, n_episodes: int, opponents=None) -> dict:
        """Deterministic play of n_episodes matches per learner set.

        actor_params: [S, L, ...] learner actors. Returns per seed: success rate (a home goal
        within the time limit), mean episode length (steps) and mean home vel-to-ball.
        """
        env, L = self.env, self.num_learners
        steps = env.cfg.max_episode_steps

        def one(params, k):
            state = jax.vmap(env.reset)(jax.random.split(k, n_episodes))

            def body(carry, _):
                s, alive, success, length, vtb = carry
                obs = s.obs
                acts = jax.vmap(self.agent.act, in_axes=(0, 1), out_axes=1)(params, obs[:, :L])
                if self.num_opponents:
                    opp = jax.vmap(self.agent.act, in_axes=(0, 1), out_axes=1)(opponents, obs[:, L:])
                    acts = jnp.concatenate([acts, opp], axis=1)
                s = jax.vmap(env.step)(s, acts)
                done = s.terminated | s.truncated
                success = success | (alive & (s.metrics["goals/home"] > 0))
                length = length + alive.astype(jnp.float32)
                vtb = vtb + jnp.where(alive, s.metrics["vel_to_ball/home"], 0.0)
                return (s, alive & ~done, success, length, vtb), None

            zeros = jnp.zeros(n_episodes)
            init = (state, jnp.ones(n_episodes, bool), jnp.zeros(n_episodes, bool), zeros, zeros)
            (_, _, success, length, vtb), _ = jax.lax.scan(body, init, None, length=steps)
            return {"success_rate": jnp.mean(success.astype(jnp.float32)), "episode_length": jnp.mean(length),
                    "vel_to_ball": jnp.mean(vtb / jnp.maximum(length, 1.0))}

        keys = jax.random.split(key, jax.tree.leaves(actor_params)[0].shape[0])
        return jax.vmap(one)(actor_params, keys)

