"""python -m mjx_soccer.evaluate SOURCE [SOURCE ...] [format=1v1] [episodes=1000] [opponent=SPEC] [out=DIR] [key=value ...]

Plays every pair of competitors drawn from the given agents in one compiled call per batch of
pairings, and writes to `out`:

    payoff.json   names, the payoff matrix (expected goal difference, row against column) and
                  its standard errors (payoff_se), Nash ratings and mixture, per-competitor
                  metrics, every pairing's results
    payoff.csv    the payoff matrix with row and column names
    agents.csv    per competitor: its observation (features), Nash rating and mass, success
                  rate, goal difference, episode length, vel-to-ball, teammate-spread-out, pass,
                  interception, pass-10m and interception-10m (means over its matches)

A SOURCE is a run directory (its selected agent or team), a policy file (a run's
final_policy.msgpack or a snapshot: every seed), or FILE@I (agent I of a file). All agents must
share one network architecture. format=1v1: each agent is a competitor. format=2v2: teams=given
makes each source a team (a single agent plays both positions); teams=all forms every two-player
team of all agents, a player paired with itself included. Agents trained with either observation
(`features`: v1 or authors) may meet: each team acts on its own (a match of two is played with
the first source's features at home and the other team's as EnvConfig.away_features); a 2v2
team's two agents must share one.

With opponent=SPEC (a run directory, policy file, shipped:STAGE or FILE@I, as train's), no payoff:
every competitor plays `episodes` matches at home against that frozen opponent, a stage's task
(1v1 against a 1v0 or 1v1 agent; 2v2 against a 1v1 agent in both positions or a team of two),
which may have another architecture and acts on its own observation, and `out` gets

    task.json     the opponent, each competitor's results (success rate with its standard error
                  sqrt(p (1 - p) / episodes), goals, episode length and the behaviour metrics,
                  home and away) and the arenas played
    task.csv      per competitor: its features and its team's results, then the opponent's
"""

from __future__ import annotations

import csv
import dataclasses
import io
import os
import sys
import time

from mjx_soccer.cli import command, options, split
from mjx_soccer.config import ConfigError, require_folder, require_positive, require_seed


@dataclasses.dataclass(frozen=True, kw_only=True)
class EvaluateConfig:
    format: str = "1v1"
    """1v1 or 2v2."""
    episodes: int = 1000
    """Matches per pairing."""
    teams: str = "given"
    """2v2 only: given (each source is a team) or all (every two-player team of all agents)."""
    ordered: bool = False
    """Play every ordered pairing (each side as home, self-play included) instead of each unordered pair once."""
    out: str = "eval"
    seed: int = 0
    slots: int = 16384
    """Parallel match slots per compiled call."""
    control_timestep: float = 0.05
    physics_timestep: float = 0.005
    """MuJoCo step of the matches (dm_control's 0.005 s). 1/120 (`physics_timestep=1/120`) also
    passes the parity tests; a 16-agent payoff in it took 53.9 s with compilation on an H200
    (benchmarks/RESULTS.md, 2026-12-21)."""
    time_limit: float | None = None
    """Seconds per match (None: 30 s in 1v1, 45 s in 2v2)."""
    opponent: str = ""
    """A frozen opponent for every competitor instead of a payoff between them (see above; '' for
    the payoff)."""

    def __post_init__(self):
        if self.format not in ("1v1", "2v2"):
            raise ConfigError(f"format={self.format!r} is not allowed: 1v1 or 2v2")
        if self.teams not in ("given", "all"):
            raise ConfigError(f"teams={self.teams!r} is not allowed: given or all")
        require_positive(self, ("episodes", "slots"))
        require_seed(self)
        require_folder(self)
        try:  # the arena's steps and time limit, before any source loads
            self.env_config(features="v1")
        except ValueError as e:
            raise ConfigError(str(e)) from None

    def env_config(self, features: str, away_features: str | None = None):
        """The arena of this evaluation's matches, for home agents trained with `features` and
        away agents with away_features (None: the same)."""
        from mjx_soccer.env.config import EnvConfig
        size = int(self.format[0])
        return EnvConfig(home=size, away=size, control_timestep=self.control_timestep,
                         physics_timestep=self.physics_timestep, time_limit=self.time_limit, features=features,
                         away_features=away_features)


def distinct_agents(params, names: list[str]) -> list[int]:
    """Indices of the first copy of each agent of one policy file: a later agent of the same name
    and the same parameters is a copy (a 1v1 selection written before 2026-12-22's thirty-sixth
    session holds an agent paired with itself twice; a file anyone assembles may too), kept out so
    that it is not rated as a competitor of its own."""
    import jax
    import numpy as np

    leaves = [np.asarray(x) for x in jax.tree.leaves(params)]
    keep = []
    for i, name in enumerate(names):
        if not any(names[j] == name and all(np.array_equal(x[i], x[j]) for x in leaves) for j in keep):
            keep.append(i)
    return keep


def agent_labels(sources: list[str], agents: list[list[tuple[int, str]]]) -> list[str]:
    """One distinct name per agent, in order. agents: per source, its (index in the source's
    file, agent name) pairs. A source is named by its last path part as given (a run directory,
    a file, FILE@I), by the whole spec where another source shares that part; a source of several
    agents names each `SOURCE:AGENT`, or `SOURCE@I:AGENT` (I: the agent's index in the file) where
    the file holds two different agents of one name; a name given again gets #2, #3, ..."""
    def last(spec):
        path, at, pick = spec.partition("@")
        return (os.path.basename(os.path.normpath(path)) or path) + at + pick

    short = [last(s) for s in sources]
    labels = [os.path.normpath(s) if any(short[j] == short[k] and sources[j] != s for j in range(len(sources)))
              else short[k] for k, s in enumerate(sources)]
    names = []
    for label, members in zip(labels, agents):
        repeated = {a for _, a in members if sum(a == b for _, b in members) > 1}
        names += [label if len(members) == 1 else f"{label}@{i}:{a}" if a in repeated else f"{label}:{a}"
                  for i, a in members]
    taken: set[str] = set()
    for k, name in enumerate(names):
        n = 1
        while names[k] in taken:
            n += 1
            names[k] = f"{name}#{n}"
        taken.add(names[k])
    return names


def population(sources: list[str], cfg: EvaluateConfig):
    """(params [N, ...], NetworkConfig, agent names, teams as tuples of agent indices, team names,
    each team's features). A source's copies of one agent count once (distinct_agents); a 2v2
    team given as one agent plays it in both positions."""
    import jax
    import jax.numpy as jnp

    from mjx_soccer.agents.policy import features_of, load_spec

    parts, members, groups, net, agent_features, count = [], [], [], None, [], 0
    for spec in sources:
        try:
            params, n, meta, agent_names = load_spec(spec)
        except (OSError, ValueError, KeyError) as e:
            raise ConfigError(f"source {str(e).splitlines()[0]}") from None
        keep = distinct_agents(params, agent_names)
        if len(keep) < len(agent_names):
            params = jax.tree.map(lambda x: x[jnp.asarray(keep)], params)
        members.append([(i, agent_names[i]) for i in keep])
        if net is not None and n != net:
            raise ConfigError(f"source {spec!r} is not allowed: its network ({n}) differs from the first source's "
                              f"({net}); evaluate one architecture at a time")
        net = n
        groups.append(list(range(count, count + len(keep))))
        count += len(keep)
        agent_features += [features_of(meta)] * len(keep)
        parts.append(params)
    params = jax.tree.map(lambda *xs: jnp.concatenate(xs), *parts)
    names = agent_labels(sources, members)
    if cfg.format == "1v1":
        teams = [(i,) for i in range(len(names))]
    elif cfg.teams == "all":
        import itertools
        teams = list(itertools.combinations_with_replacement(range(len(names)), 2))
    else:
        teams = []
        for spec, g in zip(sources, groups):
            if len(g) > 2:
                raise ConfigError(f"source {spec!r} is not allowed as a 2v2 team: it holds {len(g)} agents "
                                  f"(pick two files, use @INDEX, or teams=all)")
            teams.append((g[0], g[-1]))
    team_names = ["+".join(names[i] for i in t) if len(set(t)) > 1 or len(t) == 1 else f"{names[t[0]]}x2"
                  for t in teams]
    team_features = []
    for t, name in zip(teams, team_names):
        kinds = sorted({agent_features[i] for i in t})
        if len(kinds) > 1:
            how = "teams=all pairs agents of both" if cfg.teams == "all" else "its agents were trained with"
            raise ConfigError(f"team {name!r} is not allowed: {how} observations ({', '.join(kinds)}); a 2v2 "
                              f"team's agents must share one" + (" (teams=given)" if cfg.teams == "all" else ""))
        team_features.append(kinds[0])
    return params, net, names, teams, team_names, team_features


def competitor_metrics(teams, pairings: dict) -> list[dict]:
    """Per competitor: the mean of its side's results over the pairings it played."""
    from mjx_soccer.env.soccer import TEAMS

    sides = [k.split("/")[0] for k in pairings if k.endswith("/home")]
    sums = [dict.fromkeys(["goal_diff", "episode_length", *sides], 0.0) for _ in teams]
    counts = [0] * len(teams)
    for n, (i, j) in enumerate(pairings["pairs"]):
        for c, side, sign in ((i, TEAMS[0], 1.0), (j, TEAMS[1], -1.0)):
            if i == j and side == TEAMS[1]:
                continue  # a competitor against itself counts once
            sums[c]["goal_diff"] += sign * pairings["goal_diff"][n]
            sums[c]["episode_length"] += pairings["episode_length"][n]
            for s in sides:
                sums[c][s] += pairings[f"{s}/{side}"][n]
            counts[c] += 1
    return [{k: v / counts[c] for k, v in sums[c].items()} if counts[c] else {} for c in range(len(teams))]


def require_home_net(net, size: int) -> None:
    """ConfigError unless a home player of `net` can read a match of `size` against `size`."""
    from mjx_soccer.agents.policy import view_indices
    try:
        view_indices(net, 0, size, size - 1)  # a home player's opponents and teammates
    except ValueError as e:
        raise ConfigError(str(e)) from None


def write_rows(path: str, first: list[str], rows: list[dict], rest=sorted) -> None:
    """rows as a CSV file written atomically: the columns `first`, then rest(the others)."""
    from mjx_soccer.checkpoint import write_atomic

    buf = io.StringIO()
    w = csv.DictWriter(buf, first + rest({k for r in rows for k in r} - set(first)))
    w.writeheader()
    w.writerows(rows)
    write_atomic(path, buf.getvalue().encode())


def task(sources: list[str], cfg: EvaluateConfig, log=print) -> dict:
    """Every competitor against cfg.opponent (evaluate's opponent= mode): task.json and task.csv."""
    import jax
    import jax.numpy as jnp
    import numpy as np

    from mjx_soccer.agents.policy import load_playing_team
    from mjx_soccer.checkpoint import write_json
    from mjx_soccer.env.soccer import TEAMS
    from mjx_soccer.evaluation.match import Matches, success_se
    from mjx_soccer.evaluation.selection import gather

    t0 = time.time()
    params, net, names, teams, team_names, features = population(sources, cfg)
    size = int(cfg.format[0])
    require_home_net(net, size)
    try:
        opponent = load_playing_team(cfg.opponent, size, size)
    except (OSError, ValueError, KeyError) as e:
        raise ConfigError(f"opponent={str(e).splitlines()[0]}") from None
    log(f"[evaluate] {len(team_names)} competitor{'s' * (len(team_names) > 1)} in {cfg.format}, {cfg.episodes} "
        f"matches each against {cfg.opponent} ({', '.join(opponent.names)}; features={opponent.features})")
    key, results, arenas = jax.random.PRNGKey(cfg.seed), [None] * len(teams), []
    for f in sorted(set(features)):  # one arena per competitors' observation, the opponent on its own
        group = [c for c in range(len(teams)) if features[c] == f]
        matches = Matches(cfg.env_config(f, opponent.features), net, opponent.net, slots=cfg.slots)
        arenas.append({"features": f, "away_features": matches.env.cfg.other_away_features})
        home = gather(params, [teams[c] for c in group])  # [P, size, ...]
        away = jax.tree.map(lambda x: jnp.broadcast_to(x, (len(group),) + x.shape), opponent.params)
        r = jax.device_get(matches(home, away, key, cfg.episodes))
        for k, c in enumerate(group):
            results[c] = {name: float(np.asarray(v)[k]) for name, v in r.items()}
    rows = [{"name": team_names[c], "features": features[c], **results[c],
             **{f"success_se/{t}": success_se(results[c][f"success/{t}"], results[c]["episodes"]) for t in TEAMS}}
            for c in range(len(teams))]
    report = {"format": cfg.format, "config": dataclasses.asdict(cfg), "sources": sources, "agents": names,
              "competitors": team_names, "features": features,
              "opponent": {"spec": cfg.opponent, "names": list(opponent.names), "features": opponent.features},
              "arenas": arenas, "results": rows, "wall_s": round(time.time() - t0, 2)}
    os.makedirs(cfg.out, exist_ok=True)
    write_json(os.path.join(cfg.out, "task.json"), report)
    write_rows(os.path.join(cfg.out, "task.csv"),
               ["name", "features", "episodes", f"success/{TEAMS[0]}", f"success/{TEAMS[1]}", "goal_diff",
                "episode_length"], rows, rest=lambda ks: sorted(ks, key=lambda k: (not k.endswith(TEAMS[0]), k)))
    for row in rows:
        log(f"[evaluate] {row['name']}: success {row[f'success/{TEAMS[0]}']:.3f} ± {row[f'success_se/{TEAMS[0]}']:.3f} "
            f"(the opponent {row[f'success/{TEAMS[1]}']:.3f}), goal difference {row['goal_diff']:+.3f} a match")
    log(f"[evaluate] {report['wall_s']:.1f} s -> {cfg.out}/task.json, task.csv")
    return report


def evaluate(sources: list[str], cfg: EvaluateConfig, log=print) -> dict:
    import jax

    from mjx_soccer.checkpoint import write_atomic, write_json
    from mjx_soccer.evaluation.match import Matches, payoff_se
    from mjx_soccer.evaluation.nash import nash_averaging
    from mjx_soccer.evaluation.selection import payoff_matrix

    t0 = time.time()
    params, net, names, teams, team_names, features = population(sources, cfg)
    try:
        env_cfg = cfg.env_config(features[0])
    except ValueError as e:
        raise ConfigError(str(e)) from None
    require_home_net(net, env_cfg.home)
    arenas = {}  # (home features, away features) -> Matches, built for the pairings that need them

    def matches(home_features: str, away_features: str):
        if (home_features, away_features) not in arenas:
            arenas[home_features, away_features] = Matches(cfg.env_config(home_features, away_features), net, net,
                                                           slots=cfg.slots)
        return arenas[home_features, away_features]
    if len(team_names) < 2:
        raise ConfigError(f"sources {sources!r} give {len(team_names)} competitor ({team_names[0]}): a payoff "
                          f"needs at least two (more sources, or teams=all in 2v2)")
    log(f"[evaluate] {len(team_names)} competitors in {cfg.format}, {cfg.episodes} matches per pairing")
    payoff, pairings = payoff_matrix(matches, params, teams, jax.random.PRNGKey(cfg.seed), cfg.episodes,
                                     ordered=cfg.ordered, features=features)
    ratings, mixture = nash_averaging(payoff)
    metrics = competitor_metrics(teams, pairings) if pairings["pairs"] else [{} for _ in teams]
    rows = [{"name": team_names[c], "features": features[c], "nash_rating": float(ratings[c]),
             "nash_mass": float(mixture[c]), **metrics[c]} for c in range(len(teams))]
    report = {"format": cfg.format, "config": dataclasses.asdict(cfg), "arena": dataclasses.asdict(env_cfg),
              "arenas": [{"features": m.env.cfg.features, "away_features": m.env.cfg.other_away_features}
                         for m in arenas.values()],  # each combination played; away_features None: the same
              "sources": sources, "agents": names, "competitors": team_names, "features": features,
              "payoff": payoff.tolist(), "payoff_se": payoff_se(len(teams), pairings, cfg.ordered),
              "ratings": ratings.tolist(),
              "mixture": mixture.tolist(), "metrics": rows, "pairings": pairings,
              "wall_s": round(time.time() - t0, 2)}
    os.makedirs(cfg.out, exist_ok=True)
    write_json(os.path.join(cfg.out, "payoff.json"), report)
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow([""] + team_names)
    for name, row in zip(team_names, payoff):
        w.writerow([name] + [f"{v:.4f}" for v in row])
    write_atomic(os.path.join(cfg.out, "payoff.csv"), buf.getvalue().encode())
    write_rows(os.path.join(cfg.out, "agents.csv"), ["name", "features", "nash_rating", "nash_mass"], rows)
    best = max(range(len(rows)), key=lambda c: rows[c]["nash_rating"])
    log(f"[evaluate] best Nash rating: {team_names[best]} ({ratings[best]:.3f}); {report['wall_s']:.1f} s "
        f"-> {cfg.out}/payoff.json, payoff.csv, agents.csv")
    return report


def main(argv: list[str] | None = None) -> int:
    def body(args):
        sources, tokens = split(args)
        if not sources:
            raise ConfigError("no SOURCE given: name run directories or policy files to evaluate")
        cfg = options(EvaluateConfig, tokens)
        (task if cfg.opponent else evaluate)(sources, cfg)
    return command(__doc__, body, argv)


if __name__ == "__main__":
    sys.exit(main())
