"""The curriculum end to end at smoke size, frozen opponents, selection, matches and the CLIs."""

import csv
import dataclasses
import io
import json
import math
import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from mjx_soccer import curriculum, evaluate, select
from mjx_soccer.agents.policy import load_agents, load_spec, load_team, team_actions, view_indices
from mjx_soccer.config import parse_overrides
from mjx_soccer.evaluation import selection
from mjx_soccer.evaluation.selection import SelectionConfig


@pytest.mark.slow
def test_curriculum_runs_every_stage_and_selection(curriculum_run):
    root, summary, log = curriculum_run
    assert list(summary) == ["1v0", "1v1", "2v2"]
    for stage in ("1v0", "1v1", "2v2"):
        assert os.path.exists(os.path.join(root, stage, "final_policy.msgpack"))
        assert summary[stage]["env_steps"] == 800
    with open(os.path.join(root, "1v1", "config.json")) as f:
        assert json.load(f)["opponent"] == os.path.join(root, "1v0")
    with open(os.path.join(root, "2v2", "config.json")) as f:
        assert json.load(f)["opponent"] == os.path.join(root, "1v1")
    # 1v0 selection: one agent, compared in 1v1; 1v1 selection: a team of two, compared in 2v2,
    # whose file holds each of its agents once (an agent paired with itself: one agent).
    _, net0, meta0, names0 = load_agents(os.path.join(root, "1v0", "selected.msgpack"))
    assert len(names0) == 1 and net0.n_opponents == 0 and meta0["stage"] == "1v0"
    _, net1, _, names1 = load_agents(os.path.join(root, "1v1", "selected.msgpack"))
    units1 = summary["1v1"]["selected"]["units"]
    assert len(units1) == 2 and names1 == list(dict.fromkeys(units1)) and net1.n_opponents == 1
    assert summary["1v1"]["selected"]["members"] == names1
    # 2v2 selection: a team of the two learners of one seed at one snapshot, as they trained.
    _, net2, meta2, names2 = load_agents(os.path.join(root, "2v2", "selected.msgpack"))
    assert net2.n_opponents == 2 and net2.n_teammates == 1 and meta2["stage"] == "2v2"
    team = summary["2v2"]["selected"]["name"]
    assert "+" not in team and names2 == [f"{team}/learner0", f"{team}/learner1"]
    assert summary["2v2"]["selected"]["units"] == [team]  # the pool entry plot.py marks
    assert summary["1v1"]["selected"]["units"] == summary["1v1"]["selected"]["name"].split("+")
    for stage, fmt in (("1v0", "1v1"), ("1v1", "2v2"), ("2v2", "2v2")):
        with open(os.path.join(root, stage, "selection.json")) as f:
            rep = json.load(f)
        assert rep["format"] == fmt and len(rep["pool"]) == 2  # 2 snapshots in the last 20 %
        c = len(rep["candidates"])
        a = np.array(rep["payoff"])
        assert a.shape == (c, c) and np.allclose(a, -a.T)
        assert rep["selected"]["name"] in rep["candidates"]
        assert set(rep["finalists"]) <= set(rep["pareto"]) <= set(rep["filter"]["passed"])
        # The hold-out: each distinct selected unit, on fresh kick-offs, in the pool call's 2 x 8
        # matches shared among them, beside its pool figure.
        pool = {u["name"]: u["success_rate"] for u in rep["pool"]}
        held = rep["selected"]["holdout"]
        assert [h["name"] for h in held] == list(dict.fromkeys(rep["selected"]["units"]))
        assert sum(h["episodes"] for h in held) == 2 * 8
        for h in held:
            assert h["pool_success_rate"] == pool[h["name"]] and 0 <= h["success_rate"] <= 1 and h["episode_length"] > 0
            p = h["success_rate"]
            assert h["success_se"] == pytest.approx(math.sqrt(p * (1 - p) / h["episodes"]))
    assert summary["1v1"]["selected"]["holdout"] == json.load(open(os.path.join(root, "1v1", "selection.json")))["selected"]["holdout"]
    assert any("selected" in line for line in log) and any("fresh task matches" in line for line in log)


@pytest.mark.slow
def test_curriculum_rerun_keeps_finished_stages(curriculum_run):
    root, summary, _ = curriculum_run
    before = os.path.getmtime(os.path.join(root, "1v0", "selected.msgpack"))
    log = []
    again = curriculum.run(["preset=smoke", f"root={root}", "stages=1v0,1v1"], log=log.append)
    assert again["1v0"]["selected"] == summary["1v0"]["selected"]
    assert os.path.getmtime(os.path.join(root, "1v0", "selected.msgpack")) == before
    assert sum("kept the earlier selection" in line for line in log) == 2


@pytest.mark.slow
def test_curriculum_features_reach_every_stage_and_its_selection(tmp_path):
    """features=v1 (not the default), as benchmarks/gpu_job.sh's `v1pair` plan runs it: every stage
    trains with it, 1v1 takes the 1v0 selection (trained with the same features) as its opponent,
    and each stage's final and selected policies record it. Trained at 1/120 s with evaluations at
    0.005 s (as plan fast1v1): the selection's matches play in the evaluations' arena."""
    root = str(tmp_path)
    summary = curriculum.run(["preset=smoke", f"root={root}", "stages=1v0,1v1", "features=v1",
                              "physics_timestep=1/120", "eval_physics_timestep=0.005"], log=lambda _: None)
    assert list(summary) == ["1v0", "1v1"]
    for stage in ("1v0", "1v1"):
        with open(os.path.join(root, stage, "config.json")) as f:
            assert json.load(f)["features"] == "v1"
        for name in ("final_policy.msgpack", "selected.msgpack"):
            assert load_agents(os.path.join(root, stage, name))[2]["features"] == "v1"
        final = load_agents(os.path.join(root, stage, "final_policy.msgpack"))[2]
        selected = load_agents(os.path.join(root, stage, "selected.msgpack"))[2]
        assert final["physics_timestep"] == selected["trained_physics_timestep"] == pytest.approx(1 / 120)
        assert (selected["physics_timestep"], selected["control_timestep"]) == (0.005, 0.05)


@pytest.mark.slow
def test_a_v1_run_trains_resumes_and_selects_against_the_shipped_authors_agent(tmp_path):
    """stage=1v1 features=v1 against its default opponent, the shipped 1v0 agent (trained
    with authors): the run trains, records the opponent's observation (policy files, layout.json),
    resumes (here: finds itself finished) and its selection plays the opponent on that
    observation."""
    from mjx_soccer import train

    run_dir = str(tmp_path / "v1_1v1")
    args = ["stage=1v1", "preset=smoke", "features=v1", f"run_dir={run_dir}"]
    assert train.main(args) == 0
    final = load_agents(os.path.join(run_dir, "final_policy.msgpack"))[2]
    assert (final["features"], final["opponent"], final["opponent_features"]) == ("v1", "shipped:1v0", "authors")
    with open(os.path.join(run_dir, "layout.json")) as f:
        assert json.load(f)["away_features"] == "authors"
    assert train.main(args) == 0  # the same run again: resumed, nothing refused
    assert select.main([run_dir, "task_episodes=4", "payoff_episodes=2", "slots=8"]) == 0
    with open(os.path.join(run_dir, "selection.json")) as f:
        assert json.load(f)["opponent_features"] == "authors"
    assert load_agents(os.path.join(run_dir, "selected.msgpack"))[2]["features"] == "v1"


@pytest.mark.slow
def test_frozen_opponents_act_deterministically_and_never_change(curriculum_run):
    from mjx_soccer.training.loop import Trainer

    root, _, _ = curriculum_run
    for stage, prev in (("1v1", "1v0"), ("2v2", "1v1")):
        cfg = parse_overrides([f"stage={stage}", "preset=smoke", "random_steps=0", "learning_starts=0",
                               f"opponent={os.path.join(root, prev)}"])
        opponents, net, _, _ = load_team(cfg.opponent, cfg.teams[1])
        copy = jax.tree.map(np.array, opponents)
        trainer = Trainer(cfg, net)
        runner, m = trainer.train_chunk(trainer.init(jax.random.PRNGKey(0)), opponents, 2)
        assert np.isfinite(float(m["critic_loss"]))
        for a, b in zip(jax.tree.leaves(opponents), jax.tree.leaves(copy)):
            np.testing.assert_array_equal(np.asarray(a), b)
        # Every stored opponent action is the frozen actor's output on its view of the stored obs.
        L, O = cfg.teams
        bufs = runner.buffers.data  # [devices, seeds, players, capacity per device, ...]
        n = int(runner.buffers.size[0, 0, L])
        obs = jnp.stack([bufs.obs[:, 0, L + o, :n] for o in range(O)], axis=-2)  # [devices, n, O, D]
        want = team_actions(net, opponents, obs, n_opponents=L, n_teammates=O - 1)
        got = jnp.stack([bufs.action[:, 0, L + o, :n] for o in range(O)], axis=-2)
        np.testing.assert_allclose(np.asarray(got), np.asarray(want), atol=1e-5)


def test_views_read_own_features_and_one_fixed_opponent():
    from mjx_soccer.agents.networks import NetworkConfig

    solo = NetworkConfig(n_opponents=0)
    np.testing.assert_array_equal(view_indices(solo, 0, 1, 0), np.arange(18))
    one = NetworkConfig(n_opponents=1)
    np.testing.assert_array_equal(view_indices(one, 0, 2, 1), np.r_[0:18, 18:24])  # opponent 0
    np.testing.assert_array_equal(view_indices(one, 1, 2, 1), np.r_[0:18, 24:30])  # opponent 1
    full = NetworkConfig(n_opponents=2, n_teammates=1)
    np.testing.assert_array_equal(view_indices(full, 0, 2, 1), np.arange(36))
    with pytest.raises(ValueError, match="cannot play"):
        view_indices(full, 0, 1, 0)


def test_experience_sharing_sources():
    from mjx_soccer.training.loop import Trainer

    def sources(stage, es):
        cfg = parse_overrides([f"stage={stage}", "preset=smoke", f"es={es}"])
        return Trainer(cfg).es_sources()

    assert sources("1v1", "true") == [[0, 1]] and sources("1v1", "false") == [[0]]
    assert sources("2v2", "true") == [[0, 2, 3], [1, 2, 3]] and sources("2v2", "false") == [[0], [1]]
    assert sources("1v0", "true") == [[0]]


def test_selection_on_a_synthetic_population_matches_a_hand_calculation():
    cfg = SelectionConfig(max_finalists=16)
    # 1v0 pool of 7 agents over 2 seeds: success must be 100 %.
    success = [1.0, 1.0, 0.99, 1.0, 1.0, 1.0, 1.0]
    length = [100, 120, 50, 110, 90, 95, 130]
    vtb = [1.0, 1.5, 3.0, 0.9, 0.8, 1.2, 1.1]
    seeds = [0, 0, 0, 0, 1, 1, 1]
    s = selection.shortlist("1v0", success, length, vtb, seeds, cfg)
    assert s["passed"] == [0, 1, 3, 4, 5, 6]
    # Seed 0: 0 (100, 1.0) and 1 (120, 1.5) survive; 3 (110, 0.9) is dominated by 0.
    # Seed 1: 4 (90, 0.8) and 5 (95, 1.2) survive; 6 (130, 1.1) is dominated by 5.
    assert s["pareto"] == [0, 1, 4, 5] and s["finalists"] == [0, 1, 4, 5]
    assert selection.candidates("1v0", s["finalists"]) == [(0,), (1,), (4,), (5,)]
    # Candidate 2 (agent 4) beats everyone; the others are rock-paper-scissors.
    a = np.array([[0, 1, -0.5, -1], [-1, 0, -0.5, 1], [0.5, 0.5, 0, 0.5], [1, -1, -0.5, 0]])
    chosen = selection.pick(a)
    assert chosen["index"] == 2 and chosen["mixture"][2] == pytest.approx(1.0)
    # A weighted rock-paper-scissors: every agent is rated 0 (up to the solver's residuals, which
    # here put agent 0 ahead by 1.4e-9), so the most mass wins: p = (c, b, a) / (a + b + c).
    a, b, c = 1.0, 0.3, 0.05
    chosen = selection.pick(np.array([[0, a, -b], [-a, 0, c], [b, -c, 0]]))
    assert chosen["mixture"] == pytest.approx([c / 1.35, b / 1.35, a / 1.35]) and chosen["index"] == 2
    # A 1v1 pool keeps its top 5 %: of 40 agents with rates 0.00 ... 0.975, the best two.
    rates = np.arange(40) / 40
    s = selection.shortlist("1v1", rates, np.full(40, 10.0), np.ones(40), np.zeros(40, int), cfg)
    assert s["threshold"] == pytest.approx(0.95) and s["passed"] == [38, 39]
    assert selection.shortlist("2v2", rates, np.full(40, 10.0), np.ones(40), np.zeros(40, int), cfg)["passed"] == [38, 39]
    assert selection.candidates("1v1", [3, 7]) == [(3, 3), (3, 7), (7, 7)]
    assert selection.candidates("2v2", [3, 7]) == [(3,), (7,)]  # 2v2 units are teams already
    # No 1v0 agent at 100 %: the best rate goes on.
    s = selection.shortlist("1v0", [0.5, 0.9, 0.9], [3, 2, 1], [1, 1, 1], [0, 0, 1], cfg)
    assert s["passed"] == [1, 2] and "no agent reached 100 %" in s["rule"]


def test_payoff_standard_errors_by_hand():
    from mjx_soccer.evaluation.match import payoff_se

    # two pairings of 100 matches: (0, 1) home scores 60 %, away 30 %; (0, 2) 50 % and 50 %
    pairings = {"pairs": [(0, 1), (0, 2)], "episodes": [100.0, 100.0], "success/home": [0.6, 0.5],
                "success/away": [0.3, 0.5], "goal_diff": [0.3, 0.0]}
    se = np.array(payoff_se(3, pairings, ordered=False))
    v01 = (0.9 - 0.09) / 100  # E[gd^2] - E[gd]^2 over 100 matches
    np.testing.assert_allclose(se, [[0, v01 ** 0.5, 0.1], [v01 ** 0.5, 0, 0], [0.1, 0, 0]])
    # ordered: A[0, 1] = (R[0, 1] - R[1, 0]) / 2 with both directions played
    both = {"pairs": [(0, 1), (1, 0)], "episodes": [100.0, 100.0], "success/home": [0.6, 0.5],
            "success/away": [0.3, 0.5], "goal_diff": [0.3, 0.0]}
    se = np.array(payoff_se(2, both, ordered=True))
    assert se[0, 1] == se[1, 0] == pytest.approx(math.sqrt(v01 + 0.01) / 2) and se[0, 0] == 0
    # rates that no sudden-death match gives (both sides scoring in most matches): no standard errors
    assert payoff_se(2, {**pairings, "pairs": [(0, 1)], "success/away": [0.6]}, ordered=False) is None


def test_a_success_rate_s_standard_error():
    from mjx_soccer.evaluation.match import success_se
    assert success_se(0.75, 1200) == pytest.approx(0.0125)  # sqrt(0.75 * 0.25 / 1200)
    assert success_se(1.0, 1000) == 0.0 and success_se(0.5, 0) == 0.0


def test_the_holdout_fills_the_pool_call_s_rows_and_weights_each_row_by_its_matches():
    rows = selection.holdout_rows([5, 2, 5], 5)
    assert rows == [5, 2, 5, 2, 5]  # the distinct units in turn, as many rows as the pool call's
    results = {"episodes": [4.0, 2.0, 4.0, 2.0, 0.0], "success/home": [0.5, 1.0, 0.25, 0.0, 0.9],
               "episode_length": [100.0, 50.0, 200.0, 70.0, 1.0], "vel_to_ball/home": [1.0, 2.0, 3.0, 4.0, 5.0]}
    got = selection.pool_rows(rows, results)
    assert list(got) == [5, 2]
    # unit 5: rows 0, 2, 4 with 4, 4 and 0 matches; unit 2: rows 1, 3 with 2 and 2
    assert got[5] == {"episodes": 8.0, "success_rate": 0.375, "episode_length": 150.0, "vel_to_ball": 2.0}
    assert got[2] == {"episodes": 4.0, "success_rate": 0.5, "episode_length": 60.0, "vel_to_ball": 3.0}


@pytest.mark.slow
def test_evaluate_writes_payoffs_ratings_and_metrics(curriculum_run, tmp_path):
    root, _, _ = curriculum_run
    out = tmp_path / "eval"
    final = os.path.join(root, "1v0", "final_policy.msgpack")
    code = evaluate.main([os.path.join(root, "1v0"), final, f"{final}@0", "episodes=4", "slots=16", f"out={out}"])
    assert code == 0
    rep = json.loads((out / "payoff.json").read_text())
    a = np.array(rep["payoff"])
    assert a.shape == (3, 3) and np.allclose(a, -a.T)
    assert len(rep["pairings"]["pairs"]) == 3 and all(n == 4 for n in rep["pairings"]["episodes"])
    p = rep["pairings"]
    (i, j), home, away, diff = p["pairs"][0], p["success/home"][0], p["success/away"][0], p["goal_diff"][0]
    se = np.array(rep["payoff_se"])
    assert se[i, j] == se[j, i] == pytest.approx(math.sqrt((home + away - diff ** 2) / 4)) and np.all(np.diag(se) == 0)
    assert abs(sum(rep["mixture"]) - 1) < 1e-9
    assert rep["arena"]["physics_timestep"] == 0.005 and rep["arena"]["home"] == rep["arena"]["away"] == 1
    agents = (out / "agents.csv").read_text().splitlines()
    assert len(agents) == 4 and "interception_10m" in agents[0] and "vel_to_ball" in agents[0]
    assert (out / "payoff.csv").read_text().count("\n") == 4
    # 2v2 with the selected 1v1 team against the same agent twice.
    team = os.path.join(root, "1v1")
    one = os.path.join(root, "1v1", "final_policy.msgpack")
    assert evaluate.main([team, one, "format=2v2", "episodes=2", "slots=8", f"out={out}2"]) == 0
    rep = json.loads((tmp_path / "eval2" / "payoff.json").read_text())
    assert len(rep["competitors"]) == 2 and rep["competitors"][1].endswith("x2")
    # The selected 2v2 team (the curriculum's end) against the 2v2 run's final learners.
    final2 = os.path.join(root, "2v2", "final_policy.msgpack")
    assert evaluate.main([os.path.join(root, "2v2"), final2, "format=2v2", "episodes=2", "slots=8", f"out={out}3"]) == 0
    rep = json.loads((tmp_path / "eval3" / "payoff.json").read_text())
    assert len(rep["competitors"]) == 2 and np.array(rep["payoff"]).shape == (2, 2)


@pytest.mark.parametrize("main, args, needle", [
    (curriculum.main, ["stages=2v2,1v0"], "stages='2v2,1v0'"),
    (curriculum.main, ["1v1.colour=red"], "unknown key '1v1.colour'"),
    (evaluate.main, ["format=3v3", "x.msgpack"], "format='3v3'"),
    (evaluate.main, ["/no/such/file.msgpack"], "source '/no/such/file.msgpack' does not exist: a run"),
    (select.main, ["/no/such/run"], "holds no config.json"),
    (select.main, ["task_episodes=5"], "arguments [] are not allowed: one RUN_DIR"),
    (curriculum.main, ["stages=1v0,1v0"], "stages='1v0,1v0' is not allowed"),
    (curriculum.main, ["root=" + __file__, "preset=smoke"], "a file stands where a folder goes"),
    (evaluate.main, ["shipped:1v1", "format=1v1", "format=2v2"], "format is given twice"),
    (evaluate.main, ["shipped:1v1@0"], "give 1 competitor (shipped:1v1@0): a payoff needs at least two"),
    (curriculum.main, ["distributed=true"], "distributed= is not allowed in the curriculum, which runs on one host"),
    (curriculum.main, ["2v2.distributed=true"], "2v2.distributed= is not allowed in the curriculum"),
    (curriculum.main, ["root=", "preset=smoke"], "root='' is not allowed: a folder for the stages' run directories"),
    (curriculum.main, ["preset=../configs/smoke"], "preset '../configs/smoke' is not allowed: one of ['smoke']"),
    (evaluate.main, ["shipped:1v1", "shipped:1v1", "out=" + __file__],
     f"out={__file__!r} is not allowed: a folder to write into (it is a file)"),
    (evaluate.main, ["shipped:1v1", "shipped:1v1", "out="], "out='' is not allowed: a folder to write into (not empty)"),
    (evaluate.main, ["shipped:1v1", "shipped:1v1", "seed=2147483648"], "seed=2147483648 is not allowed: an integer in [0, 2**31)"),
    (evaluate.main, ["/no/such/file.msgpack", "physics_timestep=0.003"],
     "control_timestep=0.05 is not allowed: a whole multiple of physics_timestep=0.003"),
    (select.main, ["/no/such/run", "seed=-1"], "seed=-1 is not allowed: an integer in [0, 2**31)"),
    (evaluate.main, ["shipped:1v1", "opponent=/no/such/run"], "opponent='/no/such/run' does not exist: a run"),
    (evaluate.main, ["shipped:1v1", "opponent=shipped:2v2"], "opponent='shipped:2v2' holds 2 agents"),
])
def test_bad_input_exits_2_with_one_line(main, args, needle, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and "\n" not in err and "Traceback" not in err


def _v1_copy(spec, path):
    """A copy of spec's agents whose policy file says they were trained with features=v1 (the
    package's first observation; the shipped agents use the authors')."""
    from mjx_soccer.agents import policy

    params, net, meta, names = policy.load_spec(spec)
    policy.save_agents(path, params, net, names, {**meta, "features": "v1"})
    assert policy.spec_features(path) == "v1" and policy.spec_features(spec) == "authors"
    return path


def test_evaluate_counts_a_source_s_copies_of_one_agent_once(tmp_path, team_1v1):
    """A 1v1 selection written before 2026-12-22 holds an agent paired with itself twice: evaluate rates it
    once (in 2v2 it plays both positions); two agents of one name but other parameters stay two."""
    from mjx_soccer.agents import policy

    params, net, meta, names = policy.load_spec("shipped:1v1@0")
    twice, other = str(tmp_path / "twice.msgpack"), str(tmp_path / "other.msgpack")
    policy.save_agents(twice, jax.tree.map(lambda x: jnp.concatenate([x, x]), params), net, names * 2, meta)
    policy.save_agents(other, jax.tree.map(lambda x: jnp.concatenate([x, x + 1]), params), net, names * 2, meta)
    cfg = evaluate.EvaluateConfig()
    team = policy.load_spec(team_1v1)[3]  # two agents of other names
    got, _, agents, teams, team_names, _ = evaluate.population([twice, other, team_1v1], cfg)
    assert agents == ["twice.msgpack", f"other.msgpack@0:{names[0]}", f"other.msgpack@1:{names[0]}",
                      f"selected.msgpack:{team[0]}", f"selected.msgpack:{team[1]}"]
    assert teams == [(0,), (1,), (2,), (3,), (4,)] and jax.tree.leaves(got)[0].shape[0] == 5
    for x, y in zip(jax.tree.leaves(got), jax.tree.leaves(params)):
        np.testing.assert_array_equal(np.asarray(x[0]), np.asarray(y[0]))
        np.testing.assert_array_equal(np.asarray(x[2]), np.asarray(y[0]) + 1)
    _, _, _, teams, team_names, _ = evaluate.population([twice, team_1v1], dataclasses.replace(cfg, format="2v2"))
    assert teams == [(0, 0), (1, 2)] and team_names == ["twice.msgpackx2",
                                                        f"selected.msgpack:{team[0]}+selected.msgpack:{team[1]}"]


def test_load_team_fills_a_side_or_refuses_naming_what_it_plays(tmp_path, team_1v1):
    """A file of as many agents as a side plays is that team; one agent plays every position; more
    are refused in one line that says what a side plays (train, render and evaluate call it)."""
    from mjx_soccer.agents import policy

    params, net, meta, _ = load_spec("shipped:1v1@0")
    three = str(tmp_path / "three.msgpack")
    policy.save_agents(three, jax.tree.map(lambda x: jnp.concatenate([x, x + 1, x + 2]), params), net,
                       ["a", "b", "c"], meta)
    pair, whole = load_team(team_1v1, 2), load_spec(team_1v1)
    assert pair.names == whole[3] == ["seed0@7438336", "seed1@8316928"]
    for x, y in zip(jax.tree.leaves(pair.params), jax.tree.leaves(whole[0])):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))  # both agents, in the file's order
    one = load_team("shipped:1v1", 2)  # the shipped 1v1 selection: one agent, in both positions
    assert one.names == load_spec("shipped:1v1")[3] * 2
    team = load_team(three + "@1", 2)
    assert team.names == ["b", "b"]
    np.testing.assert_array_equal(np.asarray(jax.tree.leaves(team.params)[0][1]),
                                  np.asarray(jax.tree.leaves(params)[0][0]) + 1)
    with pytest.raises(ValueError) as e:
        load_team(three, 2)
    assert str(e.value) == (f"{three!r} holds 3 agents (a, b, c): a side of this match format plays 2 (or one, "
                            f"who plays every position); pick one with @0 to @2")
    with pytest.raises(ValueError, match="a side of this match format plays 1; pick one"):
        load_team(three, 1)


def test_evaluate_names_every_competitor_once():
    """Competitor names stay apart where sources share a last path part (two roots' 1v1 runs), pick
    agents of one file (FILE@I), hold two agents of one name, or are given twice."""
    labels = evaluate.agent_labels(
        ["runs/a/1v1", "runs/b/1v1/", "shipped:1v0", "shipped:1v0@0", "f.msgpack", "g.msgpack", "shipped:1v0",
         "shipped:1v0#2", "shipped:1v0"],
        [[(0, "s0")], [(0, "s0")], [(0, "s0")], [(0, "s0")], [(0, "x"), (1, "x"), (2, "y")], [(0, "x"), (1, "y")],
         [(0, "s0")], [(0, "s0")], [(0, "s0")]])
    assert labels == ["runs/a/1v1", "runs/b/1v1", "shipped:1v0", "shipped:1v0@0", "f.msgpack@0:x", "f.msgpack@1:x",
                      "f.msgpack:y", "g.msgpack:x", "g.msgpack:y", "shipped:1v0#2", "shipped:1v0#2#2", "shipped:1v0#3"]


def test_evaluate_refuses_a_2v2_team_of_two_observations(tmp_path, capsys):
    other = _v1_copy("shipped:1v1", str(tmp_path / "v1.msgpack"))
    assert evaluate.main(["shipped:1v1", other, "format=2v2", "teams=all", f"out={tmp_path / 'e'}"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: team ") and ("is not allowed: teams=all pairs agents of both observations "
                                               "(authors, v1); a 2v2 team's agents must share one (teams=given)") in err
    assert "\n" not in err and "Traceback" not in err and not (tmp_path / "e").exists()


@pytest.mark.slow
def test_evaluate_plays_agents_of_both_observations_each_on_its_own(tmp_path):
    """An authors agent, its copy marked features=v1 and the authors agent again: pairs of two
    observations play with the first source's (authors) team at home and the other acting on
    away_obs (the pair (1, 2) as (2, 1)), the authors pair in the plain arena; two arenas in all."""
    other = _v1_copy("shipped:1v0", str(tmp_path / "v1.msgpack"))
    out = tmp_path / "eval"
    assert evaluate.main(["shipped:1v0", other, "shipped:1v0@0", "episodes=2", "slots=8", f"out={out}"]) == 0
    rep = json.loads((out / "payoff.json").read_text())
    assert rep["features"] == ["authors", "v1", "authors"]
    assert rep["pairings"]["pairs"] == [[0, 1], [0, 2], [2, 1]]
    assert rep["arenas"] == [{"features": "authors", "away_features": "v1"},
                             {"features": "authors", "away_features": None}]
    a = np.array(rep["payoff"])
    assert a.shape == (3, 3) and np.allclose(a, -a.T) and all(n == 2 for n in rep["pairings"]["episodes"])
    assert (out / "agents.csv").read_text().splitlines()[2].split(",")[:2] == [rep["competitors"][1], "v1"]


def test_shipped_agents_are_the_default_opponents():
    """configs/1v1.yaml and 2v2.yaml default to the agents that ship with the package, and those
    load into their stage's opponent positions."""
    from mjx_soccer.agents.policy import SHIPPED_DIR, shipped_names
    from mjx_soccer.train import load_opponents

    manifest = json.load(open(os.path.join(SHIPPED_DIR, "MANIFEST.json")))
    assert shipped_names() == ["1v0", "1v1", "2v2"] and all(manifest[n]["file"] == f"{n}.msgpack" for n in shipped_names())
    for stage, prev, away in (("1v1", "1v0", 1), ("2v2", "1v1", 2)):
        cfg = parse_overrides([f"stage={stage}", "preset=smoke"])
        assert cfg.opponent == f"shipped:{prev}"
        params, net, names, features = load_opponents(cfg)
        assert jax.tree.leaves(params)[0].shape[0] == away and len(names) == away
        assert "+".join(dict.fromkeys(names)) == manifest[prev]["selected"]  # a team of two agents or one twice
        assert net.n_opponents == away - 1 and net.n_teammates == 0 and features == "authors"


def test_stage_files_set_hct_in_1v1_and_2v2_and_a_stage_key_overrides_one_stage():
    """configs/1v1.yaml and 2v2.yaml train with HCT (0.1 s), 1v0 at 0.05 s, and every stage
    evaluates at 0.05 s; `2v2.control_timestep=0.05` turns it off for 2v2 alone, a shared key sets
    every stage."""
    def steps(tokens):
        _, train, _ = curriculum.parse(["root=/tmp/unused", *tokens])
        return {s: (c.control_timestep, c.eval_env_config().control_timestep) for s, c in train.items()}
    assert steps([]) == {"1v0": (0.05, 0.05), "1v1": (0.1, 0.05), "2v2": (0.1, 0.05)}
    assert steps(["2v2.control_timestep=0.05"]) == {"1v0": (0.05, 0.05), "1v1": (0.1, 0.05), "2v2": (0.05, 0.05)}
    assert steps(["control_timestep=0.05"]) == {s: (0.05, 0.05) for s in ("1v0", "1v1", "2v2")}
    assert parse_overrides(["stage=2v2", "preset=smoke"]).control_timestep == 0.1


@pytest.mark.slow
def test_shipped_agents_evaluate_without_training(tmp_path, team_1v1):
    """The shipped 1v1 agent against the one shipped before it (an agent of a policy file, @1)."""
    out = tmp_path / "eval"
    assert evaluate.main(["shipped:1v1", f"{team_1v1}@1", "episodes=2", "slots=8", f"out={out}",
                          "physics_timestep=1/120"]) == 0  # in the coarser arena that passes parity
    rep = json.loads((out / "payoff.json").read_text())
    assert np.array(rep["payoff"]).shape == (2, 2) and rep["competitors"][0].startswith("shipped:1v1")
    arena = rep["arena"]
    assert (arena["physics_timestep"], arena["control_timestep"], arena["features"]) == (pytest.approx(1 / 120), 0.05, "authors")


def _task_rows(out):
    rep = json.loads((out / "task.json").read_text())
    rows = list(csv.DictReader(io.StringIO((out / "task.csv").read_text())))
    assert [r["name"] for r in rows] == rep["competitors"] == [r["name"] for r in rep["results"]]
    for row, res in zip(rows, rep["results"]):
        assert list(row)[:5] == ["name", "features", "episodes", "success/home", "success/away"]
        assert float(row["success/home"]) == pytest.approx(res["success/home"]) and res["episodes"] == 2
        assert 0 <= res["success/home"] + res["success/away"] <= 1  # sudden death: one goal at most
        assert res["goal_diff"] == pytest.approx(res["goals/home"] - res["goals/away"])
        for side in ("home", "away"):  # a success rate's standard error over the 2 matches
            p = res[f"success/{side}"]
            assert res[f"success_se/{side}"] == pytest.approx(math.sqrt(p * (1 - p) / 2))
            assert float(row[f"success_se/{side}"]) == pytest.approx(res[f"success_se/{side}"])
    return rep


def test_evaluate_plays_each_competitor_against_a_frozen_opponent(tmp_path, team_1v1):
    """opponent=: no payoff; each competitor (one is enough) plays its stage's task against the
    frozen agent, which has another architecture (here a 1v0 network in 1v1), as train's evaluations
    do."""
    out = tmp_path / "task"
    assert evaluate.main(["shipped:1v1", f"{team_1v1}@1", "opponent=shipped:1v0", "episodes=2", "slots=4",
                          f"out={out}"]) == 0
    rep = _task_rows(out)
    assert rep["opponent"] == {"spec": "shipped:1v0", "names": load_spec("shipped:1v0")[3], "features": "authors"}
    assert rep["arenas"] == [{"features": "authors", "away_features": None}]
    for res in rep["results"]:
        assert res["success/home"] in (0, 0.5, 1) and res["episode_length"] > 0


@pytest.mark.slow
def test_evaluate_plays_2v2_teams_of_both_observations_against_a_1v1_opponent(tmp_path):
    """2v2 teams against a 1v1 agent in both positions (the 2v2 stage's task): a team of each
    observation plays in its own arena, the opponent on its own observation in both."""
    other = _v1_copy("shipped:2v2", str(tmp_path / "v1.msgpack"))
    out = tmp_path / "task"
    assert evaluate.main(["shipped:2v2", other, "format=2v2", "opponent=shipped:1v1", "episodes=2", "slots=4",
                          f"out={out}"]) == 0
    rep = _task_rows(out)
    assert rep["features"] == ["authors", "v1"] and rep["opponent"]["names"] == load_team("shipped:1v1", 2).names  # one agent, both positions
    assert rep["arenas"] == [{"features": "authors", "away_features": None},
                             {"features": "v1", "away_features": "authors"}]


@pytest.mark.slow
def test_the_shipped_2v2_team_evaluates_without_training(tmp_path):
    """The shipped 2v2 team is the two learners of one snapshot, with the order-invariant 2v2
    network, and plays 2v2 matches without training first."""
    from mjx_soccer.agents.policy import SHIPPED_DIR

    _, net, _, names = load_spec("shipped:2v2")
    selected = json.load(open(os.path.join(SHIPPED_DIR, "MANIFEST.json")))["2v2"]["selected"]
    assert names == [f"{selected}/learner0", f"{selected}/learner1"]
    assert (net.n_opponents, net.n_teammates, net.pool_opponents) == (2, 1, True)
    out = tmp_path / "eval"
    assert evaluate.main(["shipped:2v2", "shipped:2v2", "format=2v2", "episodes=2", "slots=8", f"out={out}"]) == 0
    rep = json.loads((out / "payoff.json").read_text())
    assert np.array(rep["payoff"]).shape == (2, 2) and rep["competitors"][0].startswith("shipped:2v2")


@pytest.mark.slow
def test_a_1v1_agent_selected_with_itself_is_written_once(curriculum_run, tmp_path):
    """One finalist leaves one candidate, its agent paired with itself: selected.msgpack holds
    that agent once, and a 2v2 stage's load fills both positions with it."""
    import shutil

    root, _, _ = curriculum_run
    run_dir = str(tmp_path / "1v1")
    shutil.copytree(os.path.join(root, "1v1"), run_dir)  # the fixture's own selection stays
    cfg = SelectionConfig(task_episodes=2, payoff_episodes=2, max_finalists=1, slots=8)
    rep = selection.select(run_dir, cfg, log=lambda _: None)
    (unit,) = rep["finalists"]
    assert rep["candidates"] == [f"{unit}+{unit}"] and rep["selected"]["units"] == [unit, unit]
    params, _, _, names = load_agents(os.path.join(run_dir, "selected.msgpack"))
    assert names == rep["selected"]["members"] == [unit] and jax.tree.leaves(params)[0].shape[0] == 1
    team = load_team(run_dir, 2)
    assert team.names == [unit, unit] and jax.tree.leaves(team.params)[0].shape[0] == 2


@pytest.mark.slow
def test_a_2v2_pool_pairs_the_learners_of_one_seed_and_snapshot(curriculum_run):
    root, _, _ = curriculum_run
    params, net, pool = selection.load_pool(os.path.join(root, "2v2"))
    n_agents = jax.tree.leaves(params)[0].shape[0]
    assert n_agents == 2 * len(pool.units) and pool.units == [(2 * u, 2 * u + 1) for u in range(len(pool.units))]
    for u, (a, b) in enumerate(pool.units):
        assert pool.agents[a] == f"{pool.names[u]}/learner0" and pool.agents[b] == f"{pool.names[u]}/learner1"
    snap = sorted(os.listdir(os.path.join(root, "2v2", "snapshots")))[-1]
    last, _, meta, _ = load_agents(os.path.join(root, "2v2", "snapshots", snap))
    assert pool.names[-1] == f"seed0@{meta['env_steps']}"
    for got, want in zip(jax.tree.leaves(selection.gather(params, [pool.units[-1]])), jax.tree.leaves(last)):
        np.testing.assert_array_equal(np.asarray(got)[0], np.asarray(want))


def test_a_2v2_pool_of_two_seeds_keeps_each_seed_s_learners_together(tmp_path):
    """Snapshot files as training writes them ([seed, learner] axes), each leaf encoding where it
    came from (100 * file + 10 * seed + learner): every unit is learner 0 and 1 of one seed."""
    from mjx_soccer.agents.networks import NetworkConfig
    from mjx_soccer.agents.policy import RUN_AXES, net_meta
    from mjx_soccer.checkpoint import save_params

    os.makedirs(tmp_path / "snapshots")
    steps = (720, 800)
    for f, at in enumerate(steps):
        tag = 100 * f + 10 * np.arange(2)[:, None] + np.arange(2)[None, :]  # [seed, learner]
        params = {"w": np.broadcast_to(tag[..., None], (2, 2, 3)).astype(np.float32), "b": tag.astype(np.float32)}
        meta = {"stage": "2v2", "env_steps": at, "num_seeds": 2, "num_learners": 2, "axes": list(RUN_AXES),
                **net_meta(NetworkConfig(n_opponents=2, n_teammates=1))}
        save_params(str(tmp_path / "snapshots" / f"{at:012d}.msgpack"), params, meta)
    params, _, pool = selection.load_pool(str(tmp_path))
    assert pool.names == ["seed0@720", "seed1@720", "seed0@800", "seed1@800"]
    assert pool.seeds.tolist() == [0, 1, 0, 1] and pool.env_steps.tolist() == [720, 720, 800, 800]
    teams = np.asarray(selection.gather(params, pool.units)["b"])  # [unit, member]
    np.testing.assert_array_equal(teams, [[0, 1], [10, 11], [100, 101], [110, 111]])
    assert pool.agents[2:4] == ["seed1@720/learner0", "seed1@720/learner1"]


def test_a_run_or_curriculum_file_that_is_not_ours_is_named(tmp_path, capsys):
    """select of a run whose config.json is not a run's, and the curriculum over a root whose
    curriculum.json is not a summary: one line naming the file, exit code 2, the file kept."""
    config_path = tmp_path / "config.json"
    for text, needle in (("xx", "JSONDecodeError"), ("[1, 2]", "not a JSON object"),
                         ('{"stage": "1v0", "num_envs": "abc"}', "num_envs='abc' is not of type int")):
        config_path.write_text(text)
        assert select.main([str(tmp_path)]) == 2
        err = capsys.readouterr().err.strip()
        assert f"{str(config_path)!r} is not a run's config.json: {needle}" in err and "\n" not in err
    summary = tmp_path / "cur" / "curriculum.json"
    summary.parent.mkdir()
    for text, needle in (("garbage", "JSONDecodeError"), ("[]", "not a JSON object")):
        summary.write_text(text)
        assert curriculum.main([f"root={summary.parent}", "preset=smoke", "stages=1v1"]) == 2
        err = capsys.readouterr().err.strip()
        assert f"{str(summary)!r} is not a curriculum's summary: {needle}" in err and "\n" not in err
        assert summary.read_text() == text


def test_select_names_a_snapshot_that_is_not_a_training_snapshot(tmp_path, capsys):
    """A policy file under snapshots/ without the run's meta (num_learners, env_steps), and a file
    that is not a policy at all: one line naming the file, exit code 2."""
    from mjx_soccer.agents.policy import save_agents
    from mjx_soccer.agents.networks import NetworkConfig
    from mjx_soccer.checkpoint import write_json
    from mjx_soccer.config import to_dict

    write_json(str(tmp_path / "config.json"), to_dict(parse_overrides(["stage=1v0", "preset=smoke"])))
    snap = tmp_path / "snapshots" / "000000000008.msgpack"
    snap.parent.mkdir()
    save_agents(str(snap), {"w": np.zeros((1, 2))}, NetworkConfig(), ["agent0"], {})
    assert select.main([str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert f"'{snap}' is not a training snapshot" in err and "\n" not in err
    snap.write_bytes(b"not msgpack")
    assert select.main([str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert f"'{snap}' is not a policy file" in err and "\n" not in err
