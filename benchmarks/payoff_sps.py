"""Payoff evaluation speed: a population of agents plays every pairing in one compiled call.

    python benchmarks/payoff_sps.py --pool runs/x/snapshots --agents 16 --episodes 1000
    python benchmarks/payoff_sps.py --agents 4 --episodes 8 --slots 64        # random agents (CPU check)

Takes --agents agents spread evenly over the snapshots of --pool (every seed's agent of each
file; without a pool, random-weight 1v0 agents: they rarely score, so every match runs to the
time limit, the worst case), plays them in 1v1
(--format) for --episodes matches per pairing, unordered (each pair once) and, with --ordered,
every ordered pairing (agents x agents), and prints the wall-clock including compilation (the
issue's figure; with the first call's compilation split into tracing, lowering and XLA), the warm
wall-clock of a second call and match-steps/s.

Then the spread of the pairings' mean match lengths and what it costs: every pairing has its own
slots, so a call lasts at least as long as its slowest pairing needs (episodes x its mean length
/ its slots, in loop steps), while the same work spread evenly over all slots would need only the
mean pairing's. Their ratio ("imbalance") bounds what moving slots between pairings could save.
"""

from __future__ import annotations

import argparse
import glob
import os
import sys
import time

import jax
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from benchmarks.env_sps import parse_env_options  # noqa: E402
from benchmarks.timing import compile_clock, positive_int  # noqa: E402
from mjx_soccer.cli import refuse  # noqa: E402
from mjx_soccer.runtime import configure_cpu_threads  # noqa: E402

configure_cpu_threads()
import jax.numpy as jnp  # noqa: E402

from mjx_soccer.agents.networks import NetworkConfig, init_params  # noqa: E402
from mjx_soccer.agents.policy import features_of, load_agents  # noqa: E402
from mjx_soccer.env.config import EnvConfig  # noqa: E402
from mjx_soccer.evaluation.match import Matches  # noqa: E402
from mjx_soccer.evaluation.nash import nash_averaging  # noqa: E402
from mjx_soccer.evaluation.selection import MAX_PAIRINGS, payoff_matrix  # noqa: E402


def population(args):
    """(params [agents, ...], NetworkConfig, names, features): --agents spread over the pool's
    policy files, which must share one observation (EnvConfig.features, which the matches then
    use), or random agents of the default features."""
    if args.pool:
        files = sorted(glob.glob(os.path.join(args.pool, "*.msgpack")))
        if not files:
            raise ValueError(f"--pool {args.pool!r} holds no *.msgpack policy files")
        loaded = []  # (params [N, ...], net, meta, names) per file: N seeds x learners
        for f in files:
            try:
                loaded.append(load_agents(f))
            except Exception as e:  # msgpack's and flax's errors do not name the file
                raise ValueError(f"--pool file {f!r} is not a policy file: {str(e).splitlines()[0]}") from None
        every = [(j, i, f"{os.path.basename(f)}:{name}") for j, (f, (_, _, _, names)) in enumerate(zip(files, loaded))
                 for i, name in enumerate(names)]
        picks = [every[k] for k in np.linspace(0, len(every) - 1, args.agents).round().astype(int)]
        features = sorted({features_of(loaded[j][2]) for j, _, _ in picks})
        if len(features) > 1:
            raise ValueError(f"--pool {args.pool!r} mixes agents trained with features {features}: one at a time")
        params = jax.tree.map(lambda *xs: jnp.stack(xs),
                              *[jax.tree.map(lambda x, i=i: x[i], loaded[j][0]) for j, i, _ in picks])
        return params, loaded[0][1], [name for _, _, name in picks], features[0]
    net = NetworkConfig(n_opponents=0)
    params = jax.vmap(lambda k: init_params(net, k)[0])(jax.random.split(jax.random.PRNGKey(0), args.agents))
    return params, net, [f"random{i}" for i in range(args.agents)], EnvConfig.features


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--pool", default="", help="a folder of policy files (a run's snapshots/)")
    p.add_argument("--agents", type=positive_int, default=16)
    p.add_argument("--episodes", type=positive_int, default=1000)
    p.add_argument("--format", default="1v1", choices=["1v1", "2v2"])
    p.add_argument("--slots", type=positive_int, default=16384)
    p.add_argument("--ordered", action="store_true", help="also time every ordered pairing")
    p.add_argument("--set", action="append", default=[], metavar="OPTION=VALUE",
                   help="an arena option for the matches (e.g. physics_timestep=1/120)")
    args = p.parse_args(argv)
    try:
        env_options = parse_env_options(args.set)
        size = int(args.format[0])
        EnvConfig(home=size, away=size, **env_options)
    except ValueError as e:
        return refuse(e)
    dev = jax.devices()[0]
    print(f"# device: {dev.device_kind} ({dev.platform}), jax {jax.__version__}; arena options {env_options or 'default'}")
    try:
        params, net, names, features = population(args)
    except ValueError as e:
        return refuse(e)
    n = int(args.format[0])
    teams = [(i,) * n for i in range(len(names))]
    arena = {"features": features} | env_options  # the agents' observation unless --set names one
    print(f"# features {arena['features']}")
    matches = Matches(EnvConfig(home=n, away=n, **arena), net, net, slots=args.slots)
    print(f"\n{'pairings':>8} {'episodes':>8} {'first call s':>12} {'warm call s':>11} {'mean length':>11} "
          f"{'match-steps/s':>13} {'best Nash':>10}")
    for ordered in [False] + ([True] if args.ordered else []):
        times = []
        for call in range(2):
            t0 = time.perf_counter()
            with compile_clock() as split:
                payoff, pairings = payoff_matrix(matches, params, teams, jax.random.PRNGKey(call), args.episodes,
                                                 ordered=ordered)
            times.append(time.perf_counter() - t0)
            if call == 0:  # known before the warm call: a run cut short still reports it
                print(f"# first call ({'ordered' if ordered else 'unordered'}): {times[0]:.1f} s, of which "
                      f"compilation: trace {split['trace']:.1f} s, lower {split['lower']:.1f} s, "
                      f"XLA {split['xla']:.1f} s", flush=True)
        ratings, _ = nash_averaging(payoff)
        pairs = len(pairings["pairs"])
        mean_len = float(np.mean(pairings["episode_length"]))
        sps = pairs * args.episodes * mean_len / times[1]
        print(f"{pairs:>8} {args.episodes:>8} {times[0]:>12.1f} {times[1]:>11.1f} {mean_len:>11.1f} {sps:>13,.0f} "
              f"{names[int(np.argmax(ratings))]:>10}", flush=True)
        lengths = np.asarray(pairings["episode_length"])
        k = matches.slots_per_pairing(min(pairs, MAX_PAIRINGS), args.episodes)  # as payoff_matrix's calls
        slowest, even = args.episodes * lengths.max() / k, args.episodes * lengths.mean() / k
        print(f"# pairings' mean match length: min {lengths.min():.1f}, median {np.median(lengths):.1f}, max "
              f"{lengths.max():.1f} steps; {k} slots per pairing; loop steps >= {slowest:,.0f} (slowest pairing) "
              f"against {even:,.0f} spread evenly: imbalance {slowest / even:.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
