"""Test set-up: CPU JAX with two host devices and LLVM at level 0, a persistent compile cache,
shared compiled envs, compiled programs freed before the process runs out of memory mappings."""

import os

from mjx_soccer.runtime import add_xla_flags, configure_cpu_threads

os.environ.setdefault("JAX_PLATFORMS", "cpu")
os.environ["XLA_FLAGS"] = os.environ.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=2"
# Tiny programs that run once: LLVM's optimisation is most of their compile time. At level 0 a
# cold `pytest -m "not slow"` took 14.5 min instead of 18.8 (the whole suite about the same,
# its long rollouts running slower); RESULTS.md, fourteenth session. Set it yourself to override.
add_xla_flags("--xla_backend_optimization_level=0")
configure_cpu_threads()
os.environ.setdefault("MUJOCO_GL", "disable")
CACHE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".jax_cache")
# The same compile cache for the commands the tests start as subprocesses (they read it from here).
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", CACHE)

import jax  # noqa: E402
import pytest  # noqa: E402

jax.config.update("jax_compilation_cache_dir", CACHE)
jax.config.update("jax_persistent_cache_min_compile_time_secs", 2.0)


# The fixtures that cost minutes to build (a smoke training run, the smoke curriculum, two sharded
# runs). Under pytest-xdist's `--dist loadgroup` (pyproject.toml) the tests that share one run in
# the same worker, which builds it once; every other test goes to whichever worker is free.
SHARED_FIXTURES = ("curriculum_run", "smoke_run", "two_runs")


def pytest_collection_modifyitems(config, items):
    for item in items:
        shared = [name for name in SHARED_FIXTURES if name in item.fixturenames]
        if shared:  # one group per test (xdist joins several names into a group of their own)
            item.add_marker(pytest.mark.xdist_group(shared[0]))


def _mapped_regions() -> int:
    with open("/proc/self/maps", "rb") as f:
        return sum(1 for _ in f)


try:  # Linux caps a process's memory mappings (vm.max_map_count, 65,530 by default)
    with open("/proc/sys/vm/max_map_count") as _f:
        MAP_BUDGET = int(_f.read()) // 2
    _mapped_regions()
except (OSError, ValueError):
    MAP_BUDGET = None


@pytest.fixture(autouse=True)
def _release_compiled_programs():
    """Frees the compiled programs (jax.clear_caches) after a test that leaves the process holding
    over half of the memory mappings Linux allows. Each CPU program XLA loads keeps its code in
    mappings of its own, about 1,500 for an MJX env program at LLVM level 0, and running out is
    the likely cause of CI's crashes in XLA's compile-and-load (SIGSEGV, SIGABRT) in the smoke
    run's fixture after some 200 tests (RESULTS.md, twentieth to twenty-second sessions).
    Jitted functions compile again when a later test calls them."""
    yield
    if MAP_BUDGET and _mapped_regions() > MAP_BUDGET:
        import gc

        jax.clear_caches()
        gc.collect()


class CompiledEnv:
    """An env with its jitted reset, step and batched step, compiled once per test session."""

    def __init__(self, home, away, **options):
        from mjx_soccer.env import make

        self.env = make(home, away, **options)
        self.reset = jax.jit(self.env.reset)
        self.step = jax.jit(self.env.step)
        self.vreset = jax.jit(jax.vmap(self.env.reset))
        self.vstep = jax.jit(jax.vmap(self.env.step))


_CACHE = {}


@pytest.fixture(scope="session")
def compiled():
    """compiled(home, away, **options) -> CompiledEnv, shared across the session (an option
    given at its default value shares the env compiled without it)."""
    from mjx_soccer.env.config import EnvConfig

    def get(home, away, **options):
        key = (home, away, tuple(sorted((k, v) for k, v in options.items() if getattr(EnvConfig, k, None) != v)))
        if key not in _CACHE:
            _CACHE[key] = CompiledEnv(home, away, **options)
        return _CACHE[key]

    return get


@pytest.fixture(scope="session")
def team_1v1():
    """A policy file of two trained 1v1 agents of one network: the 1v1 team shipped on 2026-12-23
    (seed0@7438336, seed1@8316928), kept in the lab notebook. The tests' team of two distinct
    agents, as the shipped 1v1 selection since 2026-12-24 is one agent, who plays every position."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "benchmarks", "results",
                        "2026-12-23-h200-ship1v1-anneal", "1v1", "selected.msgpack")
    return os.path.normpath(path)


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory):
    """(run_dir, exit code) of `python -m mjx_soccer.train stage=1v0 preset=smoke`, run once."""
    from mjx_soccer import train

    run_dir = str(tmp_path_factory.mktemp("smoke"))
    return run_dir, train.main(["stage=1v0", "preset=smoke", f"run_dir={run_dir}"])


@pytest.fixture(scope="session")
def curriculum_run(tmp_path_factory):
    """(root, summary, log lines) of the whole curriculum at smoke size, run once."""
    from mjx_soccer import curriculum

    root = str(tmp_path_factory.mktemp("curriculum"))
    log = []
    summary = curriculum.run(["preset=smoke", f"root={root}"], log=log.append)
    return root, summary, log
