"""The training command: the smoke run's artefacts, bad overrides, resume, and the compiled loop."""

import json
import os
import signal
import subprocess
import sys
import time

import jax
import numpy as np
import pytest

from mjx_soccer import checkpoint, train
from mjx_soccer.config import parse_overrides, to_dict

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_smoke_run_writes_every_artefact(smoke_run):
    run_dir, code = smoke_run
    assert code == 0
    files = set(os.listdir(run_dir))
    assert {"config.json", "metrics.jsonl", "checkpoints", "snapshots", "final_policy.msgpack"} <= files
    with open(os.path.join(run_dir, "config.json")) as f:
        cfg = json.load(f)
    assert cfg["num_envs"] == 8 and cfg["stage"] == "1v0" and cfg["run_dir"] == run_dir
    rows = [json.loads(line) for line in open(os.path.join(run_dir, "metrics.jsonl"))]
    assert [r["env_steps"] for r in rows] == sorted({r["env_steps"] for r in rows}) and rows[-1]["env_steps"] == 800
    assert "eval/success_rate" in rows[-1] and all(np.isfinite(r["critic_loss"]) for r in rows)
    assert rows[-1]["critic_loss"] > 0  # updates ran
    # Snapshots every 80 env steps in the last 20 % of 800 steps: at 720 and 800.
    assert sorted(os.listdir(os.path.join(run_dir, "snapshots"))) == ["000000000720.msgpack", "000000000800.msgpack"]
    params, meta = checkpoint.load_params(os.path.join(run_dir, "final_policy.msgpack"))
    assert meta["stage"] == "1v0" and meta["env_steps"] == 800 and meta["features"] == "authors"
    assert jax.tree.leaves(params)[0].shape[:2] == (1, 1)  # [seeds, learners, ...]
    assert sorted(os.listdir(os.path.join(run_dir, "checkpoints"))) == ["100", "80"]
    events = _tensorboard_scalars(os.path.join(run_dir, "tensorboard"))
    assert [s for s, _ in events["train/critic_loss"]] == [r["env_steps"] for r in rows]
    np.testing.assert_allclose([v for _, v in events["train/critic_loss"]], [r["critic_loss"] for r in rows], rtol=1e-6)
    assert events["eval/success_rate"][-1] == (800, pytest.approx(rows[-1]["eval/success_rate"][0]))


@pytest.mark.slow
def test_a_process_other_than_the_first_writes_only_checkpoints(tmp_path, monkeypatch):
    """A multi-host run's process > 0 (train.is_primary patched): it trains and checkpoints
    alongside process 0 (orbax coordinates the checkpoints), and writes none of the run's own
    files, so that metrics, sessions, snapshots and policies are not written once per host."""
    monkeypatch.setattr(train, "is_primary", lambda: False)
    run_dir = str(tmp_path / "run")
    assert train.main(["stage=1v0", "preset=smoke", f"run_dir={run_dir}"]) == 0
    assert sorted(os.listdir(run_dir)) == ["checkpoints"]
    assert sorted(os.listdir(os.path.join(run_dir, "checkpoints"))) == ["100", "80"]


def _tensorboard_scalars(logdir: str) -> dict[str, list[tuple[int, float]]]:
    """{tag: [(step, value)]} read back from the TFRecord event files (length, crc, Event proto, crc)."""
    import struct

    from tensorboardX.proto import event_pb2

    out = {}
    for name in sorted(os.listdir(logdir)):
        with open(os.path.join(logdir, name), "rb") as f:
            data = f.read()
        pos = 0
        while pos < len(data):
            (n,) = struct.unpack("<Q", data[pos:pos + 8])
            event = event_pb2.Event.FromString(data[pos + 12:pos + 12 + n])
            pos += 12 + n + 4
            for v in event.summary.value:
                out.setdefault(v.tag, []).append((event.step, v.simple_value))
    return out


@pytest.mark.parametrize("args,needle", [
    (["colour=red"], "unknown key 'colour'"),
    (["num_envs=5e5"], "num_envs='5e5'"),
    (["stage=1v1", "opponent="], "stage=1v1 needs opponent=PATH"),
    (["stage=1v1", "opponent=shipped:3v3"], "opponent='shipped:3v3' is not allowed: one of shipped:1v0, shipped:1v1, shipped:2v2"),
    (["stage=2v2", "opponent=/no/such/run"], "opponent='/no/such/run' does not exist"),
    (["stage=3v3"], "stage='3v3'"),
    (["preset=huge"], "preset 'huge'"),
    (["control_timestep=0.033"], "control_timestep=0.033"),
    (["physics_timestep=1/0"], "physics_timestep='1/0' is not allowed: a finite number or a fraction like 1/120"),
    (["gamma=high"], "gamma='high' is not allowed: a finite number or a fraction like 1/120"),
    (["es"], "argument 'es'"),
    (["num_seeds=2", "lr_per_seed=1e-4"], "lr_per_seed=(0.0001,) is not allowed: one learning rate per seed: 2"),
    (["lr_per_seed=fast"], "lr_per_seed='fast' is not allowed: comma-separated floats like 1e-4,3e-4"),
    (["head_sizes=32,x"], "head_sizes='32,x' is not allowed: comma-separated ints like 256,256"),
    (["n_step=0"], "n_step=0 is not allowed: a positive integer"),
    (["ls_iterations=0"], "ls_iterations=0 is not allowed: a positive integer"),
    (["preset=smoke", "n_step=600"], "n_step=600 is not allowed: at most buffer_size / num_envs = 512"),
    (["head_sizes="], "head_sizes=() is not allowed: one or more positive layer sizes"),
    (["eval_control_timestep=0.033"], "eval_control_timestep=0.033 is not allowed: a whole multiple of physics_timestep=0.005"),
    (["eval_physics_timestep=0.003"],
     "eval_control_timestep=0.05 is not allowed: a whole multiple of eval_physics_timestep=0.003"),
    (["eval_physics_timestep=0"], "eval_physics_timestep=0.0 is not allowed: a positive number of seconds"),
    (["eval_physics_timestep=fine"], "eval_physics_timestep='fine' is not allowed: a finite number or a fraction"),
    (["opponent=shipped:1v0"], "opponent='shipped:1v0' is not allowed in stage=1v0: it has no opponent"),
    (["num_envs=abc", "num_envs=8"], "num_envs is given twice (num_envs='abc', num_envs='8')"),
    (["preset=smoke", "time_limit=inf"], "time_limit='inf' is not allowed: a finite number"),
    (["preset=smoke", "run_dir=" + __file__], f"cannot use {__file__!r}: a file stands where a folder goes"),
    (["preset=../configs/smoke"], "preset '../configs/smoke' is not allowed: one of ['smoke']"),  # no paths
    (["preset=1v1"], "preset '1v1' is not allowed: one of ['smoke']"),  # a stage's file: stage=1v1
    (["seed=-1"], "seed=-1 is not allowed: an integer in [0, 2**31)"),
    (["es_share=1"], "es_share=1.0 is not allowed: in (0, 1), or none (the paper's equal split)"),
    (["es=false", "es_share=0.5"], "es_share=0.5 is not allowed: none with es=false"),
    (["seed=" + "9" * 23], "seed=" + "9" * 23 + " is not allowed: an integer in [0, 2**31)"),
    (["num_envs=\u0661\u0660\u0660"], "num_envs='\u0661\u0660\u0660' is not allowed: an integer"),  # Arabic-Indic 100
    (["lr_per_seed=1e-4,nan"], "lr_per_seed='1e-4,nan' is not allowed: comma-separated floats"),
    (["buffer_size=2147483648"], "buffer_size=2147483648 is not allowed: below 2**31 transitions per player"),
    (["features=paper"], "features='paper' is not allowed: one of ('v1', 'authors')"),
    (["compute_dtype=float16"], "compute_dtype='float16' is not allowed: one of float32, bfloat16"),
    (["total_steps=100"], "total_steps=100 is not allowed: at least num_envs=1024"),
    (["num_envs=4000000"], "num_envs=4000000 is not allowed: at most buffer_size=2000000"),
    (["snapshot_fraction=0"], "snapshot_fraction=0.0 is not allowed: in (0, 1]"),
    (["es=maybe"], "es='maybe' is not allowed: true or false"),
    (["anneal_lr=1e-4"], "anneal_lr='1e-4' is not allowed: true or false"),
    (["lr_per_seed=-1e-4"], "lr_per_seed=(-0.0001,) is not allowed: non-negative numbers"),
    (["stage=1v1", "opponent=shipped:1v0@1"], "opponent='shipped:1v0@1': the index after @ must be an agent index below 1"),
    (["init_actor=opponent"], "init_actor='opponent' is not allowed: a policy spec in stage=1v0, which has no opponent"),
    (["actor_hold=-1"], "actor_hold=-1 is not allowed: a non-negative integer"),
    (["actor_anchor=0.4"], "actor_anchor=0.4 is not allowed: 0 without init_actor (the anchor is the actor the run starts from)"),
    (["init_actor=x", "actor_anchor=-1"], "actor_anchor=-1.0 is not allowed: a non-negative number"),
    (["init_actor=x", "actor_anchor=nan"], "actor_anchor='nan' is not allowed: a finite number"),
    (["actor_anchor_steps=-5"], "actor_anchor_steps=-5 is not allowed: a non-negative integer"),
    (["actor_anchor_steps=5"], "actor_anchor_steps=5 is not allowed: 0 without actor_anchor (the weight it decays)"),
    (["actor_anchor_learners=-1"], "actor_anchor_learners=-1 is not allowed: a non-negative integer"),
    (["actor_anchor_learners=1"], "actor_anchor_learners=1 is not allowed: 0 without actor_anchor (the anchor it applies)"),
    (["stage=1v1", "opponent=shipped:1v0", "init_actor=opponent", "actor_anchor=0.4", "actor_anchor_learners=2"],
     "actor_anchor_learners=2 is not allowed: at most 1, the learners of stage=1v1"),
    (["stage=1v1", "opponent=shipped:1v0", "init_actor=/no/such/run"], "init_actor='/no/such/run' does not exist"),
    (["stage=1v1", "opponent=shipped:1v0", "init_actor=opponent", "features=v1"],
     "init_actor='shipped:1v0' is not allowed: its agents were trained with features='authors', this run's learners "
     "observe features='v1'"),
    (["stage=1v1", "opponent=shipped:1v0", "init_actor=shipped:1v1", "preset=smoke"],
     "init_actor='shipped:1v1' is not allowed: an actor with head_sizes=(32, 64) cannot start one with head_sizes=(16, 16)"),
    (["stage=1v1", "opponent=shipped:1v0", "init_actor=shipped:2v2@0"],
     "init_actor='shipped:2v2@0' is not allowed: an actor for 2 opponents and 1 teammates cannot start one for 1 and 0"),
    (["stage=1v1", f"opponent={ROOT}/configs"],
     f"opponent='{ROOT}/configs' is a directory without selected.msgpack: run `python -m mjx_soccer.select"),
])
def test_bad_overrides_exit_2_with_one_line(args, needle, capsys):
    assert train.main(args) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and "\n" not in err and "Traceback" not in err


def test_distributed_without_a_cluster_is_one_line():
    r = subprocess.run([sys.executable, "-m", "mjx_soccer.train", "preset=smoke", "distributed=true"], cwd=ROOT,
                       capture_output=True, text=True, timeout=300, env=dict(os.environ, JAX_PLATFORMS="cpu"))
    assert r.returncode == 2 and r.stdout == "" and r.stderr.count("\n") == 1
    assert r.stderr.startswith("error: distributed=true is not allowed here:")


def test_a_refused_run_writes_nothing(tmp_path, capsys):
    """Settings refused once the trainer is built (devices that are not there, a state larger than
    the machine's memory: 316 GiB of buffers) leave no run behind that a corrected command would
    then refuse to resume; a broken config.json is named."""
    run_dir = tmp_path / "run"
    assert train.main(["preset=smoke", "devices=64", f"run_dir={run_dir}"]) == 2
    assert "devices=64 is not allowed" in capsys.readouterr().err and not run_dir.exists()
    assert train.main(["preset=smoke", "buffer_size=2147483646", f"run_dir={run_dir}"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: buffer_size=2147483646 is not allowed with these sizes on this machine: the run's "
                          "state needs 316.") and "\n" not in err and not run_dir.exists()
    run_dir.mkdir()
    config_path, layout_path = run_dir / "config.json", run_dir / "layout.json"
    for text, needle in (("{not json", "JSONDecodeError"), ("[1, 2]", "not a JSON object"),
                         ('{"stage": "1v0", "num_envs": "abc"}', "num_envs='abc' is not of type int"),
                         ('{"stage": "1v0", "seed": -1}', "seed=-1 is not allowed")):
        config_path.write_text(text)
        assert train.main(["preset=smoke", f"run_dir={run_dir}"]) == 2
        err = capsys.readouterr().err.strip()
        assert f"{str(config_path)!r} is not a run's config.json: " in err and needle in err and "\n" not in err
        assert config_path.read_text() == text  # nothing of it overwritten
    cfg = parse_overrides(["preset=smoke", f"run_dir={run_dir}"])
    for text, needle in (("garbage", "JSONDecodeError"), ("{}", "no 'devices' in it"), ("[1]", "TypeError"),
                         ('{"devices": 0}', "devices=0 is not a positive integer"),
                         ('{"devices": 1, "away_features": "paper"}', "away_features='paper' is not None or one of")):
        checkpoint.write_json(str(config_path), to_dict(cfg))
        layout_path.write_text(text)
        assert train.main(["preset=smoke", f"run_dir={run_dir}"]) == 2
        err = capsys.readouterr().err.strip()
        assert f"{str(layout_path)!r} is not a run's layout.json" in err and needle in err and "\n" not in err
        assert layout_path.read_text() == text


def test_a_run_resumes_only_against_an_opponent_of_the_same_observation(tmp_path, capsys):
    """layout.json records whether the opponent acts on an observation of its own (the
    checkpoint holds it then): a features=v1 1v1 run against the shipped authors agent does not
    resume against an opponent of its own features (here: a layout that says so, as a run from
    before the record has), and a layout of another value is refused, naming the file."""
    run_dir = tmp_path / "run"
    args = ["stage=1v1", "preset=smoke", "features=v1", "opponent=shipped:1v0", f"run_dir={run_dir}"]
    run_dir.mkdir()
    checkpoint.write_json(str(run_dir / "config.json"), to_dict(parse_overrides(args)))
    layout = {"devices": jax.device_count()}  # the test session's CPU devices
    checkpoint.write_json(str(run_dir / "layout.json"), layout)
    assert train.main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"error: opponent='shipped:1v0' is not allowed to resume run_dir={str(run_dir)!r}: its agents "
                   "act on features='authors', the run's opponent acted on features='v1'; resume against that opponent")
    assert json.loads((run_dir / "layout.json").read_text()) == layout  # kept
    assert not (run_dir / "checkpoints").exists()


def test_a_bad_override_from_the_shell_prints_one_line_in_all():
    """What a user sees: exit code 2 and the one line, nothing else on stdout or stderr (mujoco-mjx
    prints two notices about its optional Warp backend when imported; mjx_soccer.env drops them)."""
    r = subprocess.run([sys.executable, "-m", "mjx_soccer.train", "stage=3v3"], cwd=ROOT, capture_output=True,
                       text=True, timeout=300, env=dict(os.environ, JAX_PLATFORMS="cpu"))
    assert r.returncode == 2
    assert (r.stdout, r.stderr) == ("", "error: stage='3v3' is not allowed: one of ['1v0', '1v1', '2v2']\n")


def test_arena_options_reach_the_env():
    cfg = parse_overrides(["stage=2v2", "opponent=shipped:1v1", "control_timestep=0.1", "unroll_solver=true",
                           "reward=sparse"])
    env = cfg.env_config()
    assert (env.home, env.away, env.control_timestep, env.unroll_solver, env.reward) == (2, 2, 0.1, True, "sparse")
    assert parse_overrides(["stage=1v0"]).env_config().unroll_solver is False
    assert parse_overrides(["stage=1v0"]).env_config().ls_iterations == 2
    assert parse_overrides(["stage=1v0", "ls_iterations=4"]).env_config(control_timestep=0.05).ls_iterations == 4
    assert parse_overrides(["physics_timestep=1/120"]).env_config().n_substeps == 6  # a fraction, exactly


def test_a_frozen_opponent_of_other_features_acts_on_its_own_observation():
    """stage=1v1 features=v1 against the shipped 1v0 agent (trained with authors): the run's env
    and its evaluations keep the v1 observation for the learner and the buffers and give
    the opponent its own (EnvConfig.away_features, from the policy file); the loop's opponent
    actions are the frozen actor's on away_obs, not on the learner's observation."""
    from jax.sharding import PartitionSpec as P

    from mjx_soccer.agents.networks import init_params
    from mjx_soccer.agents.policy import team_actions
    from mjx_soccer.train import load_opponents
    from mjx_soccer.training.loop import AXIS, Trainer, _spec

    cfg = parse_overrides(["stage=1v1", "preset=smoke", "features=v1"])
    opponents, net, _, features = load_opponents(cfg)
    assert features == "authors" and load_opponents(parse_overrides(["stage=1v0"])).features is None
    trainer = Trainer(cfg, net, opponent_features=features)
    assert trainer.env.cfg.features == trainer.matches.env.cfg.features == "v1"
    assert trainer.env.cfg.away_features == trainer.matches.env.cfg.away_features == "authors"
    assert Trainer(parse_overrides(["stage=1v1", "preset=smoke"]), net).env.cfg.other_away_features is None

    def act(r):
        keys = jax.vmap(lambda k: jax.random.split(k, 3)[1])(r.key)
        return trainer._actions(r, keys, opponents), r.env.away_obs, r.env.obs

    runner = trainer.init(jax.random.PRNGKey(0))
    acts, away_obs, obs = jax.jit(lambda r: trainer._on_devices(act, (r,), (_spec(r),), (P(AXIS),) * 3))(runner)
    want = team_actions(net, opponents, away_obs, n_opponents=1, n_teammates=0)
    np.testing.assert_allclose(np.asarray(acts[..., 1:, :]), np.asarray(want), atol=1e-6)
    on_theirs = team_actions(net, opponents, obs[..., 1:, :], n_opponents=1, n_teammates=0)
    assert not np.allclose(np.asarray(want), np.asarray(on_theirs), atol=1e-3)
    # The evaluations' matches (and the selection's, built the same way) act on away_obs too.
    matches = trainer.matches
    home = jax.tree.map(lambda x: x[None, None], init_params(trainer.net, jax.random.PRNGKey(1))[0])  # [P, 1, ...]
    state = jax.jit(jax.vmap(jax.vmap(matches.env.reset)))(jax.random.split(jax.random.PRNGKey(2), (1, 3)))
    got = matches._actions(home, jax.tree.map(lambda x: x[None], opponents), state)[..., 1:, :]
    np.testing.assert_allclose(np.asarray(got), np.asarray(team_actions(net, opponents, state.away_obs, 1, 0)),
                               atol=1e-6)


def test_evaluations_play_in_the_chosen_physics_step():
    """A run trained in the 1/120 s arena with eval_physics_timestep=0.005 collects in the first and
    evaluates (Trainer.matches; the selection uses the same eval_env_config) in dm_control's step;
    by default evaluations keep the training step."""
    from mjx_soccer.training.loop import Trainer

    cfg = parse_overrides(["preset=smoke", "physics_timestep=1/120", "eval_physics_timestep=0.005"])
    trainer = Trainer(cfg)
    assert (trainer.env.cfg.n_substeps, trainer.matches.env.cfg.n_substeps) == (6, 10)
    assert trainer.matches.env.cfg.physics_timestep == 0.005 and trainer.matches.env.cfg.control_timestep == 0.05
    default = parse_overrides(["preset=smoke", "physics_timestep=1/120", "control_timestep=0.1"]).eval_env_config()
    assert (default.physics_timestep, default.control_timestep) == (pytest.approx(1 / 120), 0.05)


def test_changed_settings_refuse_to_resume(smoke_run, capsys):
    run_dir, _ = smoke_run
    assert train.main(["stage=1v0", "preset=smoke", f"run_dir={run_dir}", "gamma=0.9"]) == 2
    assert "gamma" in capsys.readouterr().err


@pytest.mark.parametrize("field", ["n_step", "flat_optimizer", "ls_iterations", "block_mass", "features"])
def test_a_run_from_before_a_setting_resumes_only_as_it_was_trained(field, smoke_run, tmp_path, capsys):
    """A config.json written before n_step (one-step buffers, no truncated flags), before
    flat_optimizer (Adam's moments per array), before ls_iterations (an arena with 4 line-search
    steps), before block_mass (MJX's dense mass matrix) or before features (the v1 observation)
    reads as config.PREDATED, not as today's default."""
    run_dir, _ = smoke_run
    with open(os.path.join(run_dir, "config.json")) as f:
        old = json.load(f)
    del old[field]  # as written before the field existed
    old["run_dir"] = str(tmp_path)
    (tmp_path / "config.json").write_text(json.dumps(old))
    assert train.main(["stage=1v0", "preset=smoke", f"run_dir={tmp_path}"]) == 2
    assert f"other settings ({field})" in capsys.readouterr().err


def _final_params(run_dir):
    return checkpoint.load_params(os.path.join(run_dir, "final_policy.msgpack"))[0]


def test_resume_gives_the_uninterrupted_result(smoke_run, tmp_path):
    full_dir, _ = smoke_run
    cfg = parse_overrides(["stage=1v0", "preset=smoke", f"run_dir={tmp_path}"])
    first = train.run(cfg, max_chunks=4, log=lambda *_: None)  # stops after iteration 40 (a checkpoint)
    assert not first["finished"] and first["iteration"] == 40
    resumed = []
    second = train.run(cfg, log=resumed.append)
    assert second["finished"] and resumed[0].startswith("resuming") and "iteration 40" in resumed[0]
    for a, b in zip(jax.tree.leaves(_final_params(full_dir)), jax.tree.leaves(_final_params(str(tmp_path)))):
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)
    rows = [json.loads(line)["env_steps"] for line in open(tmp_path / "metrics.jsonl")]
    assert rows == sorted(set(rows)) and rows[-1] == 800


@pytest.mark.slow
def test_a_run_resumes_with_lean_carry_toggled_and_gives_the_same_result(smoke_run, tmp_path):
    """lean_carry (config.RESUME_FREE) changes neither what a run computes nor what it saves: a run
    cut at iteration 40 resumes with lean_carry=true, records it, and ends where the uninterrupted
    run with the full carry ends; another changed setting is still refused."""
    full_dir, _ = smoke_run
    base = ["stage=1v0", "preset=smoke", f"run_dir={tmp_path}"]
    first = train.run(parse_overrides(base), max_chunks=4, log=lambda *_: None)
    assert not first["finished"] and first["iteration"] == 40
    second = train.run(parse_overrides(base + ["lean_carry=true"]), log=lambda *_: None)
    assert second["finished"]
    assert json.loads((tmp_path / "config.json").read_text())["lean_carry"] is True
    for a, b in zip(jax.tree.leaves(_final_params(full_dir)), jax.tree.leaves(_final_params(str(tmp_path)))):
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)
    assert train.main(base + ["lean_carry=true", "tau=0.01"]) == 2


@pytest.mark.slow
def test_killed_run_resumes_from_its_last_checkpoint(tmp_path):
    cmd = [sys.executable, "-m", "mjx_soccer.train", "stage=1v0", "preset=smoke", f"run_dir={tmp_path}"]
    env = dict(os.environ, JAX_PLATFORMS="cpu", PYTHONPATH=ROOT, XDG_CACHE_HOME=str(tmp_path / "xdg"))
    env.pop("JAX_COMPILATION_CACHE_DIR", None)  # the command's own default cache, under XDG_CACHE_HOME
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ckpt = tmp_path / "checkpoints" / "40"
    deadline = time.time() + 600
    while not ckpt.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.5)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert ckpt.exists()
    assert os.listdir(tmp_path / "xdg" / "mjx_soccer" / "jax")  # the chunk's program, for the next run to load
    log = []
    summary = train.run(parse_overrides(["stage=1v0", "preset=smoke", f"run_dir={tmp_path}"]), log=log.append)
    assert log[0].startswith("resuming") and summary["finished"]
    assert (tmp_path / "final_policy.msgpack").exists()


def test_scan_matches_a_python_loop_of_iterations():
    """train_chunk's loop over 2 iterations equals running one iteration twice.

    One-step targets: the two programs' physics differ by float noise (next_obs by up to 2e-5 in
    the second row), and with n_step=3 every first-row sample bootstraps from that row too, which
    carries the noise into the learners at 1e-4 relative (seen); n-step sampling has its own tests."""
    from mjx_soccer.training.loop import Trainer

    cfg = parse_overrides(["stage=1v0", "preset=smoke", "random_steps=8", "learning_starts=8", "n_step=1"])
    trainer = Trainer(cfg)
    a = trainer.init(jax.random.PRNGKey(5))
    for _ in range(2):
        a, _ = trainer.step(a, None)
    b, _ = trainer.train_chunk(trainer.init(jax.random.PRNGKey(5)), None, 2)
    assert int(a.iteration) == int(b.iteration) == 2
    for x, y in zip(jax.tree.leaves(a.learners), jax.tree.leaves(b.learners)):
        np.testing.assert_allclose(np.asarray(x), np.asarray(y), rtol=1e-5, atol=1e-6)
    np.testing.assert_array_equal(np.asarray(a.buffers.size), np.asarray(b.buffers.size))
    # state_bytes, which train.check_memory compares with the device's memory before a run, counts
    # what a device holds of the real runner (its matches and buffers are split over the 2 devices)
    first = trainer.mesh.devices.flat[0]
    held = lambda tree: sum(s.data.nbytes for x in jax.tree.leaves(tree) for s in x.addressable_shards  # noqa: E731
                            if s.device == first)
    assert trainer.num_devices == 2 and trainer.state_bytes() == (held(a), held(a.buffers))
    assert held(a.buffers) < sum(x.nbytes for x in jax.tree.leaves(a.buffers))


def test_a_checkpoint_written_in_the_background_holds_the_state_it_was_given(tmp_path):
    """checkpoint.save returns while the write goes on; the next chunk runs at once on the same
    arrays (on a GPU it donates them; on the CPU the host copies share their memory, so JAX keeps
    them), yet the checkpoint restores the state as it was saved, not as the chunk left it."""
    from mjx_soccer import checkpoint
    from mjx_soccer.training.loop import Trainer

    cfg = parse_overrides(["stage=1v0", "preset=smoke", "random_steps=8", "learning_starts=8", "n_step=1"])
    trainer = Trainer(cfg)
    runner, _ = trainer.train_chunk(trainer.init(jax.random.PRNGKey(5)), None, 2)
    expected = jax.tree.map(lambda x: np.array(x, copy=True), runner)
    mngr = checkpoint.manager(str(tmp_path), 2)
    checkpoint.save(mngr, 2, runner)
    after, _ = trainer.train_chunk(runner, None, 3)
    assert int(after.iteration) == 5  # the state moved on while the checkpoint was being written
    mngr.close()
    step, restored = checkpoint.restore(checkpoint.manager(str(tmp_path), 2), after)
    assert step == 2 and int(restored.iteration) == 2
    for x, y in zip(jax.tree.leaves(expected), jax.tree.leaves(restored)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))


def test_every_chunk_length_is_one_compiled_program():
    """A run's chunks of iters_per_chunk, its shorter snapshot chunks and its last remainder
    lower to the same program: the length is an argument of the loop, not a constant."""
    from mjx_soccer.training.loop import Trainer

    trainer = Trainer(parse_overrides(["stage=1v0", "preset=smoke"]))
    like = jax.eval_shape(trainer.init, jax.random.PRNGKey(0))
    texts = {trainer.train_chunk.lower(like, None, n).as_text() for n in (1, 7, 50)}
    assert len(texts) == 1


@pytest.mark.slow  # the default suite's time (about 10 min): its own programs
def test_a_chunk_compiled_ahead_runs_as_train_chunk():
    """compile_chunk_ahead compiles the chunk for init's runner while init runs; run_chunk then
    uses that program for every chunk length (train_chunk's jit never compiles) and gives what
    train_chunk gives."""
    from mjx_soccer.training.loop import Trainer

    cfg = parse_overrides(["stage=1v0", "preset=smoke", "random_steps=8", "learning_starts=8"])
    ahead = Trainer(cfg)
    ahead.compile_chunk_ahead(None)
    a = ahead.init(jax.random.PRNGKey(5))
    plain = Trainer(cfg)
    b = plain.init(jax.random.PRNGKey(5))
    for n in (2, 3):
        a, ma = ahead.run_chunk(a, None, n)
        b, mb = plain.train_chunk(b, None, n)
    assert ahead.train_chunk._cache_size() == 0 and int(a.iteration) == 5
    for x, y in zip(jax.tree.leaves((a, ma)), jax.tree.leaves((b, mb))):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))


def test_compiling_ahead_on_the_cpu_runs_in_the_calling_thread_and_keeps_errors_for_result():
    """On the CPU, _in_background runs fn at the call (jaxlib 0.10.2 crashed once loading a cached
    program in a thread there); its result, or its error, comes from the future as from a thread."""
    import threading

    from mjx_soccer.training.loop import _in_background

    if jax.default_backend() != "cpu":
        pytest.skip("the CPU's branch")
    ran_in = []
    done = _in_background("t", lambda: ran_in.append(threading.current_thread()) or 7)
    assert ran_in == [threading.current_thread()] and done.done() and done.result() == 7
    failed = _in_background("t", lambda: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        failed.result()


def test_compiling_ahead_elsewhere_runs_in_a_thread_of_its_own(monkeypatch):
    """The GPU's branch of _in_background (the backend's name patched): fn runs in a named thread
    while the caller goes on; its result and its error come from the future."""
    import threading

    from mjx_soccer.training import loop

    monkeypatch.setattr(loop.jax, "default_backend", lambda: "gpu")
    go, ran_in = threading.Event(), []

    def fn():
        go.wait(10)
        ran_in.append(threading.current_thread().name)
        return 7

    done = loop._in_background("compile-test", fn)
    assert not done.done()  # fn waits for the caller, so it cannot have run at the call
    go.set()
    assert done.result(timeout=10) == 7 and ran_in[0].startswith("compile-test")
    with pytest.raises(ZeroDivisionError):
        loop._in_background("compile-test", lambda: 1 / 0).result(timeout=10)


def test_seeds_train_side_by_side_independently():
    from mjx_soccer.training.loop import Trainer

    cfg = parse_overrides(["stage=1v0", "preset=smoke", "num_seeds=2", "random_steps=0", "learning_starts=0",
                           "lr_per_seed=0,1e-3", "n_step=1"])  # keeps the one-step path covered
    trainer = Trainer(cfg)
    r = trainer.init(jax.random.PRNGKey(0))
    critic0 = [np.asarray(x) for x in jax.tree.leaves(r.learners.critic)]
    lr_actor, lr_critic = trainer.agent.learning_rates(r.learners)
    assert np.asarray(lr_actor).tolist() == np.asarray(lr_critic).tolist() == [[0.0], [np.float32(1e-3)]]
    leaves = jax.tree.leaves(r.learners.actor)
    assert all(x.shape[:2] == (2, 1) for x in leaves)
    assert any(not np.allclose(x[0], x[1]) for x in leaves)  # per-seed initialisation
    qpos = np.asarray(r.env.data.qpos)  # [devices, seeds, matches per device, nq]
    assert not np.allclose(qpos[:, 0], qpos[:, 1])  # per-seed kick-offs
    r, m = trainer.train_chunk(r, None, 3)
    per_device = 3 * cfg.num_envs // trainer.num_devices
    assert np.asarray(r.buffers.size[:, :, 0]).tolist() == [[per_device] * 2] * trainer.num_devices
    obs = np.asarray(r.buffers.data.obs[0, :, 0, :per_device])
    assert not np.allclose(obs[0], obs[1]) and np.isfinite(float(m["critic_loss"]))
    # lr_per_seed: seed 0 (learning rate 0) keeps its critics, seed 1 moves them; without
    # anneal_lr (the default) the rates stay as set.
    for lr in trainer.agent.learning_rates(r.learners):
        assert np.asarray(lr).tolist() == [[0.0], [np.float32(1e-3)]]
    critic1 = [np.asarray(x) for x in jax.tree.leaves(r.learners.critic)]
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(critic0, critic1))
    assert all(not np.allclose(a[1], b[1]) for a, b in zip(critic0, critic1))


def test_loop_updates_the_actor_every_policy_delay_updates():
    """In the compiled loop (learners and seeds batched), the delayed actor and target step runs
    on every policy_delay-th critic update only, for all seeds at once."""
    from mjx_soccer.training.loop import Trainer

    cfg = parse_overrides(["stage=1v0", "preset=smoke", "num_seeds=2", "random_steps=0", "learning_starts=0",
                           "updates_per_iter=1", "policy_delay=2"])
    trainer = Trainer(cfg)
    r0 = trainer.init(jax.random.PRNGKey(1))
    snap = lambda r: [np.asarray(x) for x in jax.tree.leaves((r.learners.actor, r.learners.target_critic,
                                                              r.learners.critic))]  # noqa: E731
    before = snap(r0)
    r1, m1 = trainer.step(r0, None)
    after1 = snap(r1)
    r2, m2 = trainer.step(r1, None)
    after2 = snap(r2)
    n_actor = len(jax.tree.leaves((r0.learners.actor, r0.learners.target_critic)))
    assert np.asarray(r2.learners.step).tolist() == [[2], [2]]
    # Update 1: the critics move, the actor and the targets do not.
    assert all(np.array_equal(a, b) for a, b in zip(before[:n_actor], after1[:n_actor]))
    assert any(not np.allclose(a, b) for a, b in zip(before[n_actor:], after1[n_actor:]))
    assert float(m1["actor_loss"]) == 0.0
    # Update 2: the actor and targets of both seeds move.
    for a, b in zip(after1[:n_actor], after2[:n_actor]):
        assert all(not np.allclose(a[s], b[s]) for s in range(2))
    assert float(m2["actor_loss"]) != 0.0


def test_anneal_lr_steps_each_iteration_at_its_rate():
    """anneal_lr over a run of two iterations: the first updates at the full rates, the second at
    half of them, before its updates. The same two iterations without annealing, the rates halved
    by hand between them, give the same learners."""
    from mjx_soccer.agents.td3 import TD3
    from mjx_soccer.training.loop import Trainer

    args = ["stage=1v0", "preset=smoke", "random_steps=0", "learning_starts=0", "updates_per_iter=2",
            "critic_lr=1e-3", "total_steps=16"]  # 8 matches: num_iters=2
    annealed, plain = Trainer(parse_overrides(args + ["anneal_lr=true"])), Trainer(parse_overrides(args))
    r0 = annealed.init(jax.random.PRNGKey(2))
    a1, _ = annealed.step(r0, None)
    assert [np.asarray(x).tolist() for x in TD3.learning_rates(a1.learners)] == [[[np.float32(3e-4)]], [[np.float32(1e-3)]]]
    a2, _ = annealed.step(a1, None)
    assert [np.asarray(x).tolist() for x in TD3.learning_rates(a2.learners)] == [[[np.float32(1.5e-4)]], [[np.float32(5e-4)]]]
    p1, _ = plain.step(r0, None)
    p2, _ = plain.step(p1.replace(learners=TD3.with_learning_rates(p1.learners, 1.5e-4, 5e-4)), None)
    for a, b in zip(jax.tree.leaves((a2.learners.actor, a2.learners.critic)), jax.tree.leaves((p2.learners.actor, p2.learners.critic))):
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-5, atol=1e-7)
    moved = [not np.allclose(a, b) for a, b in zip(jax.tree.leaves(a1.learners.critic), jax.tree.leaves(a2.learners.critic))]
    assert any(moved)  # the second iteration's updates ran


def test_init_actor_starts_every_seed_s_learners_and_actor_hold_keeps_them_while_the_critics_learn():
    """Trainer.init(start=team): every seed's learner and its target actor are transfer_actor of the
    agent, the heads it lacks from that seed's own fresh actor (so the seeds differ there only);
    the critics are the fresh run's. actor_hold=16 at 8 matches: the first two iterations step the
    critics at the actor's rate 0, the third moves the actor."""
    from mjx_soccer.agents.networks import NetworkConfig, init_params
    from mjx_soccer.agents.policy import Team
    from mjx_soccer.agents.td3 import TD3
    from mjx_soccer.agents.transfer import transfer_actor
    from mjx_soccer.training.loop import Trainer

    cfg = parse_overrides(["stage=1v1", "preset=smoke", "num_seeds=2", "random_steps=0", "learning_starts=0",
                           "updates_per_iter=2", "policy_delay=1", "actor_hold=16"])
    trainer = Trainer(cfg)
    solo = NetworkConfig(head_sizes=cfg.head_sizes, trunk_sizes=cfg.trunk_sizes)
    agent = jax.tree.map(lambda x: x[None], init_params(solo, jax.random.PRNGKey(7))[0])
    key = jax.random.PRNGKey(2)
    plain, r0 = trainer.init(key), trainer.init(key, start=Team(agent, solo, ["a"], cfg.features))
    leaves = lambda t: [np.asarray(x) for x in jax.tree.leaves(t)]  # noqa: E731
    for s in range(2):
        one = lambda t, s=s: jax.tree.map(lambda x: x[s, 0], t)  # noqa: E731
        want = transfer_actor(jax.tree.map(lambda x: x[0], agent), solo, trainer.net, one(plain.learners.actor))
        for got in (one(r0.learners.actor), one(r0.learners.target_actor)):
            jax.tree.map(np.testing.assert_array_equal, got, want)
    heads = r0.learners.actor["body"]["opponent_heads"]["kernel_0"]
    assert not np.allclose(heads[0], heads[1])  # each seed's own fresh head
    jax.tree.map(np.testing.assert_array_equal, r0.learners.critic, plain.learners.critic)
    opponents = jax.tree.map(lambda x: x[:1], agent)
    r1, _ = trainer.step(r0, opponents)
    r2, _ = trainer.step(r1, opponents)
    assert np.asarray(TD3.learning_rates(r2.learners)[0]).tolist() == [[0.0], [0.0]]
    assert all(np.array_equal(a, b) for a, b in zip(leaves(r0.learners.actor), leaves(r2.learners.actor)))
    assert any(not np.allclose(a, b) for a, b in zip(leaves(r0.learners.critic), leaves(r2.learners.critic)))
    r3, _ = trainer.step(r2, opponents)
    assert np.asarray(TD3.learning_rates(r3.learners)[0]).tolist() == [[np.float32(cfg.actor_lr)]] * 2
    assert any(not np.allclose(a, b) for a, b in zip(leaves(r2.learners.actor), leaves(r3.learners.actor)))


def test_actor_anchor_keeps_the_started_actor_as_every_learner_s_frozen_anchor():
    """actor_anchor with init_actor: every learner's anchor is the actor it started from, unchanged
    by the updates; the chunk reports anchor_gap, the mean square between the two actors' actions
    on the actor steps' batches (0 before the actor moves, above 0 after); the weight decays linearly
    to 0 at actor_anchor_steps, and the loop's updates step with it: on an anchor moved off the
    actor, past actor_anchor_steps they step as an unanchored run's, before it otherwise. Without
    actor_anchor the learners carry no anchor."""
    from mjx_soccer.agents.networks import NetworkConfig, init_params
    from mjx_soccer.agents.policy import Team
    from mjx_soccer.training.loop import Trainer

    args = ["stage=1v1", "preset=smoke", "random_steps=0", "learning_starts=0", "updates_per_iter=1",
            "policy_delay=1", "init_actor=x"]
    cfg = parse_overrides(args + ["actor_anchor=0.4", "actor_anchor_steps=32"])
    trainer = Trainer(cfg)
    solo = NetworkConfig(head_sizes=cfg.head_sizes, trunk_sizes=cfg.trunk_sizes)
    agent = jax.tree.map(lambda x: x[None], init_params(solo, jax.random.PRNGKey(7))[0])
    r0 = trainer.init(jax.random.PRNGKey(2), start=Team(agent, solo, ["a"], cfg.features))
    jax.tree.map(np.testing.assert_array_equal, r0.learners.anchor, r0.learners.actor)
    opponents = jax.tree.map(lambda x: x[:1], agent)
    r1, m1 = trainer.step(r0, opponents)
    r2, m2 = trainer.step(r1, opponents)
    assert float(m1["anchor_gap"]) == 0.0 < float(m2["anchor_gap"])  # the first actor step starts at the anchor
    jax.tree.map(np.testing.assert_array_equal, r2.learners.anchor, r0.learners.actor)
    weights = [float(trainer.anchor_weight(jax.numpy.int32(i))) for i in (0, 2, 4, 9)]  # 8 matches: 4 iterations
    assert weights == pytest.approx([0.4, 0.2, 0.0, 0.0])
    plain = Trainer(parse_overrides(args))
    assert plain.init(jax.random.PRNGKey(2)).learners.anchor is None
    r = _fill_buffers(r0, jax.random.PRNGKey(3)).replace(iteration=jax.numpy.int32(4))  # weight 0
    r = r.replace(learners=r.learners.replace(anchor=jax.tree.map(lambda x: x + 0.05, r.learners.actor)))
    updates = jax.jit(trainer.updates)
    late, m_late = updates(r)
    early, _ = updates(r.replace(iteration=jax.numpy.int32(0)))  # weight 0.4
    unanchored, m_plain = jax.jit(plain.updates)(r.replace(learners=r.learners.replace(anchor=None)))
    for a, b in zip(jax.tree.leaves(late.actor), jax.tree.leaves(unanchored.actor)):
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-5, atol=1e-7)
    assert any(not np.allclose(a, b) for a, b in zip(jax.tree.leaves(late.actor), jax.tree.leaves(early.actor)))
    assert float(m_late["anchor_gap"]) > 0 and "anchor_gap" not in m_plain


def test_actor_anchor_learners_holds_the_first_learners_and_frees_the_others():
    """actor_anchor_learners=1 in 2v2: on anchors moved off the actors, the first learner steps as
    the learners of a run with the anchor on both do, its teammate as a run without the anchor,
    with or without the lax.cond on the step count; anchor_gap is the held learner's alone."""
    from mjx_soccer.training.loop import Trainer

    args = ["stage=2v2", "opponent=shipped:1v1", "preset=smoke", "random_steps=0", "learning_starts=0",
            "updates_per_iter=1", "policy_delay=1", "init_actor=x"]
    one = Trainer(parse_overrides(args + ["actor_anchor=0.4", "actor_anchor_learners=1"]))
    both = Trainer(parse_overrides(args + ["actor_anchor=0.4"]))
    plain = Trainer(parse_overrides(args))
    assert one.anchor_mask.tolist() == [1.0, 0.0] and both.anchor_mask.tolist() == [1.0, 1.0]
    r = _fill_buffers(one.init(jax.random.PRNGKey(2)), jax.random.PRNGKey(3))
    r = r.replace(learners=r.learners.replace(anchor=jax.tree.map(lambda x: x + 0.05, r.learners.actor)))
    held, m = jax.jit(one.updates)(r)
    anchored, _ = jax.jit(both.updates)(r)
    free, _ = jax.jit(plain.updates)(r.replace(learners=r.learners.replace(anchor=None)))
    assert float(m["anchor_gap"]) > 0
    learner = lambda state, i: [np.asarray(x[:, i]) for x in jax.tree.leaves(state.actor)]  # noqa: E731 (seeds, learners, ...)
    for want, (got_i, other, i) in [(anchored, (held, free, 0)), (free, (held, anchored, 1))]:
        for a, b, c in zip(learner(got_i, i), learner(want, i), learner(other, i)):
            np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-7)
        assert any(not np.allclose(a, c) for a, c in zip(learner(got_i, i), learner(other, i)))
    by_cond, _ = jax.jit(lambda r: one.updates(r, False))(r)
    for a, b in zip(jax.tree.leaves(by_cond.actor), jax.tree.leaves(held.actor)):
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-5, atol=1e-7)
    # the teammate at its anchor: the all-anchored run's gap is half the held learner's
    at_anchor = jax.tree.map(lambda a, x: a.at[:, 1].set(x[:, 1]), r.learners.anchor, r.learners.actor)
    _, m_both = jax.jit(both.updates)(r.replace(learners=r.learners.replace(anchor=at_anchor)))
    assert float(m["anchor_gap"]) == pytest.approx(2 * float(m_both["anchor_gap"]), rel=1e-5)


@pytest.mark.slow
def test_a_1v1_run_starts_from_a_1v0_agent_with_init_actor(smoke_run, tmp_path):
    """train stage=1v1 init_actor=FILE (the smoke 1v0 agent), the actor held for the whole run: its
    final policy is that agent carried over (transfer_actor, the opponent head the seed's own fresh
    one), although the critics learnt. Only a fresh run reads the file: the finished run, run
    again without it, resumes from its checkpoint (with actor_anchor, its anchor too)."""
    import shutil

    from mjx_soccer.agents.policy import net_from_meta
    from mjx_soccer.agents.transfer import transfer_actor
    from mjx_soccer.training.loop import Trainer

    agent = str(tmp_path / "agent.msgpack")
    shutil.copy(os.path.join(smoke_run[0], "final_policy.msgpack"), agent)
    run_dir = str(tmp_path / "run")
    args = ["stage=1v1", "preset=smoke", f"opponent={smoke_run[0]}/final_policy.msgpack", f"init_actor={agent}",
            "actor_hold=800", "actor_anchor=0.4", f"run_dir={run_dir}"]
    assert train.main(args) == 0
    final, _ = checkpoint.load_params(os.path.join(run_dir, "final_policy.msgpack"))
    cfg = parse_overrides(args)
    trainer = Trainer(cfg)
    fresh = jax.tree.map(lambda x: x[0, 0], trainer.init(jax.random.PRNGKey(cfg.seed)).learners.actor)
    src, meta = checkpoint.load_params(agent)
    want = transfer_actor(jax.tree.map(lambda x: x[0, 0], src), net_from_meta(meta), trainer.net, fresh)
    jax.tree.map(lambda a, b: np.testing.assert_allclose(np.asarray(a)[0, 0], np.asarray(b), atol=1e-7), final, want)
    rows = [json.loads(line) for line in open(os.path.join(run_dir, "metrics.jsonl"))]
    assert rows[-1]["critic_loss"] > 0 and rows[-1]["env_steps"] == 800
    fresh_runner = trainer.init(jax.random.PRNGKey(cfg.seed))  # its anchor: the fresh actor
    _, restored = checkpoint.restore(checkpoint.manager(os.path.join(run_dir, "checkpoints"), 2), fresh_runner)
    jax.tree.map(lambda a, b: np.testing.assert_allclose(np.asarray(a)[0, 0], np.asarray(b), atol=1e-7),
                 restored.learners.anchor, want)
    assert any(not np.allclose(np.asarray(a), np.asarray(b)) for a, b in
               zip(jax.tree.leaves(restored.learners.anchor), jax.tree.leaves(fresh_runner.learners.anchor)))
    os.remove(agent)
    assert train.main(args) == 0


def test_the_warm_up_and_the_updates_keep_their_schedule_past_2_31_env_steps():
    """Iteration 2**28 + 1 at 8 matches is past 2**31 env steps, where iteration * num_envs wraps
    in int32: the iteration still acts on the policy (random_steps is long past: the learners'
    actions are the policy's plus noise of 0.1 around near-zero initial actions) and updates
    (learning_starts long past), and actor_hold, long past too, holds nothing."""
    from mjx_soccer.training.loop import Trainer

    cfg = parse_overrides(["stage=1v0", "preset=smoke", "updates_per_iter=2", "policy_delay=1", "actor_hold=16"])
    trainer = Trainer(cfg)
    r0 = trainer.init(jax.random.PRNGKey(1))
    late = r0.replace(iteration=jax.numpy.asarray(2**28 + 1, jax.numpy.int32))
    r1, metrics = trainer.step(late, None)
    written = np.asarray(r1.buffers.data.action)[:, 0, 0, :trainer.local_envs]  # [devices, seeds, players, slots]
    assert np.asarray(r1.buffers.size).tolist() == [[[trainer.local_envs]]] * trainer.num_devices
    assert np.abs(written).max() < 0.6  # not uniform in [-1, 1]
    assert float(metrics["critic_loss"]) > 0  # the updates ran (before learning_starts: 0)
    moved = [not np.allclose(a, b) for a, b in zip(jax.tree.leaves(late.learners.actor), jax.tree.leaves(r1.learners.actor))]
    assert any(moved)  # and stepped the actor


def test_stagger_starts_spreads_the_first_time_limits_and_keeps_the_kick_offs():
    from mjx_soccer.training.loop import Trainer

    runners = {}
    for stagger in ("true", "false"):
        cfg = parse_overrides(["stage=1v0", "preset=smoke", "num_envs=64", f"stagger_starts={stagger}"])
        runners[stagger] = Trainer(cfg).init(jax.random.PRNGKey(0))
    limit = Trainer(cfg).env.cfg.max_episode_steps  # smoke: 2 s at 0.05 s
    t = np.asarray(runners["true"].env.t).reshape(-1)
    assert limit == 40 and t.min() >= 0 and t.max() < limit and len(set(t.tolist())) > 20
    assert not np.asarray(runners["false"].env.t).any()
    np.testing.assert_array_equal(np.asarray(runners["true"].env.data.qpos), np.asarray(runners["false"].env.data.qpos))


def _fill_buffers(runner, key, slots: int = 100, **fields):
    """runner with every buffer (devices, seeds, players) given `slots` random transitions through
    replay.add; fields: a transition field's value as a function of its shape instead."""
    from mjx_soccer.agents import replay

    data = runner.buffers.data
    shape = lambda x: data.obs.shape[:3] + (slots,) + x.shape[4:]  # noqa: E731
    k = jax.random.split(key, 6)
    random = dict(obs=lambda sh: jax.random.uniform(k[0], sh, minval=-1.0),
                  action=lambda sh: jax.random.uniform(k[1], sh, minval=-1.0),
                  reward=lambda sh: jax.random.normal(k[2], sh),
                  next_obs=lambda sh: jax.random.uniform(k[3], sh, minval=-1.0),
                  terminated=lambda sh: jax.random.bernoulli(k[4], 0.1, sh),
                  truncated=lambda sh: jax.random.bernoulli(k[5], 0.1, sh))
    trans = data._replace(**{name: {**random, **fields}[name](shape(getattr(data, name)))
                             for name in random if getattr(data, name) is not None})
    return runner.replace(buffers=jax.vmap(jax.vmap(jax.vmap(replay.add)))(runner.buffers, trans))


@pytest.mark.slow  # the default suite's time (about 10 min): its own programs
@pytest.mark.parametrize("anchor", [[], ["init_actor=x", "actor_anchor=0.4"]], ids=["plain", "anchored"])
def test_grouped_updates_compute_what_the_cond_on_the_step_count_does(anchor):
    """When policy_delay divides updates_per_iter the loop's updates run as groups of critic
    steps and one actor step, without a lax.cond; the learners come out as the cond path's (1v1,
    so the batches mix both buffers under ES, two seeds, 3-step targets; also with an anchor
    moved off the actors, and its anchor_gap)."""
    from mjx_soccer.training.loop import Trainer

    cfg = parse_overrides(["stage=1v1", "preset=smoke", "num_seeds=2", "updates_per_iter=4", "policy_delay=2",
                           "n_step=3"] + anchor)
    trainer = Trainer(cfg)
    r = _fill_buffers(trainer.init(jax.random.PRNGKey(2)), jax.random.PRNGKey(3))
    if anchor:
        r = r.replace(learners=r.learners.replace(anchor=jax.tree.map(lambda x: x + 0.05, r.learners.actor)))

    def fn(grouped):
        return lambda rr: trainer.updates(rr, grouped)

    # The default takes the grouped path: no cond in its program, one in the other's.
    assert "cond[" not in str(jax.make_jaxpr(fn(None))(r)) and "cond[" in str(jax.make_jaxpr(fn(False))(r))
    (grouped, m_g), (cond, m_c) = jax.jit(fn(True))(r), jax.jit(fn(False))(r)
    assert np.asarray(grouped.step).tolist() == np.asarray(cond.step).tolist() == [[4], [4]]  # [seeds, learners]
    for a, b in zip(jax.tree.leaves(grouped), jax.tree.leaves(cond)):
        np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-5, atol=1e-6)
    moved = [not np.allclose(a, b) for a, b in zip(jax.tree.leaves(grouped.actor), jax.tree.leaves(r.learners.actor))]
    assert all(moved)
    for k in ("critic_loss", "actor_loss", "q") + (("anchor_gap",) if anchor else ()):
        assert float(m_g[k]) == pytest.approx(float(m_c[k]), rel=1e-5) and float(m_g[k]) != 0.0


def test_es_share_sets_the_opponents_part_of_every_batch():
    """es_share reaches the loop's batches: the learner's buffer holds reward 0, the opponent's
    reward 30, every transition terminal, so the first critic losses are about the share of
    opponent transitions times 30^2 (a fresh critic's Q is near 0): 3/4 against the paper's 1/2."""
    from mjx_soccer.training.loop import Trainer

    def reward(shape):  # [devices, seeds, players, slots]: 0 for the learner (player 0), 30 for the opponent
        return jax.numpy.where(jax.numpy.arange(shape[2]).reshape(1, 1, -1, 1) == 0, 0.0, 30.0) * jax.numpy.ones(shape)

    losses = {}
    for share in ("none", "0.75"):
        cfg = parse_overrides(["stage=1v1", "preset=smoke", "updates_per_iter=2", "policy_delay=2", "n_step=1",
                               f"es_share={share}"])
        trainer = Trainer(cfg)
        r = _fill_buffers(trainer.init(jax.random.PRNGKey(2)), jax.random.PRNGKey(3), reward=reward,
                          terminated=lambda shape: jax.numpy.ones(shape, bool))
        _, metrics = jax.jit(trainer.updates)(r)
        losses[share] = float(metrics["critic_loss"])
    assert losses["0.75"] / losses["none"] == pytest.approx(1.5, rel=0.02), losses


def test_commands_keep_a_compile_cache_set_already():
    """The commands turn on a persistent compile cache (the killed-run test sees the default one
    filled) but keep one configured before them, here the test session's."""
    from mjx_soccer.runtime import configure_compile_cache

    before = jax.config.jax_compilation_cache_dir
    assert before and configure_compile_cache() == before == jax.config.jax_compilation_cache_dir


def test_compile_cache_default_place_and_an_unwritable_home(tmp_path):
    code = "from mjx_soccer.runtime import configure_compile_cache as c; print(c())"
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    out = []
    for xdg in (tmp_path / "xdg", blocker):  # a cache home under a file cannot be created
        env = dict(os.environ, XDG_CACHE_HOME=str(xdg), PYTHONPATH=ROOT, JAX_PLATFORMS="cpu")
        env.pop("JAX_COMPILATION_CACHE_DIR", None)
        proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stderr[-2000:]
        out.append(proc.stdout.strip().splitlines()[-1])
    assert out == [str(tmp_path / "xdg" / "mjx_soccer" / "jax"), "None"]
    assert (tmp_path / "xdg" / "mjx_soccer" / "jax").is_dir()
