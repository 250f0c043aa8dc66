"""The benchmarks: the training profile's trace arithmetic (no compilation), and every benchmark
run at tiny sizes on this CPU, its table printed with finite, positive figures (slow)."""

import gzip
import json
import os
import re
import sys
import zipfile

import jax
import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from benchmarks import env_profile, env_sps, kickoff_races, parity_table, payoff_sps, slim_mujoco_wheel, train_profile, train_sps  # noqa: E402
from mjx_soccer.env import EnvConfig  # noqa: E402


def _write_trace(root, events):
    d = os.path.join(root, "plugins", "profile", "2026_12_13_00_00_00")
    os.makedirs(d)
    with gzip.open(os.path.join(d, "host.trace.json.gz"), "wt") as f:
        json.dump({"traceEvents": events}, f)


def test_trace_summary_reads_the_busiest_gpu_stream(tmp_path):
    meta = [{"ph": "M", "pid": 1, "name": "process_name", "args": {"name": "/host:CPU"}},
            {"ph": "M", "pid": 2, "name": "process_name", "args": {"name": "/device:GPU:0"}},
            {"ph": "M", "pid": 1, "tid": 10, "name": "thread_name", "args": {"name": "python"}},
            {"ph": "M", "pid": 2, "tid": 7, "name": "thread_name", "args": {"name": "Stream #7(Compute)"}},
            {"ph": "M", "pid": 2, "tid": 8, "name": "thread_name", "args": {"name": "Stream #8(MemcpyH2D)"}}]
    kernels = [("gemm", 0, 30), ("loop_fusion", 40, 5), ("gemm", 50, 30), ("loop_fusion", 90, 10)]
    events = meta + [{"ph": "X", "pid": 2, "tid": 7, "ts": ts, "dur": dur, "name": n} for n, ts, dur in kernels]
    events += [{"ph": "X", "pid": 2, "tid": 8, "ts": 0, "dur": 1, "name": "copy"}]
    # A host thread has more events than any GPU stream: it must not be the one read.
    events += [{"ph": "M", "pid": 1, "tid": 11, "name": "thread_name", "args": {"name": "tf_XLAEigen"}}]
    events += [{"ph": "X", "pid": 1, "tid": 11, "ts": 10 * i, "dur": 5, "name": "host work"} for i in range(9)]
    events += [{"ph": "X", "pid": 1, "tid": 10, "ts": 0, "dur": 500, "name": "PjitFunction(chunk)"}]
    _write_trace(tmp_path, events)
    r = train_profile.summarize_trace(str(tmp_path), top=5)
    assert r["stream"] == "/device:GPU:0 / Stream #7(Compute)"
    assert r["kernels"] == 4 and r["busy_ms"] * 1e3 == 75 and r["span_ms"] * 1e3 == 100
    assert abs(r["idle_share"] - 0.25) < 1e-9
    assert [(k["name"], k["calls"], round(k["total_ms"] * 1e3)) for k in r["top"]] == [("gemm", 2, 60),
                                                                                        ("loop_fusion", 2, 15)]


def test_trace_summary_counts_nested_cpu_events_once(tmp_path):
    meta = [{"ph": "M", "pid": 1, "name": "process_name", "args": {"name": "/host:CPU"}},
            {"ph": "M", "pid": 1, "tid": 3, "name": "thread_name", "args": {"name": "XLAEigen"}}]
    nested = [("while", 0, 100), ("fusion.1", 10, 20), ("fusion.2", 40, 20), ("fusion.3", 120, 10)]
    _write_trace(tmp_path, meta + [{"ph": "X", "pid": 1, "tid": 3, "ts": ts, "dur": d, "name": n} for n, ts, d in nested])
    r = train_profile.summarize_trace(str(tmp_path), top=5)
    assert [k["name"] for k in r["top"]] == ["fusion.1", "fusion.2", "fusion.3"]  # the enclosing loop is dropped
    assert r["busy_ms"] * 1e3 == 50 and r["span_ms"] * 1e3 == 120
    assert train_profile._union_us([(0, 10), (5, 20), (30, 40)]) == 30


def test_trace_summary_without_a_trace(tmp_path):
    assert "no *.trace.json.gz" in train_profile.summarize_trace(str(tmp_path), top=5)["error"]


def _table_row(out: str, first_cell: str) -> list[str]:
    rows = [line.split() for line in out.splitlines() if line.split()[:1] == [first_cell]]
    assert rows, out
    return rows[-1]


def _number(cell: str) -> float:
    return float(cell.replace(",", "").rstrip("%x"))


@pytest.mark.slow
def test_the_cost_table_counts_every_solver_iteration_and_line_search_step():
    """XLA's cost analysis counts a loop's body once: written out (count_every_iteration and the
    unrolled solver), the solver's bytes grow, and the physics step's values stay the same."""
    from mjx_soccer.env import make, physics

    env = make(1, 1)
    cfg = env.cfg
    state = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(0), 2))
    models = jax.vmap(env.match_model)(state.pitch)
    looped = dict((n, b) for n, b, _ in env_profile.stage_costs(env_profile.stages(cfg)[-2:-1], models, state.data))
    with env_profile.count_every_iteration():
        written = dict((n, b) for n, b, _ in env_profile.stage_costs(env_profile.stages(cfg, unroll_solver=True)[-2:-1],
                                                                     models, state.data))
        out = jax.jit(jax.vmap(lambda m, d: physics.step(m, d, True, cfg.block_mass)))(models, state.data)
    ref = jax.jit(jax.vmap(lambda m, d: physics.step(m, d, False, cfg.block_mass)))(models, state.data)
    np.testing.assert_allclose(np.asarray(out.qvel), np.asarray(ref.qvel), rtol=1e-5, atol=1e-6)
    # 3 iterations of 2 line-search steps each against one of one, less the start both count
    assert written["solver"] > 1.5 * looped["solver"], (written, looped)


@pytest.mark.slow
def test_env_sps_runs_at_tiny_sizes_with_an_against_arena(tmp_path):
    assert env_sps.main(["--scenarios", "1v1", "--batch-sizes", "4", "--steps", "5", "--repeats", "1",
                         "--dm-control-steps", "0", "--json", str(tmp_path / "env.jsonl"),
                         "--against", "nearest_contacts=false,ls_iterations=4"]) == 0
    first, other = [json.loads(line) for line in (tmp_path / "env.jsonl").read_text().splitlines()[-2:]]
    assert first["scenario"] == "1v1" and first["batch"] == 4 and first["match_sps"] > 0 and first["x_first"] == 1.0
    assert other["against"] == "nearest_contacts=False,ls_iterations=4" and other["ls_iterations"] == 4
    assert other["x_first"] == other["match_sps"] / first["match_sps"]


@pytest.mark.slow
def test_env_profile_times_every_stage_and_costs_its_bytes(capsys):
    assert env_profile.main(["--scenario", "1v0", "--batch", "4", "--iters", "2", "--repeats", "1", "--cost"]) == 0
    out, cost = capsys.readouterr().out.split("XLA's cost analysis")
    # Each stage's row and their sum (us per physics step per 1k matches, differences of timings:
    # at this size, on a loaded machine, any of them may come out negative (CI, 2026-12-21: the
    # sum at -376,759 while another test process shared the two cores), so only finite), then
    # env.step's rate, a count over a time, which cannot.
    names = {name for name, _ in env_profile.stages(EnvConfig())}
    stages = {line.rsplit(None, 2)[0].strip(): line.split() for line in out.splitlines()
              if line.strip().startswith(tuple(names))}
    assert set(stages) == names, out
    assert all(np.isfinite(_number(row[-2])) for row in stages.values()), out
    assert np.isfinite(_number(out.split("one physics step (sum)")[1].split()[0])), out
    assert _number(out.split("env.step match-steps/s")[1].split()[0]) > 0
    # --cost: XLA's bytes per match of each stage, and of the whole step, which holds the state
    kb = {line.rsplit(None, 3)[0].strip(): _number(line.split()[-3]) for line in cost.splitlines()
          if line.strip().startswith(tuple(names) + ("state and model", "one physics step"))}
    assert set(kb) == names | {"state and model", "one physics step"}, cost
    assert kb["one physics step"] > kb["state and model"] > 0 and kb["solver"] > 0, cost


TINY_TRAINING = ["--num-envs", "8", "--batch-size", "16", "--updates", "2", "--iters", "2", "--repeats", "1"]


@pytest.mark.slow
def test_train_sps_runs_at_tiny_sizes(capsys):
    assert train_sps.main(["--stages", "1v1", *TINY_TRAINING, "--buffer-size", "1000"]) == 0
    row = _table_row(capsys.readouterr().out, "1v1")
    cells = [_number(c) for c in row[1:]]  # control s, envs, batch, upd/it, reuse, compile s, env steps/s, ...
    assert cells[:5] == [0.05, 8, 16, 2, 4] and cells[5] >= 0 and all(c > 0 for c in cells[6:]), row


@pytest.mark.slow
def test_train_profile_splits_a_chunk_and_compiles_the_evaluation_with_options(capsys, tmp_path, monkeypatch):
    profile_json = str(tmp_path / "p.jsonl")
    compiled_with = []  # the options each evaluation program was compiled with
    compile_evaluate = train_profile.Trainer.compile_evaluate

    def spy(self, *args, compiler_options=None, **kwargs):
        compiled_with.append(compiler_options)
        return compile_evaluate(self, *args, compiler_options=compiler_options, **kwargs)

    monkeypatch.setattr(train_profile.Trainer, "compile_evaluate", spy)
    assert train_profile.main(["--stage", "1v0", *TINY_TRAINING, "--buffer-size", "1000", "--json", profile_json,
                               "--eval-episodes", "2", "--eval-option", "xla_gpu_autotune_level=0"]) == 0
    r = json.loads((tmp_path / "p.jsonl").read_text())
    assert all(r[k] > 0 for k in ("chunk_s", "collection_s", "updates_s", "cond_s", "critic_s", "env_sps"))
    # the evaluation, and again compiled with an XLA option (a GPU's, ignored here): the same matches
    ev, opt = r["eval"], r["eval_options"]
    assert ev["episodes"] == opt["episodes"] == 2 and all(e["compile_s"] > 0 and e["call_s"] > 0 for e in (ev, opt))
    assert 0 < ev["mean_length"] == opt["mean_length"] <= 600
    assert compiled_with == [None, {"xla_gpu_autotune_level": 0}] and opt["options"] == compiled_with[1], compiled_with
    out = capsys.readouterr().out
    assert "# evaluation with {'xla_gpu_autotune_level': 0}: 2 matches per seed" in out, out


@pytest.mark.slow
def test_payoff_sps_times_a_tiny_population(capsys):
    assert payoff_sps.main(["--agents", "3", "--episodes", "2", "--slots", "8"]) == 0
    out = capsys.readouterr().out
    row = _table_row(out, "3")  # 3 pairings of 3 agents
    assert row[1] == "2" and all(_number(c) > 0 for c in row[2:6]), out
    first = re.search(r"first call \(unordered\): ([0-9.]+) s, of which compilation: trace ([0-9.]+) s, "
                      r"lower ([0-9.]+) s, XLA ([0-9.]+) s", out)
    assert first, out
    call_s, trace_s, lower_s, xla_s = map(float, first.groups())
    # XLA's share is 0 when the persistent compile cache (conftest) already holds the program
    assert trace_s > 0 and lower_s > 0 and xla_s >= 0 and trace_s + lower_s + xla_s <= call_s + 0.1, out
    imbalance = re.search(r"2 slots per pairing; .* imbalance ([0-9.]+)", out)  # ceil(8 / 3) > 2 episodes
    assert imbalance and float(imbalance.group(1)) >= 1.0, out


@pytest.mark.slow
def test_kickoff_races_records_every_match_of_the_shipped_agent(tmp_path):
    record = tmp_path / "kickoff.json"
    assert kickoff_races.main(["shipped:1v1@0", "--matches", "6", "--json", str(record)]) == 0
    r = json.loads(record.read_text())
    m = r["matches"]
    assert len(m["gap_m"]) == 6 and sum(g["matches"] for g in r["by_gap"]) == 6 == r["all"]["matches"]
    assert all(0 < n <= 600 for n in m["length"])  # every match ends within the 30 s limit at 0.05 s
    assert not any(a and b for a, b in zip(m["scored"], m["conceded"]))  # a match ends at its first goal
    # a goal needs a touch: a match without one reaches the time limit
    assert all(t >= 0 or not (a or b) for t, a, b in zip(m["first_touch"], m["scored"], m["conceded"]))
    # goal-side is recorded exactly where the opponent touched first
    assert [g >= 0 for g in m["goal_side_at_opponent_touch"]] == [t == 1 for t in m["first_touch"]]
    assert sum(g["matches"] for g in r["by_kickoff"]) == 6 and len(m["goal_side_at_kickoff"]) == 6


def test_train_sps_times_the_env_alone_in_the_training_s_arena():
    """The env-only row plays the arena the training steps, at the paper's 0.05 s control step in
    every stage (the stage files' HCT, 0.1 s, only when named), so env-only / training compares
    like with like and rows compare with earlier ones."""
    from benchmarks.timing import bench_config
    for stage, overrides, control in (("2v2", (), 0.05), ("1v1", (), 0.05), ("2v2", ("control_timestep=0.1",), 0.1)):
        cfg = bench_config(stage, 8, 16, 2, overrides=overrides)
        arena = train_sps.training_arena(cfg)
        assert arena["control_timestep"] == control
        assert EnvConfig(home=cfg.teams[0], away=cfg.teams[1], **arena) == cfg.env_config()


def test_kickoff_races_rows_by_gap_and_first_touch():
    """Ten matches by hand: the team nearer the ball (positive gap) in the upper half."""
    gap = np.array([-5.0, -4, -3, -2, -1, 1, 2, 3, 4, 5])
    scored = np.array([0, 0, 1, 0, 1, 1, 1, 1, 0, 1], bool)
    conceded = np.array([1, 1, 0, 0, 0, 0, 0, 0, 1, 0], bool)
    first = np.array([1, 1, 0, -1, 1, 0, 0, 0, 1, 0])
    goal_side = np.array([0, 0, -1, -1, 1, -1, -1, -1, 1, -1])  # at the opponent's first touches
    start_side = np.array([0, 1, 1, 0, 1, 1, 1, 0, 0, 1], bool)  # at kick-off
    s = kickoff_races.summarise(gap, scored, conceded, first, goal_side, start_side)
    assert s["opponent_nearer"] == 0.5 and s["all"] == {"matches": 10, "scored": 0.6, "conceded": 0.3,
                                                         "time_limit": 0.1}
    assert [(r["gap_from"], r["gap_to"], r["matches"]) for r in s["by_gap"]] == [
        (-5, -4, 2), (-3, -2, 2), (-1, 1, 2), (2, 3, 2), (4, 5, 2)]
    assert [(r["scored"], r["conceded"], r["time_limit"]) for r in s["by_gap"]] == [
        (0, 1, 0), (0.5, 0, 0.5), (1, 0, 0), (1, 0, 0), (0.5, 0.5, 0)]
    touch = {r["first_touch"]: r for r in s["by_first_touch"]}
    assert (touch["team"]["matches"], touch["team"]["scored"]) == (5, 1.0)
    assert (touch["opponent"]["matches"], touch["opponent"]["scored"], touch["opponent"]["conceded"]) == (4, 0.25, 0.75)
    assert touch["none"]["matches"] == 1 and touch["none"]["time_limit"] == 1.0
    side = {r["goal_side"]: r for r in s["opponent_first_by_goal_side"]}
    assert (side["yes"]["matches"], side["yes"]["scored"], side["yes"]["conceded"]) == (2, 0.5, 0.5)
    assert (side["no"]["matches"], side["no"]["conceded"]) == (2, 1.0)
    kickoff = {(r["nearer"], r["goal_side"]): r for r in s["by_kickoff"]}
    assert [(kickoff[k]["matches"], kickoff[k]["scored"], kickoff[k]["conceded"]) for k in (
        ("opponent", "yes"), ("opponent", "no"), ("team", "yes"), ("team", "no"))] == [
        (3, 2 / 3, 1 / 3), (2, 0.0, 0.5), (3, 1.0, 0.0), (2, 0.5, 0.5)]


def test_kickoff_races_rows_of_fewer_matches_than_fifths():
    s = kickoff_races.summarise(np.array([2.0, -1.0]), np.array([True, False]), np.array([False, False]),
                                np.array([0, -1]), np.array([-1, -1]), np.array([True, True]))
    assert [(r["gap_from"], r["matches"], r["scored"]) for r in s["by_gap"]] == [(-1.0, 1, 0.0), (2.0, 1, 1.0)]
    side = {r["goal_side"]: r for r in s["opponent_first_by_goal_side"]}
    assert side["yes"] == {"goal_side": "yes", "matches": 0, "scored": None, "conceded": None, "time_limit": None}
    assert [r["matches"] for r in s["by_kickoff"]] == [1, 0, 1, 0]


@pytest.mark.parametrize("size, team, opponent, ball, gap, side", [
    (1, [(-3.0, 0.0)], [(5.0, 0.0)], (0.0, 0.0), 2.0, True),  # the team between the ball and its goal
    (1, [(4.0, 0.0)], [(-1.0, 0.0)], (0.0, 0.0), -3.0, False),  # beyond the ball, the opponent nearer
    (1, [(-9.0, 0.0)], [(0.0, 1.0)], (-6.0, 4.0), 45 ** 0.5 - 5.0, True),  # 4.3 m from its goal at x = -(16 - 2.67), the ball 8.4
    (2, [(6.0, 0.0), (-2.0, 3.0)], [(0.0, 6.0), (3.0, 4.0)], (0.0, 0.0), 5.0 - 13 ** 0.5, True),  # either player
    (2, [(6.0, 0.0), (1.0, 3.0)], [(0.0, 2.0), (3.0, 4.0)], (0.0, 0.0), 2.0 - 10 ** 0.5, False),
])
def test_kickoff_races_gap_and_goal_side_from_positions(size, team, opponent, ball, gap, side):
    """The team is home (its goal at x < 0); positions of the walkers' roots and the ball by hand."""
    cfg = EnvConfig(home=size, away=size)
    from mjx_soccer.env.arena import build_model, make_layout
    from mjx_soccer.env.obs import kinematics
    model = build_model(cfg)
    layout = make_layout(cfg, model)
    qpos = np.zeros(model.nq, np.float32)
    for i, (x, y) in enumerate(team + opponent):
        qpos[layout.root_qpos[i, :2]] = (x, y)
    qpos[layout.ball_qpos:layout.ball_qpos + 2] = ball
    pitch = np.array([16.0, 12.0], np.float32)
    k = kinematics(layout, qpos, np.zeros(model.nv, np.float32), np.zeros(model.nv, np.float32))
    assert float(kickoff_races.kickoff_gap(k, size)) == pytest.approx(gap, abs=1e-5)
    assert bool(kickoff_races.goal_side(k, size, pitch)) is side


def test_kickoff_races_checks_the_json_folder_before_playing(tmp_path, capsys):
    assert kickoff_races.main(["shipped:1v1@0", "--json", str(tmp_path / "no" / "such" / "k.json")]) == 2
    err = capsys.readouterr().err
    assert "is not a writable directory" in err and err.count("\n") == 1, err


def test_kickoff_races_names_a_team_that_is_not_a_policy(capsys):
    assert kickoff_races.main(["/no/such/run"]) == 2
    err = capsys.readouterr().err
    assert "/no/such/run" in err and err.count("\n") == 1 and "Traceback" not in err, err


def test_env_sps_names_a_bad_arena_option(capsys):
    assert env_sps.main(["--against", "ls_iterations=2,colour=red", "--dm-control-steps", "0"]) == 2
    err = capsys.readouterr().err
    assert "env option 'colour' is not allowed" in err and "\n" == err[-1] and err.count("\n") == 1


def test_payoff_sps_names_a_bad_arena_option(capsys):
    assert payoff_sps.main(["--set", "colour=red"]) == 2
    err = capsys.readouterr().err
    assert "env option 'colour' is not allowed" in err and "\n" == err[-1] and err.count("\n") == 1


@pytest.mark.parametrize("main, args, needle", [
    (env_sps.main, ["--scenarios", "1v1", "--control-timestep", "0.033"], "control_timestep=0.033 is not allowed"),
    (env_sps.main, ["--set", "home=3"], "env option 'home' is not allowed here: the team sizes come from the scenario"),
    (env_sps.main, ["--scenarios", "1v1", "--against", "cone=round"], "cone='round' is not allowed"),
    (train_sps.main, ["--stages", "1v0,3v3"], "stage='3v3' is not allowed"),
    (train_sps.main, ["--control-timestep", "0.033"], "control_timestep=0.033 is not allowed"),
    (train_sps.main, ["--batch-size", "100000000"], "batch_size"),
    (train_profile.main, ["--set", "colour=red"], "unknown key 'colour'"),
    (train_profile.main, ["--set", "num_envs=abc"], "num_envs='abc' is not allowed"),
    (train_profile.main, ["--eval-option", "xla_gpu_autotune_level=0"], "is not allowed without --eval-episodes"),
    (train_profile.main, ["--eval-episodes", "2", "--eval-option", "autotune"], "'autotune' is not allowed: XLA_OPTION=VALUE"),
    (train_profile.main, ["--eval-episodes", "2", "--eval-option", "xla_no_such_option=1"],
     "No such compile option: 'xla_no_such_option'"),
    (train_profile.main, ["--eval-episodes", "2", "--eval-option", "xla_gpu_autotune_level=high"],
     "'high' is not a valid int32 value"),
    (train_profile.main, ["--set", "devices=2", "--eval-episodes", "3"], "--eval-episodes 3 is not allowed: a multiple of the 2 devices"),
    (payoff_sps.main, ["--pool", "/no/such/pool"], "--pool '/no/such/pool' holds no *.msgpack policy files"),
    (payoff_sps.main, ["--set", "control_timestep=0.033"], "control_timestep=0.033 is not allowed"),
    (parity_table.main, ["--variant", "colour=red"], "env option 'colour' is not allowed"),
    (parity_table.main, ["--run-in-offsets", "0,abc"], "'abc'"),
    (parity_table.main, ["--c-variant", "solver=magic"], "solver='magic' is not allowed"),
    (parity_table.main, ["--c-variant", "pitch=dm_control"], "pitch='dm_control' is not allowed"),
    (parity_table.main, ["--c-variant", "block_mass=false"], "block_mass=False is not allowed: an option of MJX's step"),
    (parity_table.main, ["--c-variant", "solver=cg", "--run-in-offsets", "0"], "not allowed with --run-in-offsets"),
])
def test_benchmarks_refuse_bad_settings_in_one_line(main, args, needle, capsys):
    """Checked before anything compiles: exit code 2 and one line, no traceback."""
    assert main(args) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err, err


def test_eval_options_read_as_xla_s_types():
    assert train_profile.xla_options(["a=true", "b=False", "c=0", "d=-3", "e=FUSION,WHILE", "f=x=y"]) == {
        "a": True, "b": False, "c": 0, "d": -3, "e": "FUSION,WHILE", "f": "x=y"}


@pytest.mark.parametrize("main, args", [
    (env_sps.main, ["--batch-sizes", "1024,0"]),
    (env_sps.main, ["--steps", "-5"]),
    (env_sps.main, ["--dm-control-steps", "-1"]),
    (train_sps.main, ["--num-envs", "0"]),
    (train_profile.main, ["--iters", "0"]),
    (payoff_sps.main, ["--slots", "0"]),
    (payoff_sps.main, ["--episodes", "0"]),
])
def test_benchmark_sizes_are_positive_integers(main, args, capsys):
    with pytest.raises(SystemExit) as exit_:  # argparse: its usage, then the error line
        main(args)
    assert exit_.value.code == 2
    kind = "0 or a positive integer" if args[0] == "--dm-control-steps" else "a positive integer"
    assert f"{args[1].split(',')[-1]!r} is not allowed: {kind}" in capsys.readouterr().err


def test_payoff_sps_names_a_pool_file_that_is_not_a_policy(tmp_path, capsys):
    (tmp_path / "broken.msgpack").write_bytes(b"\x00not msgpack at all")
    assert payoff_sps.main(["--pool", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"--pool file {str(tmp_path / 'broken.msgpack')!r} is not a policy file" in err and err.count("\n") == 1


def test_payoff_sps_plays_a_pool_on_its_own_observation(tmp_path, capsys):
    """The pool's agents play on the features they were trained with (here: a copy of the shipped
    1v1 team marked v1, not the default); a pool of agents of both observations is refused in one line."""
    from types import SimpleNamespace

    from mjx_soccer.agents import policy

    params, net, meta, names = policy.load_spec("shipped:1v1")
    policy.save_agents(str(tmp_path / "a.msgpack"), params, net, names, {**meta, "features": "v1"})
    assert payoff_sps.population(SimpleNamespace(pool=str(tmp_path), agents=2))[3] == "v1" != EnvConfig.features
    policy.save_agents(str(tmp_path / "b.msgpack"), params, net, names, {**meta, "features": "authors"})
    assert payoff_sps.main(["--pool", str(tmp_path), "--agents", "2"]) == 2
    err = capsys.readouterr().err
    assert "mixes agents trained with features ['authors', 'v1']: one at a time" in err and err.count("\n") == 1


def test_slim_mujoco_wheel_leaves_out_the_studio_and_keeps_the_original(tmp_path, capsys):
    wheel = tmp_path / "whl" / "mujoco-3.17.0-cp312-cp312-manylinux_2_28_x86_64.whl"
    wheel.parent.mkdir()
    kept = {"mujoco/__init__.py": b"x = 1\n", "mujoco/mjx/io.py": b"y = 2\n"}
    dropped = {"mujoco/experimental/studio/web.wasm": b"\0" * 4096}
    record = "".join(f"{n},sha256=,1\n" for n in [*kept, *dropped]) + "mujoco-3.17.0.dist-info/RECORD,,\n"
    with zipfile.ZipFile(wheel, "w") as z:
        for name, data in {**kept, **dropped}.items():
            z.writestr(name, data)
        z.writestr("mujoco-3.17.0.dist-info/RECORD", record)
    keep = tmp_path / "full"
    slim_mujoco_wheel.main([str(wheel), "--keep", str(keep)])
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        assert names == {*kept, "mujoco-3.17.0.dist-info/RECORD"}
        assert all(z.read(n) == data for n, data in kept.items())
        assert z.read("mujoco-3.17.0.dist-info/RECORD").decode().splitlines() == [
            *(f"{n},sha256=,1" for n in kept), "mujoco-3.17.0.dist-info/RECORD,,"]
    with zipfile.ZipFile(keep / wheel.name) as z:
        assert set(z.namelist()) == {*kept, *dropped, "mujoco-3.17.0.dist-info/RECORD"}
    slim_mujoco_wheel.main([str(wheel), "--keep", str(keep)])  # a second call changes nothing
    assert "already slim" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:
        slim_mujoco_wheel.main([str(tmp_path / "full" / "other.zip")])
    assert e.value.code == 2 and "expected a mujoco-*.whl file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        slim_mujoco_wheel.main([str(tmp_path / "mujoco-0-py3-none-any.whl")])
    assert e.value.code == 2 and "no such file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:  # the original would be overwritten by its slim copy
        slim_mujoco_wheel.main([str(keep / wheel.name), "--keep", str(keep)])
    assert e.value.code == 2 and "--keep must be another folder" in capsys.readouterr().err
    (tmp_path / "mujoco-1-py3-none-any.whl").write_text("not a zip")
    with pytest.raises(SystemExit) as e:
        slim_mujoco_wheel.main([str(tmp_path / "mujoco-1-py3-none-any.whl"), "--keep", str(keep)])
    assert e.value.code == 2 and "not a wheel (zip)" in capsys.readouterr().err
    assert sorted(p.name for p in wheel.parent.iterdir()) == [wheel.name]
