"""Videos, plots and reports from real tiny runs' files."""

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from mjx_soccer import plot, report

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Runs with MUJOCO_GL=egl or osmesa in a fresh process (the test process imports mujoco with GL
# disabled).
RENDER_CHECK = r"""
import json, sys
import imageio.v2 as imageio
import numpy as np
from mjx_soccer import render
from mjx_soccer.env import make

out, source = sys.argv[1], sys.argv[2]
cfg = render.RenderConfig(format="1v1", matches=2, seconds=0.5, width=160, height=120, gif=True, out=out)
rep = render.render(source, None, cfg, log=lambda *_: None)
clips = []
for v in rep["videos"]:
    frames = imageio.mimread(v["mp4"], memtest=False)
    banner = frames[0][2:10, 60:100].reshape(-1, 3)  # the score/clock box, top centre
    clips.append({"frames": len(frames), "shape": list(frames[0].shape), "std": float(np.std(frames[0])),
                  "banner_dark": float(np.mean(banner.max(1) < 60)), "banner_bright": float(np.mean(banner.min(1) > 150))})

# Known positions: home player left, away player right, ball above the centre, on a 22 x 16.5 pitch.
env = make(1, 1)
lay = env.layout
q = env.mj_model.qpos0.copy()
q[lay.root_qpos[0, 0]], q[lay.root_qpos[0, 1]] = -8.0, -4.0
q[lay.root_qpos[1, 0]], q[lay.root_qpos[1, 1]] = 8.0, -4.0
q[lay.ball_qpos:lay.ball_qpos + 3] = (0.0, 5.0, 0.35)
painter = render.Painter(env, 320, 240, "top")
img = painter.frame(q, np.array([22.0, 16.5]))
pix = painter.project(np.array([[-8.0, -4.0, 0.5], [8.0, -4.0, 0.5], [0.0, 5.0, 0.7], [0.0, -12.0, 0.0]]))
painter.close()
colours = [img[int(round(r)) - 1:int(round(r)) + 2, int(round(c)) - 1:int(round(c)) + 2].reshape(-1, 3).mean(0).tolist()
           for c, r in pix]
# The tracking camera follows the ball: moved to the far corner, it is still near the frame's centre.
q[lay.ball_qpos:lay.ball_qpos + 3] = (15.0, -9.0, 0.35)
painter = render.Painter(env, 320, 240, "track")
img = painter.frame(q, np.array([22.0, 16.5]))
(bc, br), = painter.project(np.array([[15.0, -9.0, 0.35]]))
painter.close()
track = {"ball_px": [float(bc), float(br)],
         "ball_rgb": img[int(round(br)) - 1:int(round(br)) + 2, int(round(bc)) - 1:int(round(bc)) + 2].reshape(-1, 3).mean(0).tolist()}
painter = render.Painter(env, 1400, 1050, "top")  # larger than the arena's 1280 x 960 offscreen buffer
big = painter.frame(q, np.array([22.0, 16.5]))
painter.close()
big = {"shape": list(big.shape), "std": float(np.std(big))}
print(json.dumps({"clips": clips, "colours": colours, "track": track, "big": big, "report": rep}))
"""


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_rendered_clips_have_the_frames_size_and_colours(curriculum_run, tmp_path, backend):
    """Both headless backends: EGL (a GPU's driver, or Mesa's on a CPU machine) and OSMesa (CPU,
    the system package libosmesa6; skipped where it is not installed)."""
    import ctypes.util

    if backend == "osmesa" and not ctypes.util.find_library("OSMesa"):
        pytest.skip("libOSMesa is not installed (Debian/Ubuntu: apt-get install libosmesa6)")
    root, _, _ = curriculum_run
    env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend, JAX_PLATFORMS="cpu", PYTHONPATH=ROOT)
    proc = subprocess.run([sys.executable, "-c", RENDER_CHECK, str(tmp_path), os.path.join(root, "1v0")],
                          env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    res = json.loads(proc.stdout.strip().splitlines()[-1])
    assert [c["frames"] for c in res["clips"]] == [11, 11]  # 0.5 s at 20 frames/s, plus the kick-off
    assert all(c["shape"] == [120, 160, 3] and c["std"] > 5 for c in res["clips"])
    assert all(os.path.exists(v["gif"]) for v in res["report"]["videos"])
    assert os.path.exists(tmp_path / "render.json")
    home, away, ball, grass = res["colours"]
    assert home[2] > home[0] + 60 and home[2] > home[1] + 60  # blue
    assert away[0] > away[1] + 60 and away[0] > away[2] + 60  # red
    assert max(ball) - min(ball) < 25 and min(ball) > 90  # white under the arena's light: a neutral grey
    assert grass[1] > grass[0] + 30 and grass[1] > grass[2] + 30  # green
    assert all(c["banner_dark"] > 0.3 and c["banner_bright"] > 0.02 for c in res["clips"])  # white text on black
    (col, row), rgb = res["track"]["ball_px"], res["track"]["ball_rgb"]
    assert abs(col - 160) < 40 and abs(row - 120) < 40  # the tracked ball stays near the centre
    assert max(rgb) - min(rgb) < 25 and min(rgb) > 90
    assert res["big"]["shape"] == [1050, 1400, 3] and res["big"]["std"] > 5


@pytest.mark.slow
def test_plots_from_a_curriculum(curriculum_run, tmp_path):
    root, _, _ = curriculum_run
    written = plot.plot_dir(root, plot.PlotConfig(out=str(tmp_path)))
    names = sorted(os.path.relpath(p, tmp_path) for p in written)
    assert names == sorted(["1v0/training.png", "1v0/behaviour.png", "1v0/pareto.png", "1v0/payoff.png",
                            "1v1/training.png", "1v1/behaviour.png", "1v1/pareto.png", "1v1/payoff.png",
                            "2v2/training.png", "2v2/behaviour.png", "2v2/pareto.png", "2v2/payoff.png"])
    from PIL import Image
    for p in written:
        with Image.open(p) as im:
            assert im.size[0] > 400 and im.size[1] > 300
            assert len(np.unique(np.asarray(im.convert("L")))) > 20  # drawn, not blank


@pytest.mark.slow
def test_plot_of_an_evaluation_and_bad_paths(curriculum_run, tmp_path, capsys):
    from mjx_soccer import evaluate
    root, _, _ = curriculum_run
    final = os.path.join(root, "1v0", "final_policy.msgpack")
    out = tmp_path / "ev"
    assert evaluate.main([final, os.path.join(root, "1v0"), "episodes=2", "slots=8", f"out={out}"]) == 0
    assert plot.main([str(out)]) == 0
    assert (out / "plots" / "payoff.png").exists()
    assert plot.main([str(tmp_path / "nothing")]) == 2
    assert "not a directory" in capsys.readouterr().err


@pytest.mark.slow
def test_report_names_every_artefact(curriculum_run, tmp_path):
    root, _, _ = curriculum_run
    path = report.report(root, str(tmp_path / "report.md"))
    text = open(path).read()
    for stage in ("1v0", "1v1", "2v2"):
        assert f"## Stage {stage}" in text
        for png in ("training.png", "behaviour.png"):
            assert f"{stage}/plots/{png}" in text
    assert "1v0/plots/pareto.png" in text and "1v1/plots/payoff.png" in text
    sel = json.load(open(os.path.join(root, "1v1", "selection.json")))
    assert f"selected: {sel['selected']['name']}" in text
    held = sel["selected"]["holdout"][0]
    assert (f"{held['name']} on fresh kick-offs: success {held['success_rate']:.3f} ± {held['success_se']:.3f} over "
            f"{held['episodes']:,.0f}") in text
    assert "card: cpu (cpu)" in text
    assert report.main([str(tmp_path / "missing")]) == 2


def test_render_needs_a_format_and_writes_atomically(tmp_path):
    from mjx_soccer import render
    from mjx_soccer.checkpoint import atomic_path
    from mjx_soccer.config import ConfigError

    with pytest.raises(ConfigError, match="mp4=false is allowed only with gif=true"):
        render.RenderConfig(mp4=False)
    frames = [np.full((12, 16, 3), v, np.uint8) for v in (0, 128, 255)]
    render.write_gif(frames, str(tmp_path / "clip.gif"), fps=20.0)
    from PIL import Image
    with Image.open(tmp_path / "clip.gif") as im:
        assert im.size == (16, 12) and im.n_frames == 3
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(tmp_path / "clip.gif").st_mode & 0o777 == 0o666 & ~umask  # as open() would create it
    with pytest.raises(RuntimeError), atomic_path(str(tmp_path / "broken.gif")) as tmp:
        open(tmp, "wb").write(b"partial")
        raise RuntimeError("the writer failed")
    assert sorted(os.listdir(tmp_path)) == ["clip.gif"]  # no partial file, no temporary left behind


def test_render_without_the_gl_backend_is_one_line_exit_2():
    env = dict(os.environ, MUJOCO_GL="bogus", JAX_PLATFORMS="cpu")
    r = subprocess.run([sys.executable, "-m", "mjx_soccer.render", "runs/none"], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "MUJOCO_GL=bogus cannot load on this machine" in lines[0]


@pytest.mark.parametrize("args, needle", [
    (["/no/such/run"], "HOME '/no/such/run' does not exist: a run directory or a .msgpack policy file"),
    (["shipped:1v0", "shipped:3v3"], "AWAY 'shipped:3v3' is not allowed: one of shipped:1v0, shipped:1v1, shipped:2v2"),
    (["shipped:1v1@0", "format=1v0"], "HOME 'shipped:1v1@0': a network for 1 opponents and 0 teammates cannot play "
                                    "a match with 0 opponents and 0 teammates"),
])
def test_render_bad_sources_exit_2_naming_the_side(args, needle, capsys):
    from mjx_soccer import render

    assert render.main(args) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and "\n" not in err and "Traceback" not in err


def test_render_names_a_team_file_s_agents_where_a_side_plays_one(team_1v1, capsys):
    """A file of two 1v1 agents on a 1v1 side: refused, naming them and how to pick one."""
    from mjx_soccer import render

    assert render.main([team_1v1]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(f"HOME {team_1v1!r} holds 2 agents (seed0@7438336, seed1@8316928): a side of this match "
                        "format plays 1; pick one with @0 to @1") and "\n" not in err and "Traceback" not in err


def test_render_gives_each_team_the_observation_it_was_trained_with(tmp_path, monkeypatch):
    """A home team trained with the authors' features against an away team trained with v1: the
    match keeps each team's (EnvConfig.features and away_features), each file read once;
    self-play and 1v0 have one observation."""
    import jax

    from mjx_soccer import render
    from mjx_soccer.agents import policy

    params, net, meta, names = policy.load_spec("shipped:1v0")
    reads, load_agents = [], policy.load_agents
    monkeypatch.setattr(policy, "load_agents", lambda path: reads.append(path) or load_agents(path))
    other = str(tmp_path / "v1.msgpack")
    policy.save_agents(other, params, net, names, {**meta, "features": "v1"})
    fmt = lambda f: render.RenderConfig(format=f)  # noqa: E731
    mixed, (home, _, home_names, home_features), (away, away_net, away_names, away_features) = \
        render.match("shipped:1v0", other, fmt("1v1"))
    assert reads == [policy.resolve("shipped:1v0"), other]
    assert (mixed.features, mixed.away_features, mixed.other_away_features) == ("authors", "v1", "v1")
    assert (home_names, away_names, away_net.n_opponents) == (names, names, 0)
    assert (home_features, away_features) == ("authors", "v1")
    for x, y in zip(jax.tree.leaves(away), jax.tree.leaves(params)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    selfplay, home, away = render.match(other, None, fmt("1v1"))
    assert (selfplay.features, selfplay.other_away_features) == ("v1", None) and away is home
    assert reads[2:] == [other]
    alone, _, away = render.match(other, None, fmt("1v0"))
    assert (alone.features, alone.away_features, away.params, away.names) == ("v1", None, None, [])


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err and err.startswith("error: "), err
    return err


@pytest.mark.parametrize("files, needle", [
    ({"metrics.jsonl": '{"env_steps": 8}\n{"env_steps": 16, "wall\n'}, "metrics.jsonl' line 2 is not JSON"),
    ({"metrics.jsonl": '[1, 2]\n'}, "metrics.jsonl' line 1 is not a JSON object"),
    ({"metrics.jsonl": b'{"env_steps": 8}\n\xff\xfe\n'}, "metrics.jsonl' line 2 is not JSON"),
    ({"metrics.jsonl": '{"wall_s": 1.0}\n'}, "metrics.jsonl' row 1 has no env_steps"),
    ({"selection.json": "{}"}, "selection.json' is not a file that mjx_soccer writes: no 'pool' in it"),
    ({"payoff.json": '{"competitors": ["a", "b"]'}, "payoff.json' is not JSON"),
    ({"payoff.json": '{"competitors": ["a", "b"], "format": "1v1"}'}, "no 'payoff' in it"),
])
def test_plot_of_files_that_are_not_a_runs_is_one_line_naming_the_file(tmp_path, capsys, files, needle):
    for name, text in files.items():
        (tmp_path / name).write_bytes(text if isinstance(text, bytes) else text.encode())
    assert plot.main([str(tmp_path)]) == 2
    assert needle in _one_error_line(capsys)


@pytest.mark.parametrize("dpi", ["0", "-3", "2001"])
def test_plot_refuses_a_dpi_it_cannot_draw(tmp_path, capsys, dpi):
    assert plot.main([str(tmp_path), f"dpi={dpi}"]) == 2
    assert f"dpi={dpi} is not allowed: an integer from 1 to 2000" in _one_error_line(capsys)


FULL_CONFIG = json.dumps({"stage": "1v0", "num_seeds": 1, "total_steps": 8, "eval_episodes": 2})


@pytest.mark.parametrize("files, needle", [
    ({"config.json": "not json"}, "config.json' is not JSON"),
    ({"config.json": '{"stage": "1v0"}', "metrics.jsonl": '{"env_steps": 8}\n'},
     "config.json' is not a file that mjx_soccer writes: no 'num_seeds' in it"),
    ({"config.json": "[]"}, "config.json' is not a file that mjx_soccer writes: TypeError"),
    ({"config.json": FULL_CONFIG, "metrics.jsonl": '{"env_steps": 8}\n'},
     "metrics.jsonl' is not a file that mjx_soccer writes: no 'wall_s' in it"),
    ({"config.json": FULL_CONFIG, "sessions.jsonl": '{"device": "cpu"}\n'},
     "sessions.jsonl' is not a file that mjx_soccer writes: no 'platform' in it"),
    ({"config.json": FULL_CONFIG, "sessions.jsonl": b'\xff\xfe{}\n'}, "sessions.jsonl' line 1 is not JSON"),
])
def test_report_of_files_that_are_not_a_runs_is_one_line(tmp_path, capsys, files, needle):
    for name, text in files.items():
        (tmp_path / name).write_bytes(text if isinstance(text, bytes) else text.encode())
    assert report.main([str(tmp_path)]) == 2
    assert needle in _one_error_line(capsys)
    assert not (tmp_path / "report.md").exists()


def test_report_refuses_a_folder_as_its_file_before_the_work(tmp_path, capsys):
    (tmp_path / "config.json").write_text(FULL_CONFIG)
    (tmp_path / "out").mkdir()
    assert report.main([str(tmp_path), f"out={tmp_path / 'out'}"]) == 2
    assert f"out={str(tmp_path / 'out')!r} is not allowed: a file to write the report to (it is a folder)" in _one_error_line(capsys)
    assert os.listdir(tmp_path / "out") == []


def test_a_file_that_is_not_a_policy_is_named(tmp_path, capsys):
    from flax import serialization

    from mjx_soccer import evaluate
    from mjx_soccer.agents.policy import load_agents

    blobs = {"text.msgpack": b"hello\n", "empty.msgpack": b"", "map.msgpack": b"\x81\xa1a\x01",
             "no_arrays.msgpack": serialization.msgpack_serialize({"params": {}, "meta": "{}"}),
             "meta_list.msgpack": serialization.msgpack_serialize({"params": {"w": np.zeros((1, 2))}, "meta": "[]"})}
    for name, blob in blobs.items():
        (tmp_path / name).write_bytes(blob)
        with pytest.raises(ValueError, match=re.escape(f"'{tmp_path / name}' is not a policy file")):
            load_agents(str(tmp_path / name))
    for name in ("text.msgpack", "meta_list.msgpack"):
        assert evaluate.main([str(tmp_path / name), "shipped:1v1"]) == 2
        assert f"'{tmp_path / name}' is not a policy file" in _one_error_line(capsys)


@pytest.mark.parametrize("options, needle", [
    (dict(width=161), "width=161 is not allowed with mp4=true: an even number"),
    (dict(height=5000), "height=5000 is not allowed: at most 4096 pixels"),
    (dict(seconds=3601.0), "seconds=3601.0 is not allowed: a positive number up to 3600"),
    (dict(out=__file__), "out=.* is not allowed: a folder to write into \\(it is a file\\)"),
    (dict(seed=2**32), re.escape("seed=4294967296 is not allowed: an integer in [0, 2**31)")),
    (dict(seconds=600.0, width=1280, height=720, gif=True),
     r"gif=true is not allowed for 12,001 frames of 1280 x 720: a GIF's frames are held in memory \(30.9 GiB"),
])
def test_render_refuses_frames_it_cannot_write_before_playing(options, needle):
    from mjx_soccer import render
    from mjx_soccer.config import ConfigError

    with pytest.raises(ConfigError, match=needle):
        render.RenderConfig(**options)
    render.RenderConfig(width=161, mp4=False, gif=True)  # a GIF takes any size


def test_a_video_streams_its_frames_and_one_ffmpeg_refuses_leaves_no_empty_file(tmp_path):
    import imageio.v2 as imageio

    from mjx_soccer import render

    drawn = []

    def frames():  # a generator: write_video takes each frame as it comes
        for v in range(0, 250, 50):
            drawn.append(v)
            yield np.full((12, 16, 3), v, np.uint8)

    assert render.write_video(frames(), str(tmp_path / "clip.mp4"), fps=20.0) == 5 and len(drawn) == 5
    assert len(imageio.mimread(str(tmp_path / "clip.mp4"), memtest=False)) == 5
    for bad in ([np.zeros((13, 15, 3), np.uint8)] * 3, []):  # odd sizes (H.264 refuses), no frames
        with pytest.raises(RuntimeError, match="ffmpeg wrote no video"):
            render.write_video(bad, str(tmp_path / "bad.mp4"), fps=20.0)
    assert os.listdir(tmp_path) == ["clip.mp4"]


def test_render_help_needs_no_gl():
    env = dict(os.environ, MUJOCO_GL="bogus", JAX_PLATFORMS="cpu")
    r = subprocess.run([sys.executable, "-m", "mjx_soccer.render", "--help"], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.startswith("python -m mjx_soccer.render HOME") and not r.stderr


def test_report_of_a_run_stopped_before_its_first_chunk_has_its_settings(tmp_path):
    (tmp_path / "config.json").write_text(json.dumps({"stage": "1v1", "seed": 3, "num_envs": 64}))
    text = open(report.report(str(tmp_path))).read()
    assert "## Stage 1v1" in text and "| num_envs | `64` |" in text and "### Plots" not in text
