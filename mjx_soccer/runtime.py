"""Process-level JAX settings shared by the command-line tools, benchmarks and tests."""

import os

_CPU_FLAGS = ("--xla_cpu_multi_thread_eigen=false", "intra_op_parallelism_threads=1")


def add_xla_flags(*flags: str) -> None:
    """Appends each `name=value` flag to XLA_FLAGS unless XLA_FLAGS already names it (a setting
    of the user's own wins). Call before JAX creates its backends."""
    current = os.environ.get("XLA_FLAGS", "")
    missing = [f for f in flags if f.split("=")[0] not in current]
    if missing:
        os.environ["XLA_FLAGS"] = " ".join([current, *missing]).strip()


def configure_cpu_threads() -> None:
    """Single-threaded Eigen on XLA's CPU backend (call before JAX creates its backends).

    jaxlib 0.10's CPU runtime can hang on batched MJX programs with its multi-threaded Eigen
    pool on a 2-core machine (seen with 64 2v2 matches). GPU runs are unaffected.
    """
    add_xla_flags(*_CPU_FLAGS)


def configure_compile_cache() -> str | None:
    """Turns on JAX's persistent compilation cache for the commands, so that a second run of the
    same shapes loads its programs instead of compiling them (MJX programs take 20-60 s).

    The cache lives in $XDG_CACHE_HOME/mjx_soccer/jax (default ~/.cache/mjx_soccer/jax). A cache
    directory set already, in Python or by JAX's own JAX_COMPILATION_CACHE_DIR (empty: no cache),
    is kept; a directory that cannot be written leaves the cache off. Returns the directory in
    use (None: none). JAX settles on its cache at the process's first compilation, so call this
    before anything compiles (the commands do)."""
    import jax

    if "JAX_COMPILATION_CACHE_DIR" in os.environ or jax.config.jax_compilation_cache_dir:
        return jax.config.jax_compilation_cache_dir or None
    root = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    path = os.path.join(root, "mjx_soccer", "jax")
    try:  # a home that cannot be written (some containers) runs without a cache
        os.makedirs(path, exist_ok=True)
    except OSError:
        return None
    if not os.access(path, os.W_OK):
        return None
    jax.config.update("jax_compilation_cache_dir", path)
    return path


def device_memory_bytes(device) -> int | None:
    """The memory a device can allocate: an accelerator's limit (its memory_stats), a CPU device's
    host RAM (shared by all CPU devices); None where unknown."""
    stats = device.memory_stats()
    if stats and stats.get("bytes_limit"):
        return int(stats["bytes_limit"])
    if device.platform == "cpu":
        try:
            return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError):
            return None
    return None
