"""Process-level JAX settings shared by the command-line tools, benchmarks and tests."""

import os

_CPU_FLAGS = ("--xla_cpu_multi_thread_eigen=false", "intra_op_parallelism_threads=1")


def configure_cpu_threads() -> None:
    """Single-threaded Eigen on XLA's CPU backend (call before JAX creates its backends).

    jaxlib 0.10's CPU runtime can hang on batched MJX programs with its multi-threaded Eigen
    pool on a 2-core machine (seen with 64 2v2 matches). GPU runs are unaffected.
    """
    flags = os.environ.get("XLA_FLAGS", "")
    missing = [f for f in _CPU_FLAGS if f.split("=")[0] not in flags]
    if missing:
        os.environ["XLA_FLAGS"] = " ".join([flags, *missing]).strip()
