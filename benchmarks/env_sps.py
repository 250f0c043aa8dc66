"""Environment throughput: match-steps/s and agent-steps/s of the MJX arena, next to dm_control.

    python benchmarks/env_sps.py                                  # GPU defaults
    python benchmarks/env_sps.py --batch-sizes 8 --steps 10       # a quick CPU check

For each scenario and batch size it jits a lax.scan of `--steps` control steps (random actions
drawn on the device, auto-resets included), reports the compile time apart, then times
`--repeats` calls of the compiled rollout and keeps the median. Peak device memory per 1,000
matches comes from XLA's memory analysis of the compiled rollout (arguments + outputs + temps).
Where dm-control is installed, dm_control's own soccer is measured in the same run on one CPU
core with random actions at the same control step, and the ratio is printed.

    python benchmarks/env_sps.py --scenarios 2v2 --batch-sizes 256 --against nearest_contacts=false,ls_iterations=4

Each --against (repeatable) is another arena, comma-separated options over the first's: all of
them are compiled first, then timed in turn within each repeat (one call each, round after
round), so that a machine's drift from minute to minute falls on all alike; the "x first" column
is each one's median speed over the first's.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time

import jax
import jax.numpy as jnp
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from mjx_soccer.runtime import configure_cpu_threads  # noqa: E402

configure_cpu_threads()
from mjx_soccer.env import make  # noqa: E402
from mjx_soccer.config import parse_number  # noqa: E402
from mjx_soccer.env.config import EnvConfig  # noqa: E402

from benchmarks.timing import non_negative_int, positive_int, positive_ints  # noqa: E402
from mjx_soccer.cli import refuse  # noqa: E402

SCENARIOS = {"1v0": (1, 0), "1v1": (1, 1), "2v2": (2, 2)}


def make_rollout(env, steps: int):
    step = jax.vmap(env.step)

    def rollout(state, key):
        def body(carry, _):
            s, k = carry
            k, k_act = jax.random.split(k)
            actions = jax.random.uniform(k_act, s.obs.shape[:2] + (env.action_size,), minval=-1.0, maxval=1.0)
            s = step(s, actions)
            return (s, k), jnp.mean(s.metrics["nonfinite"])
        (state, key), nonfinite = jax.lax.scan(body, (state, key), None, length=steps)
        return state, key, jnp.sum(nonfinite)

    return jax.jit(rollout, donate_argnums=0)


class MjxRollout:
    """One arena's compiled rollout over `batch` matches, ready to time call by call."""

    def __init__(self, scenario: str, batch: int, steps: int, env_options: dict):
        home, away = SCENARIOS[scenario]
        self.env = make(home, away, **env_options)
        self.scenario, self.batch, self.steps, self.env_options = scenario, batch, steps, env_options
        self.state = jax.jit(jax.vmap(self.env.reset))(jax.random.split(jax.random.PRNGKey(0), batch))
        self.key = jax.random.PRNGKey(1)
        rollout = make_rollout(self.env, steps)
        t0 = time.perf_counter()
        self.compiled = rollout.lower(self.state, self.key).compile()
        self.compile_s = time.perf_counter() - t0
        mem = self.compiled.memory_analysis()
        self.peak = None
        if mem is not None:
            self.peak = (mem.argument_size_in_bytes + mem.output_size_in_bytes + mem.temp_size_in_bytes
                         - mem.alias_size_in_bytes)
        self.times, self.nonfinite = [], 0.0
        self.call()  # warm-up
        self.times = []

    def call(self) -> None:
        t0 = time.perf_counter()
        self.state, self.key, bad = self.compiled(self.state, self.key)
        jax.block_until_ready(self.state)
        self.times.append(time.perf_counter() - t0)
        self.nonfinite += float(bad)

    def result(self) -> dict:
        dt = statistics.median(self.times)
        sps = self.batch * self.steps / dt
        return dict(scenario=self.scenario, batch=self.batch, steps=self.steps, compile_s=self.compile_s,
                    seconds=dt, match_sps=sps, agent_sps=sps * self.env.num_players,
                    mem_mb_per_1k=None if self.peak is None else self.peak / self.batch * 1000 / 2**20,
                    nonfinite_steps=self.nonfinite, **self.env_options)


def bench_mjx(scenario: str, batch: int, steps: int, repeats: int, env_options: dict,
              against: tuple[dict, ...] = ()) -> list[dict]:
    """The arena of env_options, then each of `against` (options over it), timed interleaved."""
    arenas = [MjxRollout(scenario, batch, steps, env_options)]
    arenas += [MjxRollout(scenario, batch, steps, env_options | a) for a in against]
    for _ in range(repeats):
        for a in arenas:
            a.call()
    rows = [a.result() for a in arenas]
    for r, a in zip(rows, ({},) + tuple(against)):
        r["against"] = ",".join(f"{k}={v}" for k, v in a.items())
        r["x_first"] = r["match_sps"] / rows[0]["match_sps"]
    return rows


def bench_dm_control(scenario: str, steps: int, control_timestep: float) -> dict | None:
    try:
        from dm_control import composer
        from dm_control.locomotion import soccer
    except ImportError:  # dm-control is a dev extra
        return None
    home, away = SCENARIOS[scenario]
    if away == 0:
        players = [soccer.Player(soccer.Team.HOME, soccer.BoxHead(name="home0", walker_id=0,
                                                                   marker_rgba=soccer.RGBA_BLUE))]
    else:
        players = soccer._make_players(home, soccer.WalkerType.BOXHEAD)  # noqa: SLF001
    task = soccer.Task(players=players, arena=soccer.RandomizedPitch(min_size=(32, 24), max_size=(48, 36)),
                       disable_walker_contacts=True, control_timestep=control_timestep)
    env = composer.Environment(task=task, time_limit=30.0, random_state=0)
    rng = np.random.default_rng(0)
    env.reset()
    specs = env.action_spec()
    t0 = time.perf_counter()
    for _ in range(steps):
        ts = env.step([rng.uniform(-1, 1, s.shape) for s in specs])
        if ts.last():
            env.reset()
    dt = time.perf_counter() - t0
    return dict(scenario=scenario, steps=steps, match_sps=steps / dt, agent_sps=steps / dt * len(players))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenarios", default="1v0,1v1,2v2")
    p.add_argument("--batch-sizes", type=positive_ints, default="1024,4096,16384,32768")
    p.add_argument("--steps", type=positive_int, default=100, help="control steps per timed rollout")
    p.add_argument("--repeats", type=positive_int, default=3)
    p.add_argument("--control-timestep", type=parse_number, default=0.05)
    p.add_argument("--physics-timestep", type=parse_number, default=EnvConfig.physics_timestep,
                   help="a number or a fraction: 0.005 (the default), 1/120")
    p.add_argument("--solver-iterations", type=int, default=EnvConfig.solver_iterations)
    p.add_argument("--ls-iterations", type=int, default=EnvConfig.ls_iterations)
    p.add_argument("--cone", default=EnvConfig.cone)
    p.add_argument("--set", action="append", default=[], metavar="OPTION=VALUE",
                   help="any other env option, e.g. --set implicit_damping=true (repeatable)")
    p.add_argument("--against", action="append", default=[], metavar="OPTION=VALUE[,OPTION=VALUE]",
                   help="another arena timed interleaved with the first (repeatable)")
    p.add_argument("--dm-control-steps", type=non_negative_int, default=200, help="0 skips dm_control")
    p.add_argument("--json", default=None, help="append one JSON line per measurement here")
    args = p.parse_args(argv)
    env_options = dict(control_timestep=args.control_timestep, physics_timestep=args.physics_timestep,
                       solver_iterations=args.solver_iterations, ls_iterations=args.ls_iterations,
                       cone=args.cone)
    scenarios = [s for s in args.scenarios.split(",") if s]
    for s in scenarios:
        if s not in SCENARIOS:
            return refuse(f"scenario {s!r} is not allowed: one of {sorted(SCENARIOS)}")
    try:
        env_options |= parse_env_options(args.set)
        against = [parse_env_options(spec.split(",")) for spec in args.against]
        for s in scenarios:  # every arena's settings checked before any is compiled
            for options in [env_options] + [env_options | a for a in against]:
                EnvConfig(**dict(zip(("home", "away"), SCENARIOS[s])), **options)
    except (ValueError, TypeError) as e:  # TypeError: home= or away= given as an option
        return refuse(e)
    batches = args.batch_sizes
    device = jax.devices()[0]
    print(f"# device: {device.device_kind} ({device.platform}), jax {jax.__version__}, host {platform.node()}")
    print(f"# options: {env_options}, steps/rollout {args.steps}")
    rows = []
    for s in scenarios:
        ref = bench_dm_control(s, args.dm_control_steps, args.control_timestep) if args.dm_control_steps else None
        if ref is not None:
            ref["engine"] = "dm_control (1 CPU core)"
            rows.append(ref)
            _emit(args.json, ref)
        for b in batches:
            for r in bench_mjx(s, b, args.steps, args.repeats, env_options, tuple(against)):
                r["engine"] = f"mjx ({device.platform})"
                r["ratio_vs_dm_control"] = None if ref is None else r["match_sps"] / ref["match_sps"]
                rows.append(r)
                _emit(args.json, r)
    print(f"\n{'scenario':>8} {'engine':>24} {'batch':>7} {'compile s':>9} {'match-steps/s':>14} "
          f"{'agent-steps/s':>14} {'MiB/1k':>8} {'x dm_control':>12} {'nonfinite':>9}"
          + (f" {'x first':>7}  against" if against else ""))
    for r in rows:
        print(f"{r['scenario']:>8} {r['engine']:>24} {r.get('batch', 1):>7} {r.get('compile_s', 0):>9.1f} "
              f"{r['match_sps']:>14,.0f} {r['agent_sps']:>14,.0f} "
              f"{_fmt(r.get('mem_mb_per_1k')):>8} {_fmt(r.get('ratio_vs_dm_control')):>12} "
              f"{_fmt(r.get('nonfinite_steps')):>9}"
              + (f" {r['x_first']:>7.2f}  {r['against'] or '(the first)'}" if against and "x_first" in r else ""))
    return 0


def parse_env_options(items) -> dict:
    """{option: value} of OPTION=VALUE items (EnvConfig fields; empty items skipped); a bad one
    raises ValueError naming it and what is allowed."""
    options = {}
    for item in items:
        if item:
            name, _, value = item.partition("=")
            options[name] = _parse_option(name, value)
    return options


def _parse_option(name: str, value: str):
    import dataclasses

    from mjx_soccer.config import cast_field
    from mjx_soccer.env import EnvConfig
    fields = {f.name for f in dataclasses.fields(EnvConfig)}
    if name not in fields:
        raise ValueError(f"env option {name!r} is not allowed: one of {sorted(fields)}")
    if name in ("home", "away"):
        raise ValueError(f"env option {name!r} is not allowed here: the team sizes come from the scenario")
    return cast_field(EnvConfig, name, value)


def _fmt(x):
    return "-" if x is None else f"{x:,.1f}"


def _emit(path, row):
    print(json.dumps(row), flush=True)
    if path:
        with open(path, "a") as f:
            f.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    sys.exit(main())
