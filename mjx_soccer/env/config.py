"""EnvConfig: the static, hashable description of one soccer arena and its rules."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

# Team sizes the arena supports (the paper's curriculum uses 1v0, 1v1 and 2v2).
SUPPORTED_HOME = (1, 2)
SUPPORTED_AWAY = (0, 1, 2)

# Pitch half-extents (length, width) in metres, drawn per match between min and max.
PITCH_RANGES = {
    "authors": ((20.0, 15.0), (24.0, 18.0)),  # the authors' wrapper (dm_soccer2gym)
    "dm_control": ((32.0, 24.0), (48.0, 36.0)),  # dm_control soccer.load()
}
REWARDS = ("dense", "sparse", "team")
CONES = ("pyramidal", "elliptic")
SOLVERS = ("newton", "cg")
FEATURES = ("v1", "authors")
IMPLS = ("jax",)


def _fail(name: str, value, allowed: str) -> None:
    raise ValueError(f"{name}={value!r} is not allowed: {allowed}")


@dataclasses.dataclass(frozen=True, kw_only=True)
class EnvConfig:
    """Options of the MJX boxhead soccer arena. Hashable: pass it to jit as a static value."""

    home: int = 1
    """Players in the home team (the learners' side): 1 or 2."""
    away: int = 0
    """Players in the away team: 0, 1 or 2."""
    control_timestep: float = 0.05
    """Seconds between two agent actions (the paper: 0.05; HCT trains at 0.1)."""
    physics_timestep: float = 0.005
    """MuJoCo timestep; the control step must be a whole multiple of it (dm_control: 0.005). A
    speed option: 1/120 (6 substeps per 0.05 s) also passes the parity tests (tests/test_parity.py)."""
    time_limit: float | None = None
    """Episode length in seconds; None picks the authors' 30 s (1v0, 1v1) or 45 s (2v2)."""
    pitch: str = "authors"
    """Pitch size range: 'authors' (20,15)-(24,18) or 'dm_control' (32,24)-(48,36) half-extents."""
    keep_aspect_ratio: bool = True
    """Draw length and width with one uniform number (keeps the aspect ratio), as the authors do."""
    reward: str = "dense"
    """'dense' (paper Eqs. 1-3), 'sparse' (Eq. 4: +-1 on a goal) or 'team' (the dense reward, each
    player given its team's mean: mjx_soccer.env.reward; the dense reward in 1v0 and 1v1)."""
    action_dim: int = 2
    """2: (roll, steer) with the kick fixed to zero as in the paper; 3: (roll, steer, kick)."""
    walker_contacts: bool = False
    """Let walkers collide with each other (dm_control does; the authors' wrapper does not)."""
    walker_post_contacts: bool = False
    """Let walkers collide with the goal posts (off by default: walkers rarely reach them)."""
    ball_head_contacts: bool = False
    """Let the ball collide with the walkers' head boxes (only reachable by a flying ball)."""
    full_ball_condim: bool = False
    """Give ball-walker and ball-post contacts dm_control's condim 6 instead of 3."""
    nearest_contacts: bool = True
    """Collide the ball with one goalpost, the one nearest the ball, and with one arm per walker,
    the one on the ball's side, chosen at every physics substep (stand-in geoms that move; the
    posts' and arms' own geoms stay for rendering): within one substep the ball cannot reach
    another post (they are metres apart) or the walker's other arm (about 1.3 m around the shell),
    so the game is the same (tests/test_env.py) with fewer constraint rows: 21 of
    33 (1v0), 33 of 48 (1v1), 57 of 78 (2v2). 1.32x (1v1) and 1.18x (2v2) the match-steps/s on a
    2-core CPU (benchmarks/RESULTS.md, fifteenth session). False: a ball-post pair per post and a
    ball-arm pair per arm, the arena before 2026-12-15."""
    solver: str = "cg"
    """Constraint solver: 'cg' (conjugate gradient) or 'newton'. CG with 3 iterations passes the
    parity tests and ran 1.43-1.44x faster than Newton with 2 on an H100 (benchmarks/RESULTS.md)."""
    solver_iterations: int = 3
    """Solver iterations per physics step (CG: 2 fails parity; Newton: 2 passes, 1 diverges)."""
    ls_iterations: int = 2
    """Line-search iterations per solver iteration. Under vmap MJX's line search runs all of them
    for every match, so each costs its trial points whatever the match needs; 2 passes the parity
    tests with 4's values to about 1 % and made the solver 1.45x and the 1v1/2v2 step 1.18-1.37x
    faster on a 2-core CPU (benchmarks/RESULTS.md, fifteenth session). 4: the arena before
    2026-12-15, which trained the shipped agents before 2026-12-23."""
    unroll_solver: bool = False
    """Run the solver's iterations as straight-line code instead of MJX's while loop, whose
    predicate a GPU evaluates on the host every iteration (mjx_soccer/env/physics.py). The same
    iterations and the same physics (tests/test_env.py). On an H100 the 1v0 training chunk ran at
    1.001x the while loop's speed (benchmarks/RESULTS.md, eighth session): no measurable gain."""
    lean_carry: bool = False
    """Carry only the physics state (qpos, qvel, the solver's warm start and the clock) from one
    physics substep to the next, rebuilding the rest of mjx.Data from the control step's input at
    every substep (each of those fields is computed before it is read), instead of carrying all of
    mjx.Data through the substep scan. The same physics to the bit on the CPU (tests/test_env.py).
    The state's derived fields (contacts, body positions) are then never written back: they stay
    mjx.make_data's from the first reset (EnvState.data promises only qpos, qvel and qacc)."""
    block_mass: bool = True
    """Factor and solve the mass matrix one kinematic tree at a time (the ball's 6 dofs, each
    walker's 5; it couples nothing across trees) in straight-line elementwise code, instead of MJX's
    dense Cholesky and triangular solves of the whole matrix (batched cuSOLVER/cuBLAS kernels on a
    GPU: one factorisation and five solves per physics step). The same physics to float noise
    (tests/test_env.py; parity: benchmarks/parity_table.py). 1.18x (2v2) and 1.20x (1v1) the
    match-steps/s on a 2-core CPU (benchmarks/RESULTS.md, eighteenth session). False: MJX's dense
    path, the arena before 2026-12-17."""
    cone: str = "elliptic"
    """Friction cone: 'elliptic' (dm_control's) or 'pyramidal' (fails the rolling-ball parity test)."""
    implicit_damping: bool = False
    """Euler with implicit joint damping as dm_control (an extra factorisation per physics step);
    off integrates the damping explicitly, which the parity tests accept."""
    impl: str = "jax"
    """MJX backend. Only 'jax' here: MuJoCo Warp's wheel cannot be carried to our GPU machine."""
    features: str = "authors"
    """How the observation and the dense reward measure the game (shared/REFERENCE.md §2-3).
    'authors' (the default since 2026-12-22): as the authors' wrapper (dm_soccer2gym's
    DmGoalWrapper), which trained the paper's agents: distances over the field's diagonal
    (dm_control's field detector, half-size (L - 5.333, W - 5.333): 35-45 m on the authors' pitches;
    the paper's "field diagonal length"), in the observation, the kickable distance and the dense
    reward alike; the sigmoid feature projects the ball's world velocity on the 3-D direction from
    the ball to the opponent goal's centre (dm_control's stats_vel_ball_to_goal); position vectors
    negated as the authors' code writes them (their angles half a turn from v1's); the kickable flag
    of the previous step (the wrapper observes before it rewards), none counted at kick-off. 'v1':
    the package's first observation (the default until 2026-12-22), which trained the shipped
    agents before 2026-12-23: distances over the pitch's diagonal (50-60 m, so lambda = 0.03 is 1.5-1.8 m, beyond the
    1.25 m at which a walker can touch the ball), the ball's velocity relative to the player's
    rotating frame projected on the ball -> goal direction, vectors from the player, the flag
    including this step and the kick-off. Both reward with the paper's Eq. 2 and its kickable test d
    <= lambda: the wrapper's simple_v2 drops the -dd term once the ball was kickable and tests d <
    lambda."""
    away_features: str | None = None
    """The features of the away team's own observation, `EnvState.away_obs`, for away policies
    trained with other features than `features` (a frozen opponent of the other observation, such
    as the shipped authors agents in a features='v1' run): they act on away_obs, while `obs`, the
    rewards and every replay buffer keep `features`. None (or `features` itself): away_obs is empty
    and every policy reads obs (`EnvState.away_view`)."""
    kickable_distance: float = 0.03
    """lambda: normalised player-ball distance under which the ball is kickable."""
    spawn_ratio: float = 0.6
    """Kick-off positions are uniform in +-spawn_ratio * (length, width)."""
    kickoff_candidates: int = 8
    """Kick-offs drawn per reset; the first without overlaps is used (dm_control re-draws)."""

    def __post_init__(self):
        if self.home not in SUPPORTED_HOME or self.away not in SUPPORTED_AWAY:
            _fail("home, away", (self.home, self.away),
                  f"team sizes are home in {SUPPORTED_HOME} and away in {SUPPORTED_AWAY}")
        for name in ("control_timestep", "physics_timestep"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                _fail(name, value, "a positive number of seconds")
        ratio = self.control_timestep / self.physics_timestep
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            _fail("control_timestep", self.control_timestep,
                  f"a whole multiple of physics_timestep={self.physics_timestep}")
        for f in dataclasses.fields(self):  # a bool option given as 'false' (a true string) or 0
            if f.type in ("bool", bool) and not isinstance(getattr(self, f.name), (bool, np.bool_)):
                _fail(f.name, getattr(self, f.name), "True or False")
        if self.time_limit is not None and not (math.isfinite(self.time_limit) and self.time_limit >= self.control_timestep):
            _fail("time_limit", self.time_limit, f"None or at least control_timestep={self.control_timestep}")
        if self.pitch not in PITCH_RANGES:
            _fail("pitch", self.pitch, f"one of {tuple(PITCH_RANGES)}")
        if self.reward not in REWARDS:
            _fail("reward", self.reward, f"one of {REWARDS}")
        if self.action_dim not in (2, 3):
            _fail("action_dim", self.action_dim, "2 (roll, steer) or 3 (roll, steer, kick)")
        if self.cone not in CONES:
            _fail("cone", self.cone, f"one of {CONES}")
        if self.solver not in SOLVERS:
            _fail("solver", self.solver, f"one of {SOLVERS}")
        if self.features not in FEATURES:
            _fail("features", self.features, f"one of {FEATURES}")
        if self.away_features is not None:
            if self.away_features not in FEATURES:
                _fail("away_features", self.away_features, f"None or one of {FEATURES}")
            if not self.away:
                _fail("away_features", self.away_features, f"None in a {self.home}v0 match (no away team)")
        if self.impl not in IMPLS:
            _fail("impl", self.impl, f"one of {IMPLS} (MuJoCo Warp is not supported)")
        for name in ("solver_iterations", "ls_iterations"):
            if getattr(self, name) < 1:
                _fail(name, getattr(self, name), "a positive integer")
        if not 0 < self.kickable_distance < 1:
            _fail("kickable_distance", self.kickable_distance, "a normalised distance in (0, 1)")
        if not 0 < self.spawn_ratio < 1:
            _fail("spawn_ratio", self.spawn_ratio, "a fraction in (0, 1)")
        if self.kickoff_candidates < 1:
            _fail("kickoff_candidates", self.kickoff_candidates, "a positive integer")

    # Derived quantities.
    @property
    def num_players(self) -> int:
        return self.home + self.away

    @property
    def n_substeps(self) -> int:
        return int(round(self.control_timestep / self.physics_timestep))

    @property
    def episode_time_limit(self) -> float:
        if self.time_limit is not None:
            return float(self.time_limit)
        return 45.0 if self.home >= 2 or self.away >= 2 else 30.0

    @property
    def max_episode_steps(self) -> int:
        """ceil(time_limit / control_timestep), as the authors' code."""
        return int(math.ceil(self.episode_time_limit / self.control_timestep - 1e-9))

    @property
    def alpha(self) -> float:
        """Goal reward: (int(T / dt) + 1) / 10, as the authors' code."""
        return (int(self.episode_time_limit / self.control_timestep + 1e-9) + 1) / 10.0

    @property
    def beta(self) -> float:
        """First-kickable reward: alpha / 10."""
        return self.alpha / 10.0

    @property
    def observation_size(self) -> int:
        return 18 + 6 * (self.num_players - 1)

    @property
    def other_away_features(self) -> str | None:
        """away_features where it differs from features (the env then keeps away_obs), else None."""
        return self.away_features if self.away_features not in (None, self.features) else None

    @property
    def pitch_range(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return PITCH_RANGES[self.pitch]
