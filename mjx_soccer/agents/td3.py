"""TD3 (Fujimoto et al. 2018) for one learner, as pure functions; vmap them over learners.

Clipped double-Q targets, target-policy smoothing, delayed policy and soft target updates
(optax.incremental_update on policy-update steps, as the authors' code). Timeouts are not
terminal: the target bootstraps unless the transition `terminated`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import optax

from mjx_soccer.agents.networks import Actor, Critic, NetworkConfig, TwinCritic, init_params


COMPUTE_DTYPES = ("float32", "bfloat16")
ACTOR_METRICS = ("actor_loss", "anchor_gap")  # update_actor's metrics (anchor_gap only with an anchor)


@dataclasses.dataclass(frozen=True, kw_only=True)
class TD3Config:
    actor_lr: float = 1e-4
    critic_lr: float = 1e-4
    gamma: float = 0.99
    tau: float = 0.005
    policy_delay: int = 2
    exploration_noise: float = 0.1
    target_noise: float = 0.1
    noise_clip: float = 0.5
    flat_optimizer: bool = True
    """Run Adam on one flat vector per network (optax.flatten) instead of on every parameter array:
    the same arithmetic in fewer, larger kernels. False: one Adam state per parameter array."""
    compute_dtype: str = "float32"
    """The networks' computation dtype in the gradient updates (the target, the critic and actor
    losses and their gradients): float32, or bfloat16 (mixed precision, as FastTD3's `amp`:
    float32 parameters, optimiser states, losses and output layers). Acting and evaluation compute
    in float32."""

    def __post_init__(self):
        if self.policy_delay < 1:
            raise ValueError(f"policy_delay={self.policy_delay} is not allowed: a positive integer")
        if not 0.0 < self.tau <= 1.0:
            raise ValueError(f"tau={self.tau} is not allowed: in (0, 1]")
        if not 0.0 <= self.gamma <= 1.0:
            raise ValueError(f"gamma={self.gamma} is not allowed: in [0, 1]")
        if self.compute_dtype not in COMPUTE_DTYPES:
            raise ValueError(f"compute_dtype={self.compute_dtype!r} is not allowed: one of {', '.join(COMPUTE_DTYPES)}")
        for name in ("actor_lr", "critic_lr", "exploration_noise", "target_noise", "noise_clip"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}={v} is not allowed: a non-negative number")


class Transition(NamedTuple):
    obs: jax.Array  # f32[..., D]
    action: jax.Array  # f32[..., A]
    reward: jax.Array  # f32[...]: one step's reward, or an n-step batch's discounted sum
    next_obs: jax.Array  # f32[..., D]: the observation the target bootstraps from
    terminated: jax.Array  # bool[...]
    truncated: jax.Array | None = None  # bool[...]: stored only for n-step sampling (the match ended)
    steps: jax.Array | None = None  # f32[...]: rewards folded into `reward` (n-step batches; None: 1)


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class TD3State:
    actor: Any
    critic: Any
    target_actor: Any
    target_critic: Any
    actor_opt: Any
    critic_opt: Any
    step: jax.Array  # i32: critic updates done
    anchor: Any = None
    """Actor parameters the actor is pulled towards (update_actor's anchor term; the training loop
    sets the actor a run starts from, TrainConfig.actor_anchor), frozen; None: no anchor term."""

    def replace(self, **changes) -> "TD3State":
        return dataclasses.replace(self, **changes)


class TD3:
    """Networks and optimisers of one learner; methods are pure (jit and vmap them)."""

    def __init__(self, net: NetworkConfig, cfg: TD3Config, axis_name: str | None = None):
        """axis_name: average gradients over this mapped axis (data-parallel devices) before
        every optimiser step, so that replicated parameters stay identical."""
        self.net, self.cfg, self.axis_name = net, cfg, axis_name
        self.actor_net = Actor(net)  # acting, in the policy's own dtype
        learn = dataclasses.replace(net, dtype=cfg.compute_dtype)  # the updates' networks: the same parameters
        self.learn_actor, self.critic_net, self.first_critic = Actor(learn), TwinCritic(learn), Critic(learn)
        # The learning rates live in the optimiser states (with_learning_rates sets them per seed).
        adam = optax.inject_hyperparams(optax.adam)
        wrap = optax.flatten if cfg.flat_optimizer else (lambda tx: tx)
        self.actor_tx = wrap(adam(learning_rate=cfg.actor_lr))
        self.critic_tx = wrap(adam(learning_rate=cfg.critic_lr))

    def init(self, key: jax.Array) -> TD3State:
        actor, critic = init_params(self.net, key)
        return TD3State(actor=actor, critic=critic, target_actor=actor, target_critic=critic,
                        actor_opt=self.actor_tx.init(actor), critic_opt=self.critic_tx.init(critic),
                        step=jnp.zeros((), jnp.int32))

    @staticmethod
    def with_learning_rates(state: TD3State, actor_lr, critic_lr) -> TD3State:
        """state whose actor and critic optimisers step at these learning rates from now on
        (scalars, broadcast over any leading axes of a stacked state)."""
        def set_lr(opt, lr):
            old = opt.hyperparams["learning_rate"]
            lr = jnp.broadcast_to(jnp.asarray(lr, old.dtype), old.shape)
            return opt._replace(hyperparams={**opt.hyperparams, "learning_rate": lr})
        return state.replace(actor_opt=set_lr(state.actor_opt, actor_lr), critic_opt=set_lr(state.critic_opt, critic_lr))

    @staticmethod
    def learning_rates(state: TD3State) -> tuple[jax.Array, jax.Array]:
        """The (actor, critic) learning rates a state's optimisers step at."""
        return state.actor_opt.hyperparams["learning_rate"], state.critic_opt.hyperparams["learning_rate"]

    def _average(self, grads):
        return grads if self.axis_name is None else jax.lax.pmean(grads, self.axis_name)

    def act(self, actor_params, obs: jax.Array) -> jax.Array:
        return self.actor_net.apply({"params": actor_params}, obs)

    def explore(self, actor_params, obs: jax.Array, key: jax.Array) -> jax.Array:
        a = self.act(actor_params, obs)
        noise = self.cfg.exploration_noise * jax.random.normal(key, a.shape)
        return jnp.clip(a + noise, -1.0, 1.0)

    def smoothed_target_action(self, target_actor, next_obs, key):
        """pi'(s') + clip(N(0, target_noise), -noise_clip, noise_clip), clipped to [-1, 1]."""
        a = self.learn_actor.apply({"params": target_actor}, next_obs)
        eps = jnp.clip(self.cfg.target_noise * jax.random.normal(key, a.shape),
                       -self.cfg.noise_clip, self.cfg.noise_clip)
        return jnp.clip(a + eps, -1.0, 1.0)

    def target(self, state: TD3State, batch: Transition, key: jax.Array) -> jax.Array:
        """y = r + gamma^k (1 - terminated) min_n Q'_n(s', a~), k = batch.steps (1 if None)."""
        a_next = self.smoothed_target_action(state.target_actor, batch.next_obs, key)
        q_next = self.critic_net.apply({"params": state.target_critic}, batch.next_obs, a_next)
        not_done = 1.0 - batch.terminated.astype(jnp.float32)
        discount = self.cfg.gamma if batch.steps is None else self.cfg.gamma ** batch.steps
        return batch.reward + discount * not_done * jnp.min(q_next, axis=0)

    def update_critic(self, state: TD3State, batch: Transition, key: jax.Array) -> tuple[TD3State, dict]:
        """One critic step towards the clipped double-Q target; counts the update."""
        y = jax.lax.stop_gradient(self.target(state, batch, key))

        def critic_loss(params):
            q = self.critic_net.apply({"params": params}, batch.obs, batch.action)
            return jnp.mean(jnp.sum((q - y[None]) ** 2, axis=0)), q

        (c_loss, q), grads = jax.value_and_grad(critic_loss, has_aux=True)(state.critic)
        grads = self._average(grads)
        updates, critic_opt = self.critic_tx.update(grads, state.critic_opt, state.critic)
        critic = optax.apply_updates(state.critic, updates)
        state = state.replace(critic=critic, critic_opt=critic_opt, step=state.step + 1)
        return state, {"critic_loss": c_loss, "q": jnp.mean(q)}

    def actor_due(self, step: jax.Array) -> jax.Array:
        """Whether the update that brought the count to `step` also updates the actor and targets."""
        return step % self.cfg.policy_delay == 0

    def update_actor(self, state: TD3State, batch: Transition, anchor_weight=0.0) -> tuple[TD3State, dict]:
        """The delayed step: the actor ascends the first critic; then the soft target updates.

        With state.anchor, the loss adds anchor_weight * mean|Q_1| * mean((pi(s) - pi_anchor(s))^2),
        TD3+BC's term (Fujimoto and Gu 2021: there alpha = 1 / anchor_weight = 2.5, towards the
        dataset's actions) towards the anchor actor's actions, scaled by the critic's magnitude
        (no gradient through it) so that the weight does not depend on the reward's scale.
        Metrics: actor_loss (-mean Q_1) and, with an anchor, anchor_gap (the mean square)."""
        first = jax.tree.map(lambda x: x[0], state.critic["twins"])  # only Q_1 is needed
        anchored = state.anchor is not None
        if anchored:
            a0 = jax.lax.stop_gradient(self.learn_actor.apply({"params": state.anchor}, batch.obs).astype(jnp.float32))

        def actor_loss(params):
            a = self.learn_actor.apply({"params": params}, batch.obs)
            q = self.first_critic.apply({"params": first}, batch.obs, a)
            q_loss = -jnp.mean(q)
            if not anchored:
                return q_loss, {"actor_loss": q_loss}
            gap = jnp.mean((a.astype(jnp.float32) - a0) ** 2)
            scale = jax.lax.stop_gradient(self._average(jnp.mean(jnp.abs(q))))  # the whole batch's, over devices
            return q_loss + anchor_weight * scale * gap, {"actor_loss": q_loss, "anchor_gap": gap}

        (_, metrics), g = jax.value_and_grad(actor_loss, has_aux=True)(state.actor)
        g = self._average(g)
        upd, actor_opt = self.actor_tx.update(g, state.actor_opt, state.actor)
        actor = optax.apply_updates(state.actor, upd)
        tau = self.cfg.tau
        return state.replace(actor=actor, actor_opt=actor_opt,
                             target_actor=optax.incremental_update(actor, state.target_actor, tau),
                             target_critic=optax.incremental_update(state.critic, state.target_critic, tau)), metrics

    @staticmethod
    def idle_actor_metrics(anchored: bool) -> dict:
        """update_actor's metrics as zeros, for an update that does not step the actor."""
        return {k: jnp.zeros(()) for k in (ACTOR_METRICS if anchored else ACTOR_METRICS[:1])}

    def update(self, state: TD3State, batch: Transition, key: jax.Array, anchor_weight=0.0) -> tuple[TD3State, dict]:
        """One critic update; every policy_delay-th call also the actor and the targets
        (update_actor, with anchor_weight where the state has an anchor).

        Under vmap the step count is batched and lax.cond runs both branches; the training loop
        therefore calls update_critic and update_actor itself, with one unbatched actor_due."""
        state, metrics = self.update_critic(state, batch, key)
        idle = self.idle_actor_metrics(state.anchor is not None)
        state, a_metrics = jax.lax.cond(self.actor_due(state.step), lambda s: self.update_actor(s, batch, anchor_weight),
                                        lambda s: (s, idle), state)
        return state, {**metrics, **a_metrics}
