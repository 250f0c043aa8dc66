"""The start actors init_actor=opponent gives: 2v2 from shipped:1v1, 1v1 from shipped:1v0, as policy files."""
import jax
from mjx_soccer.agents.networks import NetworkConfig, init_params
from mjx_soccer.agents.policy import load_team
from mjx_soccer.agents.transfer import transfer_actor
from mjx_soccer.checkpoint import save_params
for src, dst, stage, path in [("shipped:1v1", NetworkConfig(n_opponents=2, n_teammates=1, pool_opponents=True), "2v2", "/tmp/start/2v2.msgpack"),
                              ("shipped:1v0", NetworkConfig(n_opponents=1), "1v1", "/tmp/start/1v1.msgpack")]:
    t = load_team(src, 1)
    p = transfer_actor(jax.tree.map(lambda x: x[0], t.params), t.net, dst, init_params(dst, jax.random.PRNGKey(0))[0])
    meta = dict(stage=stage, features="authors", head_sizes=[32, 64], trunk_sizes=[256, 256], n_opponents=dst.n_opponents,
                n_teammates=dst.n_teammates, pool_opponents=dst.pool_opponents, axes=["agent"], names=[f"start_from_{src}"],
                control_timestep=0.05, physics_timestep=0.005)
    save_params(path, jax.tree.map(lambda x: x[None], p), meta)
    print(path)
