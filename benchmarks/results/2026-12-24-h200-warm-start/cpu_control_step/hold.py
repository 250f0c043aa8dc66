"""Diagnostic: shipped:1v1 (HCT, trained at 0.1 s) against shipped:1v0 in the 0.05 s arena, the
learner holding each action for HOLD control steps (the 1v0 agent acts every step)."""
import sys, time
import jax, jax.numpy as jnp
from mjx_soccer.agents.policy import load_team
from mjx_soccer.env import vmap_matches
from mjx_soccer.env.config import EnvConfig
from mjx_soccer.evaluation.match import Matches

hold, episodes, k = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
me, opp = load_team("shipped:1v1", 1), load_team("shipped:1v0", 1)
m = Matches(EnvConfig(home=1, away=1, control_timestep=0.05, features=me.features, away_features=opp.features), me.net, opp.net, slots=k)
env = m.env
home = jax.tree.map(lambda x: x[None], me.params); away = jax.tree.map(lambda x: x[None], opp.params)

@jax.jit
def run(key):
    s = vmap_matches(env.reset, 2)(jax.random.split(key, (1, k)))
    a0 = m._actions(home, away, s)
    def body(c):
        s, last, t, started, counted, wins, losses, n = c
        a = m._actions(home, away, s)
        a = a.at[..., 0, :].set(jnp.where((t % hold == 0)[..., None], a[..., 0, :], last[..., 0, :]))
        s2 = vmap_matches(env.step, 2)(s, a)
        done = s2.terminated | s2.truncated
        f = (done & counted).astype(jnp.float32)
        wins = wins + jnp.sum(f * (s2.metrics["goals/home"] > 0)); losses = losses + jnp.sum(f * (s2.metrics["goals/away"] > 0))
        n = n + jnp.sum(f)
        rank = jnp.cumsum(done, axis=1) - 1
        counted = jnp.where(done, done & (started[:, None] + rank < episodes), counted)
        started = jnp.minimum(started + jnp.sum(done, axis=1), episodes)
        t = jnp.where(done, 0, t + 1)
        return s2, a, t, started, counted, wins, losses, n
    c = (s, a0, jnp.zeros((1, k), jnp.int32), jnp.full((1,), min(k, episodes), jnp.int32),
         jnp.broadcast_to(jnp.arange(k) < episodes, (1, k)), 0.0, 0.0, 0.0)
    out = jax.lax.while_loop(lambda c: jnp.any(c[4]), body, c)
    return out[5], out[6], out[7]

t0 = time.time()
w, l, n = (float(x) for x in run(jax.random.key(12345)))
print(f"hold={hold}: success {w/n:.4f} ± {(w/n*(1-w/n)/n)**.5:.4f}, opponent {l/n:.4f}, {n:.0f} matches, {time.time()-t0:.0f} s")
