"""The anchored 2v2 run's final team as the shipped 2v2 team (2026-12-24, fifty-first session).

python benchmarks/results/2026-12-24-h200-anchor/ship2v2.py  (run from the repository root)

The run's final_policy.msgpack holds its learners as [seed, learner]; the shipped file holds a
team as [agent] with names RUN@STEP/learnerI and the arena of its matches, as a selection's
selected.msgpack (the run's snapshots stayed on the device, so it is the final team, not a
selection). The team it replaces is kept beside this script (previous_shipped_2v2.msgpack).
"""
import os
import shutil

import jax

from mjx_soccer import checkpoint
from mjx_soccer.agents.policy import SHIPPED_DIR, net_from_meta, save_agents

HERE = os.path.dirname(os.path.abspath(__file__))
RUN = os.path.join(HERE, "2v2_init_actor_opponent_actor_hold_500000_actor_anchor_0.4_")
params, meta = checkpoint.load_params(os.path.join(RUN, "final_policy.msgpack"))
assert meta["axes"] == ["seed", "learner"] and meta["num_seeds"] == 1 and meta["num_learners"] == 2
team = jax.tree.map(lambda x: x[0], params)  # [learner, ...] of seed 0
name = f"seed{meta['seed']}@{meta['env_steps']}"
shipped = os.path.join(SHIPPED_DIR, "2v2.msgpack")
previous = os.path.join(HERE, "previous_shipped_2v2.msgpack")
if not os.path.exists(previous):
    shutil.copy(shipped, previous)
save_agents(shipped, team, net_from_meta(meta), [f"{name}/learner0", f"{name}/learner1"],
            {"stage": "2v2", "selected_from": "benchmarks/results/2026-12-24-h200-anchor/" + os.path.basename(RUN),
             "control_timestep": 0.05, "physics_timestep": meta["physics_timestep"],
             "trained_control_timestep": meta["control_timestep"],
             "trained_physics_timestep": meta["physics_timestep"], "features": meta["features"]})
print(f"{shipped}: {name} learners 0 and 1")
