"""TrainConfig: every option of a training run, and the `key=value` command-line parser.

`stage=1v0` loads configs/1v0.yaml, `preset=smoke` then applies configs/smoke.yaml, and every
other `key=value` token is cast to its field's type and applied last. Unknown keys and bad values
raise ConfigError with one line naming the key or value and what is allowed.
"""

from __future__ import annotations

import dataclasses
import fractions
import json
import math
import os
import re
import types
import typing

import yaml

from mjx_soccer.agents.td3 import TD3Config
from mjx_soccer.env.config import EnvConfig

CONFIG_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "configs")
STAGES = {"1v0": (1, 0), "1v1": (1, 1), "2v2": (2, 2)}


class ConfigError(ValueError):
    """A bad command-line token or value (the CLI prints it on one line and exits with 2)."""


def reason(e: Exception) -> str:
    """Why a file could not be read, in a few words: "no 'key' in it" for a missing key, else the
    error's type and first line."""
    return f"no {e} in it" if isinstance(e, KeyError) else f"{type(e).__name__}: {e}".splitlines()[0]


def require_folder(options, name: str = "out") -> None:
    """ConfigError unless options' field `name` can be a folder to write into: not empty, and not
    an existing file (checked before any work, not when the results are written)."""
    path = getattr(options, name)
    if not path.strip() or (os.path.exists(path) and not os.path.isdir(path)):
        raise ConfigError(f"{name}={path!r} is not allowed: a folder to write into "
                          f"({'it is a file' if path.strip() else 'not empty'})")


def require_seed(options, name: str = "seed") -> None:
    """ConfigError unless options' field `name` is a seed jax.random.PRNGKey takes: [0, 2**31)."""
    value = getattr(options, name)
    if not 0 <= value < 2**31:
        raise ConfigError(f"{name}={value!r} is not allowed: an integer in [0, 2**31)")


def require_positive(options, names, minimum: int = 1) -> None:
    """ConfigError naming the first of options' fields `names` below minimum (1: a positive
    integer, 0: a non-negative one)."""
    for name in names:
        value = getattr(options, name)
        if value < minimum:
            kind = "a positive integer" if minimum == 1 else "a non-negative integer"
            raise ConfigError(f"{name}={value!r} is not allowed: {kind}")


@dataclasses.dataclass(frozen=True, kw_only=True)
class TrainConfig:
    """One training run. Hashable: it is a static argument of the compiled loop."""

    stage: str = "1v0"
    """Curriculum stage: 1v0, 1v1 (against a frozen 1v0 agent), 2v2 (against a frozen 1v1 team)."""
    seed: int = 0
    """Base seed; seed s of num_seeds uses fold_in(PRNGKey(seed), s)."""
    num_seeds: int = 1
    """Independent seeds trained side by side in one compiled program."""
    num_envs: int = 1024
    """Parallel matches per seed; one iteration steps each once."""
    total_steps: int = 8_000_000
    """Environment steps per seed (the paper's 1v0 agents: about 8M)."""
    batch_size: int = 4096
    """Transitions per gradient update."""
    updates_per_iter: int = 64
    """Gradient updates per iteration; sample reuse = updates_per_iter * batch_size / num_envs."""
    buffer_size: int = 2_000_000
    """Replay capacity per player (the authors': 2e6 in 1v0)."""
    random_steps: int = 50_000
    """Uniform random actions for the first env steps of each seed (the authors': 50k in 1v0)."""
    learning_starts: int = 10_000
    """Env steps before the first update (the authors': 10k)."""
    stagger_starts: bool = True
    """Start each match's clock at a uniformly random step of the time limit (only its first
    episode is shorter; kick-offs are as always), so that the parallel matches' time limits fall
    on different iterations instead of all on the same one (a training curve would otherwise
    swing with the time limit's period until goals spread the matches out). During the first
    time limit the per-chunk episode returns and counts include these shorter first episodes."""
    # TD3 (defaults and checks from TD3Config: the authors' values, except the learning rates).
    actor_lr: float = 3e-4
    """The authors' 1e-4 is for batches of 256; at batch_size=4096, 3e-4 and 1e-3 gave 1v0
    about ten times the success of 1e-4 after 3M steps (benchmarks/RESULTS.md, fifth session)."""
    critic_lr: float = 3e-4
    lr_per_seed: tuple[float, ...] = ()
    """One learning rate per seed for its actor and critic, replacing actor_lr and critic_lr: a
    learning-rate sweep in one compiled program (num_seeds=3 lr_per_seed=1e-4,3e-4,1e-3)."""
    anneal_lr: bool = False
    """Decay every learning rate (actor_lr, critic_lr or lr_per_seed) linearly with the iteration,
    from its full value at the first to 1/num_iters of it at the last, as CleanRL's anneal_lr: in
    the compiled loop, from the runner's iteration count (a resumed run continues the schedule)."""
    gamma: float = TD3Config.gamma
    tau: float = TD3Config.tau
    """Soft target update rate, applied on policy-update steps."""
    policy_delay: int = TD3Config.policy_delay
    n_step: int = 3
    """Rewards folded into each TD target: 1 is the paper's TD3; n > 1 sums up to n discounted
    rewards of the same match (stopping where it ended) and bootstraps with gamma^k, k the rewards
    folded, as FastTD3's `num_steps` (1 by default, 3 in several of its task presets). Stores a
    truncated flag per transition."""
    exploration_noise: float = TD3Config.exploration_noise
    target_noise: float = TD3Config.target_noise
    noise_clip: float = TD3Config.noise_clip
    flat_optimizer: bool = TD3Config.flat_optimizer
    """Adam on one flat vector per network (optax.flatten): the same updates in fewer kernels,
    3.5 % more env steps/s at the 1v0 defaults on an H100 (benchmarks/RESULTS.md, eighth
    session); false runs Adam per parameter array, as runs before it."""
    compute_dtype: str = TD3Config.compute_dtype
    """The networks' computation dtype in the gradient updates: float32, or bfloat16 (mixed
    precision, as FastTD3's `amp`: float32 parameters, optimiser states, losses and output layers; acting,
    evaluation and saved policies stay float32)."""
    head_sizes: tuple[int, ...] = (32, 64)
    trunk_sizes: tuple[int, ...] = (256, 256)
    es: bool = True
    """Experience sharing with frozen opponents (stages with opponents)."""
    es_share: float | None = None
    """The share of each experience-sharing batch drawn from the frozen opponents' buffers, in
    equal parts (the rest from the learner's own); None: the paper's equal split over the own
    and every opponent's buffer (1v1: 1/2, 2v2: 2/3). Not the paper's: a lever to try."""
    control_timestep: float = 0.05
    """Seconds per action in training; configs/1v1.yaml and 2v2.yaml set 0.1, the paper's HCT
    (evaluations play at eval_control_timestep)."""
    physics_timestep: float = 0.005
    ls_iterations: int = EnvConfig.ls_iterations
    """Line-search iterations of the arena's solver (EnvConfig's option: 2; runs before
    2026-12-15 used 4, and resume only with ls_iterations=4)."""
    unroll_solver: bool = False
    """The arena's constraint solver as straight-line code instead of MJX's while loop (EnvConfig's
    option of the same name; the same physics)."""
    lean_carry: bool = EnvConfig.lean_carry
    """Only the physics state crosses the arena's substeps (EnvConfig's option of the same name;
    the same physics to the bit on the CPU)."""
    block_mass: bool = EnvConfig.block_mass
    """The arena's mass matrix factored and solved tree by tree (EnvConfig's option of the same
    name; the same physics to float noise; runs before 2026-12-17 resume only with block_mass=false)."""
    features: str = EnvConfig.features
    """What the observation and the dense reward measure (EnvConfig's option): 'authors' (the
    default), as the authors' wrapper, or 'v1', as the shipped agents before 2026-12-23 were trained (the default
    until 2026-12-22: a v1 run resumes only with features=v1, also one from before the option,
    whose config.json lacks it and reads as v1: PREDATED). A frozen opponent trained with the
    other one acts on its own observation (EnvConfig.away_features, from its policy file)."""
    reward: str = "dense"
    """EnvConfig's option: 'dense' (paper Eqs. 1-3), 'sparse' (Eq. 4) or 'team' (the dense reward,
    each player paid its team's mean; the dense reward in 1v0 and 1v1)."""
    time_limit: float | None = None
    eval_control_timestep: float = 0.05
    """Control step of evaluations (the paper's HCT trains at 0.1 s and evaluates at 0.05 s)."""
    eval_physics_timestep: float | None = None
    """Physics step of evaluations and of the selection's matches (None: physics_timestep), so that a
    run trained in the coarser 1/120 s arena is measured in dm_control's 0.005 s one."""
    opponent: str = ""
    """Frozen opponent of 1v1 and 2v2: a run directory (its selected agent or team) or a policy
    file, FILE@I for agent I of a file with several."""
    init_actor: str = ""
    """Start every learner's actor (and its target) from a trained agent instead of from scratch
    (mjx_soccer.agents.transfer: the heads its network lacks start with no effect): a policy spec
    as opponent's, one agent for every learner or one per learner, trained with this run's
    features; `opponent`: the run's frozen opponent (1v1 from the 1v0 agent, 2v2 from the 1v1
    team). Only a fresh run uses it. Not the paper's (it trains every stage from scratch): a lever."""
    actor_hold: int = 0
    """Env steps (per seed) from the start in which the actors do not learn (their learning rate
    is 0) while the critics do: with init_actor, so that the untrained critics' first gradients
    do not undo the actor the run starts from."""
    actor_anchor: float = 0.0
    """With init_actor: the weight of a term in the actor's loss that keeps it near the actor the
    run starts from (TD3.update_actor: TD3+BC's form, weight times mean|Q| times the mean square
    between the two actors' actions on the batch; TD3+BC's alpha = 2.5 is 0.4 here); 0: none."""
    actor_anchor_steps: int = 0
    """Env steps (per seed) over which actor_anchor decays linearly to 0 (0: it stays)."""
    actor_anchor_learners: int = 0
    """With actor_anchor: how many of the learners it holds, the first ones (0: every learner).
    The others learn from the same start without it: in 2v2, 1 keeps one player near the started
    agent while its teammate is free to find another role. anchor_gap is the anchored learners'."""
    devices: int = 0
    """Devices the matches and buffers are sharded over (0: all visible); num_envs, batch_size,
    buffer_size and eval_episodes must be multiples of it."""
    distributed: bool = False
    """Call jax.distributed.initialize() first (several hosts: one process per host, coordinator
    and process ids from the cluster environment or JAX_COORDINATOR_ADDRESS and friends)."""
    iters_per_chunk: int = 50
    """Iterations per compiled chunk: the loop leaves the device only between chunks."""
    eval_episodes: int = 1000
    """Deterministic evaluation episodes after each chunk that crosses eval_every."""
    eval_every: int = 500_000
    """Env steps between evaluations (per seed)."""
    checkpoint_every: int = 1_000_000
    """Env steps between checkpoints (per seed); the last chunk always checkpoints."""
    snapshot_every: int = 10_000
    """Env steps between agent snapshots for selection, in the last snapshot_fraction of training."""
    snapshot_fraction: float = 0.2
    keep_checkpoints: int = 2
    run_dir: str = ""
    """Where the run writes; empty: runs/<stage>-seed<seed>."""
    preset: str = ""
    """A configs/<name>.yaml applied after the stage's file (e.g. smoke)."""

    def __post_init__(self):
        def bad(name, allowed):
            raise ConfigError(f"{name}={getattr(self, name)!r} is not allowed: {allowed}")

        if self.stage not in STAGES:
            bad("stage", f"one of {sorted(STAGES)}")
        require_positive(self, ("num_seeds", "num_envs", "total_steps", "batch_size", "buffer_size",
                                "iters_per_chunk", "eval_episodes", "eval_every", "checkpoint_every",
                                "snapshot_every", "keep_checkpoints", "n_step", "ls_iterations"))
        require_positive(self, ("updates_per_iter", "random_steps", "learning_starts", "devices", "actor_hold",
                                "actor_anchor_steps", "actor_anchor_learners"), minimum=0)
        if not (math.isfinite(self.actor_anchor) and self.actor_anchor >= 0):
            bad("actor_anchor", "a non-negative number")
        if self.actor_anchor and not self.init_actor:
            bad("actor_anchor", "0 without init_actor (the anchor is the actor the run starts from)")
        if self.actor_anchor_steps and not self.actor_anchor:
            bad("actor_anchor_steps", "0 without actor_anchor (the weight it decays)")
        if self.actor_anchor_learners and not self.actor_anchor:
            bad("actor_anchor_learners", "0 without actor_anchor (the anchor it applies)")
        if self.actor_anchor_learners > self.teams[0]:  # stage is checked above
            bad("actor_anchor_learners", f"at most {self.teams[0]}, the learners of stage={self.stage}")
        if self.init_actor == "opponent" and not self.teams[1]:
            bad("init_actor", f"a policy spec in stage={self.stage}, which has no opponent to start from")
        require_seed(self)
        if self.lr_per_seed and len(self.lr_per_seed) != self.num_seeds:
            bad("lr_per_seed", f"one learning rate per seed: {self.num_seeds} (num_seeds)")
        if not all(math.isfinite(v) and v >= 0 for v in self.lr_per_seed):
            bad("lr_per_seed", "non-negative numbers")
        if self.buffer_size >= 2**31:  # the ring's write position and sampled slots are int32
            bad("buffer_size", "below 2**31 transitions per player")
        if self.batch_size > self.buffer_size:
            bad("batch_size", f"at most buffer_size={self.buffer_size}")
        if self.num_envs > self.buffer_size:
            bad("num_envs", f"at most buffer_size={self.buffer_size}")
        if self.n_step > 1 and self.n_step * self.num_envs > self.buffer_size:
            bad("n_step", f"at most buffer_size / num_envs = {self.buffer_size // self.num_envs} (a match's "
                "n steps must fit the buffer)")
        if self.total_steps < self.num_envs:
            bad("total_steps", f"at least num_envs={self.num_envs}")
        if not 0 < self.snapshot_fraction <= 1:
            bad("snapshot_fraction", "in (0, 1]")
        if self.es_share is not None and not 0 < self.es_share < 1:
            bad("es_share", "in (0, 1), or none (the paper's equal split)")
        if self.es_share is not None and not self.es:
            bad("es_share", "none with es=false (no opponent's buffer is shared)")
        if any(h < 1 for h in self.head_sizes + self.trunk_sizes) or not self.head_sizes or not self.trunk_sizes:
            bad("head_sizes" if not self.head_sizes or min(self.head_sizes) < 1 else "trunk_sizes",
                "one or more positive layer sizes")
        try:
            self.env_config()
            self.td3_config()
        except ValueError as e:
            raise ConfigError(str(e)) from None
        try:
            self.eval_env_config()
        except ValueError as e:  # EnvConfig names them control_timestep and physics_timestep
            own = ("control", "physics") if self.eval_physics_timestep is not None else ("control",)
            raise ConfigError(re.sub(r"\b(control|physics)_timestep=",
                                     lambda m: ("eval_" if m[1] in own else "") + m[0], str(e))) from None

    # Derived.
    @property
    def teams(self) -> tuple[int, int]:
        return STAGES[self.stage]

    def env_config(self, **changes) -> EnvConfig:
        home, away = self.teams
        values = dict(home=home, away=away, control_timestep=self.control_timestep,
                      physics_timestep=self.physics_timestep, ls_iterations=self.ls_iterations, reward=self.reward,
                      time_limit=self.time_limit, unroll_solver=self.unroll_solver,
                      lean_carry=self.lean_carry, block_mass=self.block_mass, features=self.features)
        return EnvConfig(**(values | changes))

    def eval_env_config(self, **changes) -> EnvConfig:
        """The arena of the run's evaluations and selection: eval_control_timestep and
        eval_physics_timestep (the training physics step when None)."""
        physics = self.physics_timestep if self.eval_physics_timestep is None else self.eval_physics_timestep
        return self.env_config(**(dict(control_timestep=self.eval_control_timestep, physics_timestep=physics) | changes))

    def td3_config(self) -> TD3Config:
        return TD3Config(actor_lr=self.actor_lr, critic_lr=self.critic_lr, gamma=self.gamma, tau=self.tau,
                         policy_delay=self.policy_delay, exploration_noise=self.exploration_noise,
                         target_noise=self.target_noise, noise_clip=self.noise_clip,
                         flat_optimizer=self.flat_optimizer, compute_dtype=self.compute_dtype)

    @property
    def num_iters(self) -> int:
        return self.total_steps // self.num_envs

    @property
    def sample_reuse(self) -> float:
        """Transitions used in updates per env step collected, per learner (the paper: 256)."""
        return self.updates_per_iter * self.batch_size / self.num_envs

    @property
    def resolved_run_dir(self) -> str:
        return self.run_dir or os.path.join("runs", f"{self.stage}-seed{self.seed}")


_FIELDS = {f.name: f for f in dataclasses.fields(TrainConfig)}


def parse_int(text: str) -> int:
    """An integer written in ASCII digits (int() also takes other scripts' digits); ValueError if not."""
    if not text.isascii():
        raise ValueError(f"{text!r} is not an integer")
    return int(text)


def parse_number(text: str) -> float:
    """A finite number (0.005, 1e-4) or a fraction (physics_timestep=1/120); ValueError if neither
    (nan and inf included: no option takes them)."""
    if not text.isascii():
        raise ValueError(f"{text!r} is not a number")
    try:
        value = float(text)
    except ValueError:
        try:
            value = float(fractions.Fraction(text))
        except ZeroDivisionError:
            raise ValueError(f"{text!r} divides by zero") from None
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not finite")
    return value


def cast_field(cls, name: str, text: str):
    """Casts a command-line string to the type of dataclass cls's field `name` (ConfigError if bad)."""
    hint = typing.get_type_hints(cls)[name]
    optional = False
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        optional, hint = True, args[0]
    if optional and text.lower() in ("none", "null", ""):
        return None
    if hint is bool:
        if text.lower() in ("true", "1", "yes"):
            return True
        if text.lower() in ("false", "0", "no"):
            return False
        raise ConfigError(f"{name}={text!r} is not allowed: true or false")
    if hint is int:
        try:
            return parse_int(text.replace("_", ""))
        except ValueError:
            raise ConfigError(f"{name}={text!r} is not allowed: an integer (write 500000, not 5e5)") from None
    if hint is float:
        try:
            return parse_number(text)
        except ValueError:
            raise ConfigError(f"{name}={text!r} is not allowed: a finite number or a fraction like 1/120") from None
    if typing.get_origin(hint) is tuple:
        item = typing.get_args(hint)[0]
        try:
            cast = {float: parse_number, int: parse_int}.get(item, item)
            return tuple(cast(x) for x in text.strip("()[] ").split(",") if x.strip())
        except ValueError:
            example = "256,256" if item is int else "1e-4,3e-4"
            raise ConfigError(f"{name}={text!r} is not allowed: comma-separated {item.__name__}s like {example}") from None
    return text


def _load_yaml(name: str, section: str | None = None, kind: str = "preset") -> dict:
    """configs/<name>.yaml as strings: its training keys, or the mapping under `section`
    (a preset's `selection:` keys for the curriculum's selections). kind "stage": one of the
    stage files; "preset": one of the others (a stage's file sets its stage, so it is no preset)."""
    names = sorted(f[:-5] for f in os.listdir(CONFIG_DIR) if f.endswith(".yaml"))
    allowed = [n for n in names if (n in STAGES) == (kind == "stage")]
    if name not in allowed:
        raise ConfigError(f"{kind} {name!r} is not allowed: one of {allowed}")
    path = os.path.join(CONFIG_DIR, f"{name}.yaml")
    try:
        with open(path) as f:
            values = yaml.safe_load(f) or {}
    except yaml.YAMLError as e:
        raise ConfigError(f"{path!r} is not YAML: {reason(e)}") from None
    if section and isinstance(values, dict):
        values = values.get(section) or {}
    if not isinstance(values, dict):
        raise ConfigError(f"{path!r} is not allowed: {section + ' in it ' if section else ''}must be a mapping of key: value")
    values = values if section else {k: v for k, v in values.items() if not isinstance(v, dict)}
    return {k: str(v) if not isinstance(v, (list, tuple)) else ",".join(map(str, v)) for k, v in values.items()}


def split_pairs(tokens: list[str], allowed) -> dict[str, str]:
    """['a=1', 'b=x'] -> {'a': '1', 'b': 'x'}; ConfigError for a token that is not key=value or an
    unknown key (allowed: the keys accepted)."""
    allowed = list(allowed)
    pairs = {}
    for tok in tokens:
        key, sep, value = tok.partition("=")
        if not sep or not key:
            raise ConfigError(f"argument {tok!r} is not allowed: write key=value (keys: {', '.join(allowed)})")
        if key not in allowed:
            raise ConfigError(f"unknown key {key!r}: allowed keys are {', '.join(allowed)}")
        if key in pairs:
            raise ConfigError(f"{key} is given twice ({key}={pairs[key]!r}, {key}={value!r}): give each key once")
        pairs[key] = value
    return pairs


def build(cls, pairs: dict[str, str]):
    """cls(**pairs cast to its field types); its ValueError becomes a one-line ConfigError."""
    values = {k: cast_field(cls, k, v) for k, v in pairs.items()}
    try:
        return cls(**values)
    except ConfigError:
        raise
    except ValueError as e:
        raise ConfigError(str(e)) from None


def parse_overrides(tokens: list[str]) -> TrainConfig:
    """['stage=1v0', 'preset=smoke', 'seed=3', ...] -> TrainConfig."""
    pairs = split_pairs(tokens, _FIELDS)
    stage = pairs.get("stage", "1v0")
    if stage not in STAGES:
        raise ConfigError(f"stage={stage!r} is not allowed: one of {sorted(STAGES)}")
    merged = dict(_load_yaml(stage, kind="stage"))
    if pairs.get("preset"):
        merged.update(_load_yaml(pairs["preset"]))
    merged.update(pairs)
    return build(TrainConfig, merged)


def to_dict(cfg: TrainConfig) -> dict:
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(cfg).items()}


# Settings that a saved config.json may predate, with the value the runs of that time had where
# it is not today's default: a run directory from before n-step targets holds one-step buffers
# (no truncated flags), so it must resume as n_step=1, or be refused for another n_step; one from
# before flat_optimizer holds Adam's moments per parameter array; one from before 2026-12-15
# played an arena with 4 line-search steps, one from before 2026-12-17 MJX's dense mass matrix,
# one from before 2026-12-18 the v1 observation.
PREDATED = {"n_step": 1, "flat_optimizer": False, "ls_iterations": 4, "block_mass": False, "features": "v1"}

# Settings a run may resume with another value of: they change neither what a run computes nor
# what it saves (lean_carry: the same physics to the bit; preset: only a source of the others).
RESUME_FREE = ("preset", "lean_carry")


def from_dict(values: dict) -> TrainConfig:
    """A saved config.json (its fields; PREDATED for those it lacks, the defaults for the rest)."""
    values = PREDATED | values
    return TrainConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items() if k in _FIELDS})


def json_value_fits(hint, value) -> bool:
    """Whether a config.json value has the type of a TrainConfig field's annotation."""
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        return value is None or json_value_fits([a for a in typing.get_args(hint) if a is not type(None)][0], value)
    if typing.get_origin(hint) is tuple:
        return isinstance(value, list) and all(json_value_fits(typing.get_args(hint)[0], v) for v in value)
    if hint is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, hint)


def read_json_file(path: str, what: str, check):
    """check(the JSON value in path), a file mjx_soccer wrote; ConfigError "'path' is not
    {what}: why" naming the file when it cannot be read, is not JSON or check refuses it (a
    ValueError, TypeError or KeyError)."""
    try:
        with open(path, "rb") as f:
            return check(json.load(f))
    except (OSError, ValueError, TypeError, KeyError) as e:  # ConfigError (a ValueError) too
        why = str(e) if type(e) in (ConfigError, ValueError) else reason(e)  # ours: the message alone
        raise ConfigError(f"{path!r} is not {what}: {why}") from None


def json_object(value) -> dict:
    """value, if it is a JSON object (read_json_file's check); ValueError otherwise."""
    if not isinstance(value, dict):
        raise ValueError("not a JSON object")
    return value


def read_run_config(run_dir: str) -> TrainConfig:
    """run_dir/config.json as a TrainConfig (from_dict); ConfigError naming the file when it is
    not a run's: not JSON, not an object, a value of the wrong type, or settings refused today."""
    hints = typing.get_type_hints(TrainConfig)

    def check(values):
        for k, v in json_object(values).items():
            if k in hints and not json_value_fits(hints[k], v):
                raise ValueError(f"{k}={v!r} is not of type {getattr(hints[k], '__name__', hints[k])}")
        return from_dict(values)

    return read_json_file(os.path.join(run_dir, "config.json"), "a run's config.json", check)
