"""Where a team loses: who scores, by which side starts nearer the ball at kick-off.

    python benchmarks/kickoff_races.py shipped:1v1@0 --opponent shipped:1v0 --matches 500 --json out.json
    python benchmarks/kickoff_races.py shipped:2v2 --opponent shipped:1v1 --format 2v2

Plays --matches kick-offs of the team (any policy spec: a run directory, a policy file,
shipped:STAGE, SPEC@I) against the frozen --opponent, each to its end (a goal or the time limit),
in one compiled rollout of the arena's longest match. For each match it records the kick-off
gap (the opponent's nearest player's distance to the ball minus the team's nearest, metres:
positive when the team starts nearer), whether a player of the team starts goal-side (nearer
its own goal's centre than the ball is), which side touched the ball first, who scored and when,
and, where the opponent touched it first, whether a player of the team was goal-side then (at
the start of the control step of that touch).

Prints who scores in each fifth of the matches ordered by the gap, in the four kinds of kick-off
by which side starts nearer (a gap of 0 counts as the team's) and whether the team starts
goal-side, after the first touch, and after the opponent's first touch with the team goal-side
or not; with --json, writes those rows and every match's record. The matches are `evaluate`'s
(the default arena at 0.05 s control, its time limit), but each slot plays one match: a
different sample of kick-offs from evaluate's for the same seed. A touch in a match's last
control step (the goal's or the time limit's) is not seen: the env's auto-reset clears
`last_hit` in that step. A match reset for non-finite physics counts under "time limit".
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from benchmarks.timing import positive_int  # noqa: E402
from mjx_soccer.cli import refuse  # noqa: E402
from mjx_soccer.runtime import configure_cpu_threads  # noqa: E402

configure_cpu_threads()
import jax  # noqa: E402

GROUPS = 5  # fifths of the matches by kick-off gap


def summarise(gap: np.ndarray, scored: np.ndarray, conceded: np.ndarray, first_touch: np.ndarray,
              goal_side: np.ndarray, kickoff_side: np.ndarray) -> dict:
    """Rows of who scores: by fifths of the matches ordered by kick-off gap (the team nearer the
    ball for a positive gap), by which side starts nearer and whether the team starts goal-side
    (kickoff_side: bool per match), by the side that touched the ball first (first_touch: 0 the team,
    1 the opponent, -1 no touch), and of the matches the opponent touched first, by goal_side
    (1: a player of the team was goal-side at that touch, 0: none was; -1 where the team touched
    first or nobody did). scored, conceded: bool per match."""
    def row(m, **label):  # shares of the matches m (None where there are none: JSON null)
        n = int(m.sum())
        return {**label, "matches": n, "scored": float(scored[m].mean()) if n else None,
                "conceded": float(conceded[m].mean()) if n else None,
                "time_limit": float((~scored[m] & ~conceded[m]).mean()) if n else None}

    order = np.argsort(gap, kind="stable")
    by_gap = []
    for part in np.array_split(order, GROUPS):  # fewer than GROUPS matches: as many parts as matches
        if not len(part):
            continue
        m = np.zeros(len(gap), bool)
        m[part] = True
        by_gap.append(row(m, gap_from=float(gap[part].min()), gap_to=float(gap[part].max())))
    by_touch = [row(first_touch == side, first_touch=name) for side, name in ((0, "team"), (1, "opponent"),
                                                                             (-1, "none"))]
    by_side = [row((first_touch == 1) & (goal_side == side), goal_side=name) for side, name in ((1, "yes"), (0, "no"))]
    starts_nearer = {"opponent": gap < 0, "team": gap >= 0}
    by_kickoff = [row(m & (kickoff_side == side), nearer=nearer, goal_side=name)
                  for nearer, m in starts_nearer.items() for side, name in ((True, "yes"), (False, "no"))]
    return {"all": row(np.ones(len(gap), bool)), "by_gap": by_gap, "by_kickoff": by_kickoff, "by_first_touch": by_touch,
            "opponent_first_by_goal_side": by_side, "opponent_nearer": float((gap < 0).mean())}


def kickoff_gap(k, size: int):
    """The opponent's nearest player's distance to the ball minus the team's (metres; positive:
    the team is nearer), of one match's obs.Kinematics k (home players first, as the env orders them)."""
    import jax.numpy as jnp

    d = jnp.linalg.norm(k.pos - k.ball_pos[:2], axis=-1)
    return jnp.min(d[size:]) - jnp.min(d[:size])


def goal_side(k, size: int, pitch):
    """Whether a player of the team (home) is nearer the centre of its own goal (x < 0) than the
    ball is, of one match's obs.Kinematics k."""
    import jax.numpy as jnp

    from mjx_soccer.env import obs as obs_lib

    own = obs_lib.goal_centres(pitch)[0]
    return jnp.any(jnp.linalg.norm(k.pos[:size] - own, axis=-1) < jnp.linalg.norm(k.ball_pos[:2] - own))


def play(spec: str, opponent_spec: str, size: int, matches: int, seed: int):
    """Every match's (gap m, goal side at kick-off, first toucher, goal side at the opponent's
    first touch, scored, conceded, length in control steps)."""
    import jax.numpy as jnp

    from mjx_soccer.agents.policy import load_playing_team, match_actions
    from mjx_soccer.env import SoccerEnv
    from mjx_soccer.env import obs as obs_lib
    from mjx_soccer.env.config import EnvConfig

    team = load_playing_team(spec, size, size)
    opponent = load_playing_team(opponent_spec, size, size)
    env = SoccerEnv(EnvConfig(home=size, away=size, features=team.features, away_features=opponent.features))
    steps = env.cfg.max_episode_steps

    def kinematics(s):  # one match's
        return obs_lib.kinematics(env.layout, s.data.qpos, s.data.qvel, s.data.qacc)

    def rollout(key):
        s0 = jax.vmap(env.reset)(jax.random.split(key, matches))

        def step(carry, _):
            s, live, first, side_then, scored, conceded, length = carry
            side_now = jax.vmap(lambda m: goal_side(kinematics(m), size, m.pitch))(s)
            a = match_actions(team.net, opponent.net, team.params, opponent.params, s.obs, n_home=size,
                              n_away=size, away_obs=s.away_view(size))
            s = jax.vmap(env.step)(s, a)
            m = s.metrics
            side = jnp.where(s.last_hit < 0, -1, (s.last_hit >= size).astype(jnp.int32))
            touch = live & (first < 0) & (side >= 0)
            side_then = jnp.where(touch & (side == 1), side_now.astype(jnp.int32), side_then)
            first = jnp.where(touch, side, first)
            scored |= live & (m["goals/home"] > 0)
            conceded |= live & (m["goals/away"] > 0)
            length += live
            live &= ~(s.terminated | s.truncated)
            return (s, live, first, side_then, scored, conceded, length), None

        no, none = jnp.zeros(matches, bool), jnp.full(matches, -1, jnp.int32)
        init = (s0, ~no, none, none, no, no, jnp.zeros(matches, jnp.int32))
        (_, _, first, side_then, scored, conceded, length), _ = jax.lax.scan(step, init, None, length=steps)
        def start(m):  # one match's kick-off: (gap, goal side)
            k = kinematics(m)
            return kickoff_gap(k, size), goal_side(k, size, m.pitch)

        return *jax.vmap(start)(s0), first, side_then, scored, conceded, length

    return [np.asarray(x) for x in jax.device_get(jax.jit(rollout)(jax.random.PRNGKey(seed)))]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("team", help="policy spec of the team (run directory, file, shipped:STAGE, SPEC@I)")
    p.add_argument("--opponent", default="shipped:1v0", help="policy spec of the frozen opponent")
    p.add_argument("--format", default="1v1", choices=("1v1", "2v2"))
    p.add_argument("--matches", type=positive_int, default=500)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", default="", help="write the rows and every match's record here")
    args = p.parse_args(argv)
    folder = os.path.dirname(os.path.abspath(args.json)) if args.json else ""
    if args.json and not (os.path.isdir(folder) and os.access(folder, os.W_OK)):
        return refuse(f"--json {args.json!r}: its folder {folder!r} is not a writable directory")
    t0 = time.time()
    try:
        gap, start_side, first, side, scored, conceded, length = play(
            args.team, args.opponent, int(args.format[0]), args.matches, args.seed)
    except (OSError, ValueError, KeyError) as e:
        return refuse(e)
    s = summarise(gap, scored, conceded, first, side, start_side)
    print(f"{args.team} vs {args.opponent} in {args.format}, {args.matches} matches ({time.time() - t0:.1f} s)")
    print(f"the opponent starts nearer the ball in {s['opponent_nearer']:.1%} of them")
    print(f"{'kick-off gap (m)':<32} | {'matches':>7} | {'team scores':>11} | {'opponent scores':>15} | time limit")
    rows = [(f"{r['gap_from']:+.2f} .. {r['gap_to']:+.2f}", r) for r in s["by_gap"]]
    words = {"yes": "goal-side", "no": "not goal-side"}
    rows += [(f"{r['nearer']} nearer, {words[r['goal_side']]}", r) for r in s["by_kickoff"] if r["matches"]]
    rows += [(f"first touch: {r['first_touch']}", r) for r in s["by_first_touch"] if r["matches"]]
    rows += [(f"  and the team {words[r['goal_side']]}", r) for r in s["opponent_first_by_goal_side"] if r["matches"]]
    rows += [("all", s["all"])]
    for label, r in rows:
        print(f"{label:<32} | {r['matches']:7d} | {r['scored']:11.1%} | {r['conceded']:15.1%} | {r['time_limit']:.1%}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"team": args.team, "opponent": args.opponent, "format": args.format, "seed": args.seed,
                       **s, "matches": {"gap_m": gap.tolist(), "goal_side_at_kickoff": start_side.tolist(),
                                        "first_touch": first.tolist(),
                                        "goal_side_at_opponent_touch": side.tolist(),
                                        "scored": scored.tolist(), "conceded": conceded.tolist(),
                                        "length": length.tolist()}}, f, indent=1, allow_nan=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
