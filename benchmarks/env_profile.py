"""Where a control step's time goes: MJX pipeline stages and the env's own work, per match-step.

    python benchmarks/env_profile.py --scenario 2v2 --batch 16384

Times cumulative prefixes of the arena's physics step as MJX's forward pipeline composes it
(kinematics, inertia and its factor, collision, constraints, velocity terms, actuation, solver,
integration; the factor, acceleration and solver as mjx_soccer/env/physics.py runs them for the
arena's options, `--set OPTION=VALUE`) over a batch of matches from real kick-offs, then one full env.step (substeps plus observations, rewards, statistics, throw-in and
auto-reset). Differences between prefixes give each stage's cost. Uses MJX's internal modules
(mujoco.mjx._src) as they are in mujoco-mjx 3.17.0.

Each prefix feeds a checksum of every floating-point field of its output back into the next
physics step, so XLA cannot drop a stage whose results no later stage of the prefix reads (until
2026-12-15 the checksum read only qpos, qacc and cvel: the collision and constraint stages were
eliminated from their prefixes and their cost was counted in the solver's row). The checksum's
own cost is the "checksum (baseline)" prefix, subtracted from the first stage.

`--cost` also prints XLA's cost analysis of each prefix compiled as one physics step (no loop):
bytes accessed and flops per match, whose differences are each stage's share of the memory
traffic. They are the compiler's estimates for this backend's fusions (a GPU fuses differently
from a CPU), not measurements; a memory-bound step runs at about bandwidth / bytes physics steps
per second. The empty prefix reads the model's per-match fields and copies the state in and out.
XLA's cost analysis counts a loop's body once, whatever its trip count, so these programs write
out the solver's iterations and each line search's steps (`count_every_iteration`: the same
arithmetic; under vmap both are selects anyway). Until 2026-12-17's twentieth session they did
not, and the solver's row held one iteration and one line-search step.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys

import jax
import jax.numpy as jnp

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from mjx_soccer.runtime import configure_cpu_threads  # noqa: E402

configure_cpu_threads()
from mjx_soccer.env import make, physics  # noqa: E402  (first: it imports mujoco.mjx without the Warp notices)

from mujoco.mjx._src import collision_driver, constraint, forward, smooth  # noqa: E402
from mujoco.mjx._src import solver as mjx_solver  # noqa: E402

from benchmarks.env_sps import parse_env_options  # noqa: E402
from benchmarks.timing import timed  # noqa: E402

def stages(cfg, unroll_solver: bool | None = None):
    """The arena's physics step as MJX's stages, with cfg's mass-matrix factor and solver (its
    iterations written out with unroll_solver=True; default: cfg's)."""
    bm = cfg.block_mass
    unroll = cfg.unroll_solver if unroll_solver is None else unroll_solver
    return [
        ("kinematics + com", lambda m, d: smooth.com_pos(m, smooth.kinematics(m, d))),
        ("crb + factor_m", lambda m, d: physics.factor_mass(m, smooth.crb(m, d), bm)),
        ("collision", collision_driver.collision),
        ("make_constraint + transmission", lambda m, d: smooth.transmission(m, constraint.make_constraint(m, d))),
        ("fwd_velocity", forward.fwd_velocity),
        ("actuation + acceleration", lambda m, d: physics.acceleration(m, forward.fwd_actuation(m, d), bm)),
        ("solver", lambda m, d: physics.solve(m, d, unroll, bm)),
        ("euler integrate", forward.euler),
    ]


def _time(fn, args, repeats):
    return timed(lambda: jax.block_until_ready(fn(*args)), repeats)[1]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", default="2v2", choices=["1v0", "1v1", "2v2"])
    p.add_argument("--batch", type=int, default=16384)
    p.add_argument("--iters", type=int, default=20, help="physics steps per timed call")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--cost", action="store_true",
                   help="also XLA's bytes and flops per match of each stage (one more compilation per stage)")
    p.add_argument("--set", action="append", default=[], metavar="OPTION=VALUE",
                   help="an arena option (e.g. block_mass=false: MJX's dense mass matrix)")
    args = p.parse_args(argv)
    try:
        env_options = parse_env_options(args.set)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    home, away = {"1v0": (1, 0), "1v1": (1, 1), "2v2": (2, 2)}[args.scenario]
    env = make(home, away, **env_options)
    pipeline = stages(env.cfg)
    state = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(0), args.batch))
    models = jax.vmap(env.match_model)(state.pitch)
    data = state.data
    print(f"# {jax.devices()[0].device_kind}, {args.scenario}, batch {args.batch}, nv {env.mj_model.nv}, "
          f"{env.cfg.n_substeps} substeps per control step; arena options {env_options or 'default'}")

    def prefix(k):
        def run(m, d):
            def body(d, _):
                out = d
                for _, stage in pipeline[:k]:
                    out = stage(m, out)
                # Feed every output back, so that nothing is loop-invariant or dead code.
                bump = 1e-12 * sum(jnp.sum(x) for x in jax.tree.leaves(out)
                                   if jnp.issubdtype(x.dtype, jnp.floating))
                return d.replace(qpos=d.qpos + bump), None
            return jax.lax.scan(body, d, None, length=args.iters)[0]
        return jax.jit(jax.vmap(run))

    rows, prev = [], _time(prefix(0), (models, data), args.repeats) / args.iters  # the checksum alone
    base = prev
    for k in range(1, len(pipeline) + 1):
        t = _time(prefix(k), (models, data), args.repeats) / args.iters
        rows.append((pipeline[k - 1][0], t - prev, t))
        prev = t
    full_step = jax.jit(jax.vmap(env.step))
    actions = jnp.zeros((args.batch, env.num_players, env.action_size))

    def env_steps(s):
        return jax.lax.scan(lambda s, _: (full_step(s, actions), None), s, None, length=args.iters)[0]

    t_env = _time(jax.jit(env_steps), (state,), args.repeats) / args.iters
    per_phys = prev - base
    print(f"\n{'stage':>32} {'us / physics step / 1k matches':>30} {'share':>7}")
    print(f"{'checksum (baseline)':>32} {base / args.batch * 1e3 * 1e6:>30.1f} {'':>7}")
    for name, dt, _ in rows:
        print(f"{name:>32} {dt / args.batch * 1e3 * 1e6:>30.1f} {dt / per_phys:>7.1%}")
    physics = per_phys * env.cfg.n_substeps
    print(f"\n{'one physics step (sum)':>32} {per_phys / args.batch * 1e9:>30.1f}")
    print(f"{'control step: substeps':>32} {physics / args.batch * 1e9:>30.1f} {physics / t_env:>7.1%}")
    print(f"{'control step: env.step total':>32} {t_env / args.batch * 1e9:>30.1f}")
    print(f"{'env.step match-steps/s':>32} {args.batch / t_env:>30,.0f}")
    if args.cost:
        print_cost(env.cfg, models, data)
    return 0


def _line_search_written_out(cond_fun, body_fun, init_val, max_iter):
    """mujoco.mjx._src.solver._while_loop_scan (the line search's loop: a scan of max_iter steps,
    each a cond that stops at cond_fun) as max_iter steps of straight-line code, each kept where
    the loop would still run: the same values, every step visible to XLA's cost analysis."""
    val, go = init_val, cond_fun(init_val)
    for _ in range(max_iter):
        new = body_fun(val)
        val = jax.tree.map(lambda a, b: jnp.where(go, a, b), new, val)
        go = go & cond_fun(new)
    return val


@contextlib.contextmanager
def count_every_iteration():
    """Inside: MJX's line search traces with its steps written out (_line_search_written_out), so
    that a cost analysis counts each of them; stages(cfg, unroll_solver=True) does the same for
    the solver's iterations."""
    scan = mjx_solver._while_loop_scan  # (an AttributeError if MJX renames it: the patch would do nothing)
    mjx_solver._while_loop_scan = _line_search_written_out
    try:
        yield
    finally:
        mjx_solver._while_loop_scan = scan


def stage_costs(pipeline, models, data) -> list[tuple[str, float, float]]:
    """[(stage, bytes, flops)] per match of one physics step, each the difference of XLA's cost
    analysis of the prefix that ends with the stage and of the one before it; the first row
    ("state and model") is the empty prefix. Give it a pipeline whose loops are written out
    (stages(cfg, unroll_solver=True), traced inside count_every_iteration): XLA counts a loop's
    body once."""
    batch = jax.tree.leaves(data)[0].shape[0]
    rows, prev = [], (0.0, 0.0)
    for k in range(len(pipeline) + 1):
        def run(m, d, k=k):
            for _, stage in pipeline[:k]:
                d = stage(m, d)
            return d
        cost = jax.jit(jax.vmap(run)).lower(models, data).compile().cost_analysis()
        cost = cost[0] if isinstance(cost, (list, tuple)) else cost  # a list in older jax
        now = (cost.get("bytes accessed", 0.0) / batch, cost.get("flops", 0.0) / batch)
        rows.append((pipeline[k - 1][0] if k else "state and model", now[0] - prev[0], now[1] - prev[1]))
        prev = now
    return rows


def print_cost(cfg, models, data) -> None:
    """The cost table of cfg's physics step, every solver iteration and line-search step counted."""
    with count_every_iteration():
        rows = stage_costs(stages(cfg, unroll_solver=True), models, data)
    total = sum(b for _, b, _ in rows)
    print(f"\nXLA's cost analysis, one physics step per match ({jax.default_backend()}'s fusions; estimates; "
          f"every solver iteration and line-search step counted)")
    print(f"{'stage':>32} {'KB':>9} {'share':>7} {'kflop':>9}")
    for name, b, f in rows:
        print(f"{name:>32} {b / 1e3:>9.1f} {b / total:>7.1%} {f / 1e3:>9.1f}")
    print(f"{'one physics step':>32} {total / 1e3:>9.1f} {1:>7.1%} {sum(f for _, _, f in rows) / 1e3:>9.1f}")


if __name__ == "__main__":
    sys.exit(main())
