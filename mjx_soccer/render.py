"""python -m mjx_soccer.render HOME [AWAY] [format=1v1] [matches=2] [seconds=20] [out=videos] [key=value ...]

Plays `matches` matches of a batch between frozen agents or teams on the device (one compiled
rollout, kick-offs and auto-resets as in training) and replays the MJX states through MuJoCo's
renderer into one MP4 per match (`gif=true` adds a GIF): a top-down (`camera=top`) or
ball-tracking (`camera=track`) view of the pitch lines, goals, ball and players (home blue, away
red), with the score and the match clock on screen. Writes out/match_<i>.mp4 and out/render.json.

HOME and AWAY are run directories (their selected agent or team), policy files or FILE@I, as
`opponent=` takes them; format=1v0 needs HOME only, and 1v1/2v2 without AWAY is self-play.
Each team acts on the observation its agents were trained with (`features`: v1 or authors).
Rendering is headless: MUJOCO_GL=egl (the default here) needs libEGL, from the NVIDIA driver or
Mesa (Debian/Ubuntu: libegl1 libgl1-mesa-dri); MUJOCO_GL=osmesa needs libosmesa6. A machine
without the backend's library gets a one-line error (exit code 2).
"""

from __future__ import annotations

import dataclasses
import importlib
import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")
GL_PACKAGES = {"egl": "libegl1 (with libgl1-mesa-dri on a CPU machine)", "osmesa": "libosmesa6"}


def gl_unavailable(exc: BaseException) -> str:
    """The one-line error for a MUJOCO_GL backend that cannot load (MuJoCo loads it on import)."""
    gl = os.environ.get("MUJOCO_GL", "")
    why = (str(exc).splitlines() or [""])[0]
    return (f"MUJOCO_GL={gl} cannot load on this machine ({type(exc).__name__}: {why}): install "
            f"{GL_PACKAGES.get(gl, 'its GL library')} or set MUJOCO_GL to a backend this machine has (egl, osmesa)")


try:
    importlib.import_module("mujoco")  # with MUJOCO_GL set, this loads the GL backend
except (ImportError, AttributeError, OSError, RuntimeError) as _exc:
    if __name__ == "__main__":
        if any(a in ("-h", "--help") for a in sys.argv[1:]):  # the help needs no GL
            print(__doc__)
            sys.exit(0)
        print(f"error: {gl_unavailable(_exc)}", file=sys.stderr)
        sys.exit(2)
    raise ImportError(gl_unavailable(_exc)) from _exc

from mjx_soccer.cli import command, options, split  # noqa: E402
from mjx_soccer.config import ConfigError, require_folder, require_positive, require_seed  # noqa: E402

MAX_SIDE = 4096  # pixels a side of a frame (the painter's offscreen buffer grows to the size asked)
MAX_SECONDS = 3600.0
MAX_GIF_BYTES = 2 * 2**30
HOME_RGB = (51, 51, 255)
AWAY_RGB = (255, 51, 51)


@dataclasses.dataclass(frozen=True, kw_only=True)
class RenderConfig:
    format: str = "1v1"
    """1v0, 1v1 or 2v2."""
    matches: int = 2
    """Matches of the batch rendered, one video each."""
    seconds: float = 20.0
    """Length of each video (kick-offs follow one another after goals and time limits)."""
    camera: str = "top"
    """top (the whole pitch from above) or track (follows the ball)."""
    width: int = 640
    height: int = 480
    gif: bool = False
    mp4: bool = True
    """MP4 needs ffmpeg (imageio-ffmpeg, in the viz extra); mp4=false gif=true writes GIFs only."""
    out: str = "videos"
    seed: int = 0
    control_timestep: float = 0.05
    time_limit: float | None = None

    def __post_init__(self):
        if self.format not in ("1v0", "1v1", "2v2"):
            raise ConfigError(f"format={self.format!r} is not allowed: 1v0, 1v1 or 2v2")
        if self.camera not in ("top", "track"):
            raise ConfigError(f"camera={self.camera!r} is not allowed: top or track")
        require_positive(self, ("matches", "width", "height"))
        require_seed(self)
        require_folder(self)
        if not (self.mp4 or self.gif):
            raise ConfigError("mp4=false is allowed only with gif=true: a render writes MP4, GIF or both")
        for name in ("width", "height"):
            if getattr(self, name) > MAX_SIDE:
                raise ConfigError(f"{name}={getattr(self, name)!r} is not allowed: at most {MAX_SIDE} pixels")
            if self.mp4 and getattr(self, name) % 2:  # H.264's 4:2:0 colour planes
                raise ConfigError(f"{name}={getattr(self, name)!r} is not allowed with mp4=true: an even number "
                                  f"(or mp4=false gif=true)")
        if not 0 < self.seconds <= MAX_SECONDS:
            raise ConfigError(f"seconds={self.seconds!r} is not allowed: a positive number up to {MAX_SECONDS:.0f}")
        held = (self.steps + 1) * self.width * self.height * 3
        if self.gif and held > MAX_GIF_BYTES:  # an MP4 streams its frames; a GIF is written from all of them
            raise ConfigError(f"gif=true is not allowed for {self.steps + 1:,} frames of {self.width} x {self.height}: "
                              f"a GIF's frames are held in memory ({held / 2**30:.1f} GiB, at most "
                              f"{MAX_GIF_BYTES / 2**30:.0f}); fewer seconds, smaller frames or gif=false")

    @property
    def steps(self) -> int:
        return max(1, int(round(self.seconds / self.control_timestep)))


def rollout(env, home_net, away_net, home, away, key, matches: int, steps: int) -> dict:
    """Deterministic play of `matches` matches for `steps` control steps (jitted scan).

    Returns numpy arrays with a leading [steps + 1] axis: qpos [.., M, nq], pitch [.., M, 2],
    clock (seconds since the current kick-off) [.., M], goals_home and goals_away (cumulative)."""
    import functools

    import jax
    import jax.numpy as jnp
    import numpy as np

    from mjx_soccer.agents.policy import match_actions

    cfg = env.cfg

    def act(s):
        return match_actions(home_net, away_net, home, away, s.obs, cfg.home, cfg.away, s.away_view(cfg.home))

    def record(s, gh, ga):
        return {"qpos": s.data.qpos, "pitch": s.pitch, "clock": s.t * cfg.control_timestep,
                "goals_home": gh, "goals_away": ga}

    @functools.partial(jax.jit, static_argnums=1)
    def run(key, steps):
        s = jax.vmap(env.reset)(jax.random.split(key, matches))
        zero = jnp.zeros(matches)

        def body(c, _):
            s, gh, ga = c
            s = jax.vmap(env.step)(s, act(s))
            gh, ga = gh + s.metrics["goals/home"], ga + s.metrics["goals/away"]
            return (s, gh, ga), record(s, gh, ga)

        _, traj = jax.lax.scan(body, (s, zero, zero), None, length=steps)
        first = record(s, zero, zero)
        return jax.tree.map(lambda a, b: jnp.concatenate([a[None], b]), first, traj)

    return {k: np.asarray(v) for k, v in jax.device_get(run(key, steps)).items()}


class Painter:
    """Draws arena frames from qpos and pitch with mujoco.Renderer (one GL context)."""

    def __init__(self, env, width: int, height: int, camera: str):
        import mujoco

        self.mujoco = mujoco
        self.env = env
        import copy
        self.model = copy.deepcopy(env.mj_model)  # posts move with each match's pitch
        vis = self.model.vis.global_  # the offscreen buffer holds the frame asked for
        vis.offwidth, vis.offheight = max(vis.offwidth, width), max(vis.offheight, height)
        self.data = mujoco.MjData(self.model)
        self.renderer = mujoco.Renderer(self.model, height, width)
        self.camera_kind = camera
        self.camera = mujoco.MjvCamera()
        self.width, self.height = width, height

    def close(self):
        self.renderer.close()

    def _place_posts(self, pitch):
        from mjx_soccer.env import arena
        lay, m = self.env.layout, self.model
        length, width = float(pitch[0]), float(pitch[1])
        px, py = length - 2 * arena.GOAL_HALF_DEPTH, arena.GOAL_WIDTH_RATIO * width
        for g, (sx, sy) in zip(lay.post_geoms, [(-1, 1), (-1, -1), (1, 1), (1, -1)]):
            m.geom_pos[g] = (sx * px, sy * py, arena.GOAL_HALF_HEIGHT)
            m.geom_size[g, 0] = arena.goal_post_radius(width)

    def _line(self, scene, x0, y0, x1, y1, rgba, half_width=0.12):
        """A flat box on the ground from (x0, y0) to (x1, y1)."""
        import numpy as np
        mj = self.mujoco
        if scene.ngeom >= scene.maxgeom:
            return
        g = scene.geoms[scene.ngeom]
        cx, cy, dx, dy = (x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0
        length = float(np.hypot(dx, dy)) / 2 + half_width
        c, s = np.cos(np.arctan2(dy, dx)), np.sin(np.arctan2(dy, dx))
        mat = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], np.float64).reshape(-1)
        mj.mjv_initGeom(g, mj.mjtGeom.mjGEOM_BOX, np.array([length, half_width, 0.005]),
                        np.array([cx, cy, 0.01]), mat, np.asarray(rgba, np.float32))
        scene.ngeom += 1

    def _pitch_lines(self, scene, pitch):
        from mjx_soccer.env import arena
        length, width = float(pitch[0]), float(pitch[1])
        fx, fy = length - 2 * arena.GOAL_HALF_DEPTH, width - 2 * arena.GOAL_HALF_DEPTH
        white = (1, 1, 1, 1)
        for a, b, c, d in [(-fx, -fy, fx, -fy), (-fx, fy, fx, fy), (-fx, -fy, -fx, fy), (fx, -fy, fx, fy),
                           (0, -fy, 0, fy)]:
            self._line(scene, a, b, c, d, white)
        gy = arena.GOAL_WIDTH_RATIO * width
        for sign, rgb in ((-1, HOME_RGB), (1, AWAY_RGB)):  # each team's own goal box in its colour
            rgba = tuple(v / 255 for v in rgb) + (1,)
            x0, x1 = sign * fx, sign * length
            for a, b, c, d in [(x0, gy, x1, gy), (x0, -gy, x1, -gy), (x1, -gy, x1, gy)]:
                self._line(scene, a, b, c, d, rgba)

    def project(self, points):
        """f32[n, 2] pixel (column, row) of world points [n, 3] in the last frame drawn."""
        import numpy as np
        cam = self.renderer.scene.camera[0]
        pos, fwd, up = (np.asarray(v, np.float64) for v in (cam.pos, cam.forward, cam.up))
        right = np.cross(fwd, up)
        d = np.asarray(points, np.float64) - pos
        x, y, z = d @ right, d @ up, d @ fwd
        u, v = cam.frustum_near * x / z, cam.frustum_near * y / z
        half_h = (cam.frustum_top - cam.frustum_bottom) / 2
        half_w = cam.frustum_width or half_h * self.width / self.height
        col = (u - (cam.frustum_center - half_w)) / (2 * half_w) * self.width
        row = (cam.frustum_top - v) / (cam.frustum_top - cam.frustum_bottom) * self.height
        return np.stack([col, row], axis=-1)

    def frame(self, qpos, pitch):
        """uint8[H, W, 3] of the arena at qpos on a pitch of half-extents pitch."""
        import numpy as np
        mj = self.mujoco
        self._place_posts(pitch)
        self.data.qpos[:] = qpos
        mj.mj_kinematics(self.model, self.data)
        cam = self.camera
        cam.type = mj.mjtCamera.mjCAMERA_FREE
        if self.camera_kind == "top":
            cam.lookat[:] = (0.0, 0.0, 0.0)
            aspect = self.width / self.height
            fov = np.deg2rad(self.model.vis.global_.fovy) / 2
            cam.distance = 1.08 * max(float(pitch[1]), float(pitch[0]) / aspect) / np.tan(fov)
            cam.elevation, cam.azimuth = -90.0, 90.0
        else:
            ball = qpos[self.env.layout.ball_qpos:self.env.layout.ball_qpos + 3]
            cam.lookat[:] = (ball[0], ball[1], 0.0)
            cam.distance, cam.elevation, cam.azimuth = 22.0, -50.0, 90.0
        self.renderer.update_scene(self.data, camera=cam)
        self._pitch_lines(self.renderer.scene, pitch)
        return self.renderer.render().copy()


def overlay(image, text: str):
    """The frame with a score/clock banner at the top (pillow)."""
    import numpy as np
    from PIL import Image, ImageDraw, ImageFont

    img = Image.fromarray(image)
    draw = ImageDraw.Draw(img)
    size = max(12, image.shape[0] // 20)
    try:
        font = ImageFont.load_default(size=size)
    except TypeError:  # pillow < 10.1
        font = ImageFont.load_default()
    box = draw.textbbox((0, 0), text, font=font)
    w, h = box[2] - box[0], box[3] - box[1]
    x = (image.shape[1] - w) // 2
    draw.rectangle([x - 6, 2, x + w + 6, 2 + h + 10], fill=(0, 0, 0))
    draw.text((x, 4), text, fill=(255, 255, 255), font=font)
    return np.asarray(img)


def write_video(frames, path: str, fps: float) -> int:
    """MP4 through imageio's ffmpeg (H.264) from an iterable of frames (streamed: none is kept),
    written to a temporary name and renamed. Returns the number of frames."""
    import warnings

    import imageio.v2 as imageio

    from mjx_soccer.checkpoint import atomic_path

    warnings.filterwarnings("ignore", message="os.fork", category=RuntimeWarning)  # ffmpeg is exec'd at once
    n, shape = 0, None
    with atomic_path(path, ".mp4") as tmp:
        with imageio.get_writer(tmp, format="FFMPEG", mode="I", fps=fps, codec="libx264", quality=7,
                                macro_block_size=1, ffmpeg_log_level="error") as w:
            for f in frames:
                w.append_data(f)
                n, shape = n + 1, f.shape
        if not n or not os.path.getsize(tmp):  # no frames, or ffmpeg refused them (saying why on stderr)
            raise RuntimeError(f"ffmpeg wrote no video for {path!r} ({n} frames of {shape})")
    return n


def write_gif(frames, path: str, fps: float) -> None:
    from PIL import Image
    from mjx_soccer.checkpoint import atomic_path

    imgs = [Image.fromarray(f) for f in frames]
    with atomic_path(path, ".gif") as tmp:
        imgs[0].save(tmp, format="GIF", save_all=True, append_images=imgs[1:], duration=int(1000 / fps), loop=0)


def match(home_spec: str, away_spec: str | None, cfg: RenderConfig) -> tuple:
    """(EnvConfig, home policy.Team, away policy.Team) of the rendered matches: cfg's format and
    steps, each side's policy file read once and each team acting on the observation its agents
    were trained with (features, away_features). The away team is Team(None, None, [], None) in
    1v0; without AWAY, HOME plays both sides. ConfigError naming the side."""
    from mjx_soccer.agents.policy import Team, load_playing_team
    from mjx_soccer.env.config import EnvConfig

    def team(spec, size, n_opponents, side):
        try:
            return load_playing_team(spec, size, n_opponents)
        except (OSError, ValueError, KeyError) as e:
            raise ConfigError(f"{side} {str(e).splitlines()[0]}") from None

    h, a = int(cfg.format[0]), int(cfg.format[2])  # 1v0, 1v1 or 2v2 (RenderConfig): a is 0 or h
    home = team(home_spec, h, a, "HOME")
    away = (team(away_spec, a, h, "AWAY") if away_spec else home) if a else Team(None, None, [], None)
    try:
        env_cfg = EnvConfig(home=h, away=a, control_timestep=cfg.control_timestep, time_limit=cfg.time_limit,
                            features=home.features, away_features=away.features)
    except ValueError as e:
        raise ConfigError(str(e).splitlines()[0]) from None
    return env_cfg, home, away


def render(home_spec: str, away_spec: str | None, cfg: RenderConfig, log=print) -> dict:
    import jax

    from mjx_soccer.env import SoccerEnv

    env_cfg, (home, home_net, home_names, _), (away, away_net, away_names, _) = match(home_spec, away_spec, cfg)
    a = env_cfg.away
    env = SoccerEnv(env_cfg)
    traj = rollout(env, home_net, away_net, home, away, jax.random.PRNGKey(cfg.seed), cfg.matches, cfg.steps)
    os.makedirs(cfg.out, exist_ok=True)
    painter = Painter(env, cfg.width, cfg.height, cfg.camera)
    fps = 1.0 / cfg.control_timestep
    videos = []
    try:
        for m in range(cfg.matches):
            def clip(m=m):  # the match's frames, drawn as they are written
                for t in range(cfg.steps + 1):
                    img = painter.frame(traj["qpos"][t, m], traj["pitch"][t, m])
                    text = (f"HOME {int(traj['goals_home'][t, m])} - {int(traj['goals_away'][t, m])} AWAY"
                            if a else f"GOALS {int(traj['goals_home'][t, m])}")
                    yield overlay(img, f"{text}   {traj['clock'][t, m]:5.2f} s")

            frames = list(clip()) if cfg.gif else clip()  # a GIF needs them all (RenderConfig bounds that)
            entry = {"frames": cfg.steps + 1, "goals_home": int(traj["goals_home"][-1, m]),
                     "goals_away": int(traj["goals_away"][-1, m])}
            if cfg.mp4:
                entry["mp4"] = os.path.join(cfg.out, f"match_{m}.mp4")
                write_video(frames, entry["mp4"], fps)
            if cfg.gif:
                entry["gif"] = os.path.join(cfg.out, f"match_{m}.gif")
                write_gif(frames, entry["gif"], fps)
            del frames
            videos.append(entry)
            log(f"[render] {entry.get('mp4') or entry['gif']}: {entry['frames']} frames, "
                f"home {entry['goals_home']} - {entry['goals_away']} away")
    finally:
        painter.close()
    report = {"home": home_spec, "away": away_spec, "home_agents": home_names, "away_agents": away_names,
              "features": {"home": env_cfg.features, "away": env_cfg.away_features},
              "config": dataclasses.asdict(cfg), "fps": fps, "width": cfg.width, "height": cfg.height,
              "videos": videos}
    from mjx_soccer.checkpoint import write_json
    write_json(os.path.join(cfg.out, "render.json"), report)
    return report


def main(argv: list[str] | None = None) -> int:
    def body(args):
        sources, tokens = split(args)
        if not 1 <= len(sources) <= 2:
            raise ConfigError(f"{len(sources)} sources given: name HOME and optionally AWAY")
        cfg = options(RenderConfig, tokens)
        if cfg.format == "1v0" and len(sources) == 2:
            raise ConfigError("format='1v0' is not allowed with an AWAY source: 1v0 has no away team")
        render(sources[0], sources[1] if len(sources) == 2 else None, cfg)
    return command(__doc__, body, argv)


if __name__ == "__main__":
    sys.exit(main())
