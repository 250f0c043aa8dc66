"""Agent selection as the paper's Sec. III-H and IV-D: which agent of a stage becomes the next
stage's frozen opponent, and which 2v2 team a curriculum ends with.

1. The pool: every snapshot of the last 20 % of training, all seeds (run_dir/snapshots). Its
   units are agents in a 1v0 or 1v1 run, and in a 2v2 run teams: the two learners of one seed
   at one snapshot, who trained together.
2. Each unit plays its training task (1v0; or 1v1 or 2v2 against the run's frozen opponents)
   for task_episodes matches: success rate, mean episode length, mean vel-to-ball.
3. Filter by success: 100 % for a 1v0 pool; the top 5 % for a 1v1 pool (the paper: >= 82.5 %)
   and for a 2v2 pool. If no 1v0 agent reaches 100 %, the agents at the pool's best success
   rate go on (reported).
4. Per seed ("per trial"), the Pareto front of (shorter episodes, higher vel-to-ball).
5. Candidates in the next stage's format: the front's 1v0 agents themselves (1v1), every
   two-player team of the front's 1v1 agents, a player paired with itself included (2v2: 11
   agents, 66 teams), or the front's 2v2 teams as they trained (2v2).
6. The candidates play each other (every unordered pair, payoff_episodes matches), giving the
   antisymmetric payoff matrix of expected goal difference; Nash averaging rates them and the
   highest rating is selected.
7. With `holdout` (not the paper's: a report, which changes no pick), the selected units play
   their training task again on fresh kick-offs: the pool's figure of a unit that passed a top-5 %
   filter is the best of many noisy ones and reads high (2026-12-24: 79.9 % in the pool, 75.5 %
   in 2,000 fresh matches).

The paper selects after stages 1 and 2 only; the 2v2 selection applies its stage-2 rule to the
third stage's teams, so that a curriculum ends with one team to ship, evaluate and render.

`select(run_dir)` writes run_dir/selection.json (every number above) and run_dir/selected.msgpack
(the selected agent, or team of two, as a policy file any stage's `opponent=` reads). A 1v1 agent
selected in a team with itself is written once: a one-agent file plays both 2v2 positions.
"""

from __future__ import annotations

import dataclasses
import glob
import itertools
import math
import os
import time

import jax
import jax.numpy as jnp
import numpy as np

from mjx_soccer.agents.policy import SELECTED_FILE, load_agents, save_agents
from mjx_soccer.config import require_positive, require_seed
from mjx_soccer.evaluation.match import Matches, success_se
from mjx_soccer.evaluation.nash import nash_averaging

SELECTION_FILE = "selection.json"
TASK_STATS = {"success_rate": "success/home", "episode_length": "episode_length", "vel_to_ball": "vel_to_ball/home"}
"""The task results a unit is filtered and shortlisted by: report name -> Matches result name."""
NEXT_FORMAT = {"1v0": (1, 1), "1v1": (2, 2), "2v2": (2, 2)}  # the format a stage's units are compared in


@dataclasses.dataclass(frozen=True, kw_only=True)
class SelectionConfig:
    task_episodes: int = 1000
    """Matches per pool agent on its training task."""
    payoff_episodes: int = 1000
    """Matches per pairing of candidates."""
    max_finalists: int = 16
    """Pareto agents kept (highest success, then shortest episodes) before forming candidates."""
    top_fraction: float = 0.05
    """A 1v1 or 2v2 pool keeps its top fraction by success rate (the paper's top 5 %)."""
    slots: int = 16384
    """Parallel match slots per compiled evaluation call."""
    holdout: bool = True
    """After the pick, its units play the training task again on fresh kick-offs, as many matches
    as the pool's call (pool size x task_episodes, shared among them; the same compiled call), and
    the report holds that unbiased success rate beside the pool's."""
    seed: int = 0

    def __post_init__(self):
        require_positive(self, ("task_episodes", "payoff_episodes", "max_finalists", "slots"))
        require_seed(self)
        if not 0 < self.top_fraction <= 1:
            raise ValueError(f"top_fraction={self.top_fraction!r} is not allowed: in (0, 1]")


# Pure steps (numpy), tested on synthetic populations.
def success_threshold(stage: str, success: np.ndarray, top_fraction: float) -> tuple[float, str]:
    """(threshold, rule): pool agents with success >= threshold pass the filter."""
    best = float(np.max(success))
    if stage == "1v0":
        if best >= 1.0:
            return 1.0, "100 % success"
        return best, f"no agent reached 100 % success: the best rate {best:.3f} is kept"
    keep = max(1, math.ceil(top_fraction * len(success) - 1e-9))  # the best ceil(f n), ties included
    q = float(np.sort(success)[::-1][keep - 1])
    return q, f"top {100 * top_fraction:g} % success (>= {q:.3f})"


def pareto_front(length: np.ndarray, vel_to_ball: np.ndarray) -> np.ndarray:
    """bool[n]: not dominated, where i dominates j if its episodes are no longer, its vel-to-ball
    no lower, and one of the two strictly better."""
    n = len(length)
    front = np.ones(n, bool)
    for j in range(n):
        no_worse = (length <= length[j]) & (vel_to_ball >= vel_to_ball[j])
        better = (length < length[j]) | (vel_to_ball > vel_to_ball[j])
        front[j] = not np.any(no_worse & better)
    return front


def shortlist(stage: str, success, length, vel_to_ball, seeds, cfg: SelectionConfig) -> dict:
    """The filter and per-seed Pareto steps: indices into the pool, with the rule applied."""
    success, length, vel_to_ball, seeds = map(np.asarray, (success, length, vel_to_ball, seeds))
    threshold, rule = success_threshold(stage, success, cfg.top_fraction)
    passed = success >= threshold - 1e-9
    front = np.zeros(len(success), bool)
    for s in np.unique(seeds[passed]):
        idx = np.flatnonzero(passed & (seeds == s))
        front[idx] = pareto_front(length[idx], vel_to_ball[idx])
    finalists = sorted(np.flatnonzero(front), key=lambda i: (-success[i], length[i], i))[:cfg.max_finalists]
    return {"threshold": threshold, "rule": rule, "passed": np.flatnonzero(passed).tolist(),
            "pareto": np.flatnonzero(front).tolist(), "finalists": sorted(int(i) for i in finalists)}


def candidates(stage: str, finalists: list[int]) -> list[tuple[int, ...]]:
    """The competitors, as tuples of pool units: each finalist alone (1v0 agents, 2v2 teams) or
    every pair of 1v1 finalists with replacement (a team of two 1v1 agents)."""
    if stage == "1v1":
        return list(itertools.combinations_with_replacement(finalists, 2))
    return [(i,) for i in finalists]


TIE = 1e-6
"""Ratings within TIE x the payoff's scale (at least 1) of the highest count as tied: the support
of the equilibrium is rated 0 only up to the solver's residuals, up to about 1e-8 on random 8 x 8
games, far below what 1,000 episodes a pairing resolve."""


def pick(payoff: np.ndarray) -> dict:
    """Nash averaging of the candidates' payoff: the highest rating wins (ties: more mass, lower index)."""
    ratings, mixture = nash_averaging(payoff)
    tied = ratings >= ratings.max() - TIE * max(1.0, float(np.max(np.abs(payoff))))
    best = max(np.flatnonzero(tied).tolist(), key=lambda i: (float(mixture[i]), -i))
    return {"index": best, "ratings": ratings.tolist(), "mixture": mixture.tolist()}


def holdout_rows(units: list[int], rows: int) -> list[int]:
    """The pool call's rows filled with the selected distinct units in turn, so that the task's
    compiled call runs again with the same shapes; every row plays its own kick-offs."""
    distinct = list(dict.fromkeys(units))
    return [distinct[i % len(distinct)] for i in range(rows)]


def pool_rows(rows: list[int], results: dict) -> dict[int, dict]:
    """Per distinct unit of rows, its rows' task results combined, each row's means weighted by
    its matches: {unit: {success_rate, episode_length, vel_to_ball, episodes}}."""
    rows = np.asarray(rows)
    n = np.asarray(results["episodes"], np.float64)
    out = {}
    for u in dict.fromkeys(rows.tolist()):
        w = n * (rows == u)
        total = float(np.sum(w))
        out[u] = {"episodes": total, **{name: float(np.sum(w * np.asarray(results[key])) / max(total, 1.0))
                                        for name, key in TASK_STATS.items()}}
    return out


# Device steps.
def gather(params, index) -> object:
    """Stacked parameters [N, ...] -> [len(index), ...] (index: a list, or nested lists for teams)."""
    idx = jnp.asarray(np.asarray(index, np.int32))
    return jax.tree.map(lambda x: x[idx], params)


MAX_PAIRINGS = 1024
"""Pairings per compiled call of payoff_matrix by default."""


def payoff_matrix(matches, params, teams: list[tuple[int, ...]], key, episodes: int,
                  ordered: bool = False, max_pairings: int = MAX_PAIRINGS,
                  features: list[str] | None = None) -> tuple[np.ndarray, dict]:
    """Antisymmetric payoff [C, C] of expected goal difference between teams (tuples of agent
    indices into params [N, ...]), and the per-pairing results.

    Unordered (default): team i plays j as home for i < j; A[j, i] = -A[i, j] (the arena and its
    kick-offs are symmetric). Ordered: every (i, j), i = j included, and A = (R - R^T) / 2.
    Pairings go through the compiled call max_pairings at a time (the last batch padded).

    matches: a Matches; or, with `features` (each team's EnvConfig.features), a function
    (home features, away features) -> Matches whose away team acts on its own observation
    (EnvConfig.away_features). Then each combination's pairings go through its own Matches, and
    an unordered pair of teams of other features is played with the team of features[0]'s
    features at home (so two observations need three arenas). One observation plays as a plain
    Matches would, with the same keys."""
    c = len(teams)
    pairs = [(i, j) for i in range(c) for j in range(c)] if ordered else list(itertools.combinations(range(c), 2))
    if features is None:
        arena, key_of = (lambda _: matches), (lambda pair: None)
    else:
        arena, key_of = (lambda k: matches(*k)), (lambda pair: (features[pair[0]], features[pair[1]]))
        if not ordered:  # the first features at home, whichever team comes first
            pairs = [(j, i) if features[i] != features[0] and features[j] == features[0] else (i, j)
                     for i, j in pairs]
    groups: dict = {}
    for n, pair in enumerate(pairs):
        groups.setdefault(key_of(pair), []).append(n)
    per_pair: list = [None] * len(pairs)
    for k, members in groups.items():
        m = arena(k)
        per_call = min(max_pairings, len(members))
        for start in range(0, len(members), per_call):
            chunk = members[start:start + per_call]
            padded = chunk + [chunk[-1]] * (per_call - len(chunk))
            home = gather(params, [teams[pairs[n][0]] for n in padded])
            away = gather(params, [teams[pairs[n][1]] for n in padded])
            r = jax.device_get(m(home, away, jax.random.fold_in(key, chunk[0]), episodes))
            for row, n in enumerate(chunk):
                per_pair[n] = {name: np.asarray(v)[row] for name, v in r.items()}
    results = {name: np.stack([p[name] for p in per_pair]) for name in per_pair[0]} if pairs else {}
    raw = np.zeros((c, c))
    for n, (i, j) in enumerate(pairs):
        raw[i, j] = results["goal_diff"][n]
    payoff = (raw - raw.T) / 2.0 if ordered else raw - raw.T
    return payoff, {"pairs": pairs, **{k: v.tolist() for k, v in results.items()}}


@dataclasses.dataclass(frozen=True)
class Pool:
    """A run's snapshots as selection units: units[u] holds the agent indices (into the stacked
    parameters) of unit u, one agent (1v0, 1v1) or a seed's two learners (2v2)."""
    names: list[str]  # per unit: seed{s}@{env_steps}
    seeds: np.ndarray  # per unit
    env_steps: np.ndarray  # per unit
    units: list[tuple[int, ...]]
    agents: list[str]  # per agent: the unit's name, then /learner{l} in a 2v2 pool


def load_pool(run_dir: str):
    """(params [agents, ...], NetworkConfig, Pool) of every snapshot in run_dir."""
    files = sorted(glob.glob(os.path.join(run_dir, "snapshots", "*.msgpack")))
    if not files:
        raise FileNotFoundError(f"run_dir={run_dir!r} has no snapshots/*.msgpack: train it to the end first")
    parts, names, seeds, steps, units, agents, net = [], [], [], [], [], [], None
    for f in files:
        params, net, meta, agent_names = load_agents(f)
        if not all(isinstance(meta.get(k), int) for k in ("num_learners", "env_steps")):
            raise ValueError(f"{f!r} is not a training snapshot: its meta has no num_learners and env_steps")
        learners, at = meta["num_learners"], meta["env_steps"]
        parts.append(params)
        for u in range(len(agent_names) // learners):
            seed = int(agent_names[u * learners].split("/")[0].removeprefix("seed"))
            names.append(f"seed{seed}@{at}")
            seeds.append(seed)
            steps.append(at)
            first = len(agents) + u * learners
            units.append(tuple(range(first, first + learners)))
        agents += [f"{n.split('/')[0]}@{at}" + (f"/{n.split('/')[1]}" if learners > 1 else "") for n in agent_names]
    params = jax.tree.map(lambda *xs: jnp.concatenate(xs), *parts)
    return params, net, Pool(names, np.asarray(seeds), np.asarray(steps), units, agents)


def select(run_dir: str, cfg: SelectionConfig = SelectionConfig(), log=print) -> dict:
    """Runs the whole selection for a 1v0, 1v1 or 2v2 run directory and writes its report and pick."""
    from mjx_soccer.config import read_run_config

    t0 = time.time()
    train_cfg = read_run_config(run_dir)
    stage = train_cfg.stage
    if stage not in NEXT_FORMAT:
        raise ValueError(f"stage={stage!r} runs are not selected from: selection takes 1v0, 1v1 and 2v2 runs")
    params, net, pool = load_pool(run_dir)
    names, seeds = pool.names, pool.seeds
    key = jax.random.PRNGKey(cfg.seed)
    env_cfg = train_cfg.eval_env_config()

    # 2. The training task.
    from mjx_soccer.train import load_opponents
    opponent, opponent_net, opponent_names, opponent_features = load_opponents(train_cfg)
    n = len(names)
    log(f"[select {stage}] {n} pool {'teams' if stage == '2v2' else 'agents'} x {cfg.task_episodes} task matches")
    task = Matches(train_cfg.eval_env_config(away_features=opponent_features), net, opponent_net,
                   slots=cfg.slots)  # the opponent acts on the observation it was trained with
    home = gather(params, pool.units)
    away = None if opponent is None else jax.tree.map(lambda x: jnp.broadcast_to(x, (n,) + x.shape), opponent)
    r = jax.device_get(task(home, away, jax.random.fold_in(key, 0), cfg.task_episodes))
    success, length, vtb = (np.asarray(r[k]) for k in TASK_STATS.values())

    # 3-5. Filter, Pareto front per seed, candidates.
    short = shortlist(stage, success, length, vtb, seeds, cfg)
    competitors = candidates(stage, short["finalists"])
    teams = [sum((pool.units[u] for u in c), ()) for c in competitors]  # agent indices
    log(f"[select {stage}] {len(short['passed'])} pass ({short['rule']}), {len(short['pareto'])} on the Pareto "
        f"fronts, {len(short['finalists'])} finalists -> {len(teams)} candidates")

    # 6. Payoff in the next stage's format, Nash averaging.
    home_n, away_n = NEXT_FORMAT[stage]
    match_cfg = dataclasses.replace(env_cfg, home=home_n, away=away_n)
    payoff, pairings = payoff_matrix(Matches(match_cfg, net, net, slots=cfg.slots), params, teams,
                                     jax.random.fold_in(key, 1), cfg.payoff_episodes)
    chosen = pick(payoff)
    team = tuple(dict.fromkeys(teams[chosen["index"]]))  # a 1v1 agent paired with itself: written once
    team_names = [pool.agents[i] for i in team]
    picked = [names[u] for u in competitors[chosen["index"]]]  # the selected units
    holdout = None
    if cfg.holdout:  # 7. the selected units on fresh kick-offs, through the pool's compiled call
        rows = holdout_rows(list(competitors[chosen["index"]]), n)
        fresh = jax.device_get(task(gather(params, [pool.units[u] for u in rows]), away,
                                    jax.random.fold_in(key, 2), cfg.task_episodes))
        holdout = [{"name": names[u], **v, "success_se": success_se(v["success_rate"], v["episodes"]),
                    "pool_success_rate": float(success[u])} for u, v in pool_rows(rows, fresh).items()]
        for h in holdout:
            log(f"[select {stage}] {h['name']}: success {h['success_rate']:.3f} ± {h['success_se']:.3f} in "
                f"{h['episodes']:,.0f} fresh task matches (in the pool: {h['pool_success_rate']:.3f})")

    save_agents(os.path.join(run_dir, SELECTED_FILE), gather(params, list(team)), net, team_names,
                {"stage": stage, "selected_from": os.path.abspath(run_dir),
                 # the selection's matches' arena, and the one the agents trained in
                 "control_timestep": env_cfg.control_timestep, "physics_timestep": env_cfg.physics_timestep,
                 "trained_control_timestep": train_cfg.control_timestep,
                 "trained_physics_timestep": train_cfg.physics_timestep, "features": env_cfg.features})
    report = {
        "stage": stage, "format": f"{home_n}v{away_n}", "run_dir": os.path.abspath(run_dir),
        "opponent": train_cfg.opponent, "opponent_names": opponent_names,
        "opponent_features": task.env.cfg.away_features, "config": dataclasses.asdict(cfg),
        "pool": [{"name": names[i], "seed": int(seeds[i]), "env_steps": int(pool.env_steps[i]),
                  "success_rate": float(success[i]), "episode_length": float(length[i]),
                  "vel_to_ball": float(vtb[i])} for i in range(n)],
        "filter": {"rule": short["rule"], "threshold": short["threshold"],
                   "passed": [names[i] for i in short["passed"]]},
        "pareto": [names[i] for i in short["pareto"]],
        "finalists": [names[i] for i in short["finalists"]],
        "candidates": ["+".join(names[u] for u in c) for c in competitors],
        "payoff": payoff.tolist(), "ratings": chosen["ratings"], "mixture": chosen["mixture"],
        "pairings": pairings,
        "selected": {"name": "+".join(picked), "members": team_names, "units": picked,
                     "rating": chosen["ratings"][chosen["index"]],
                     "file": SELECTED_FILE, **({"holdout": holdout} if holdout else {})},
        "wall_s": round(time.time() - t0, 1),
    }
    from mjx_soccer.checkpoint import write_json
    write_json(os.path.join(run_dir, SELECTION_FILE), _finite(report))
    log(f"[select {stage}] selected {report['selected']['name']} (Nash rating {report['selected']['rating']:.3f}) "
        f"in {report['wall_s']:.0f} s -> {os.path.join(run_dir, SELECTED_FILE)}")
    return report


def _finite(x):
    """JSON-safe: non-finite floats become None."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
