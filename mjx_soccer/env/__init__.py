"""The MJX boxhead soccer arena: `make(home, away, **options)` builds a pure-functional env."""

import contextlib
import importlib
import io
import sys

# mujoco-mjx 3.17 prints these two lines when it is imported without its optional MuJoCo Warp
# backend; mjx_soccer uses only the 'jax' backend, so they would only stand before every
# command's own output (and its one-line errors).
_WARP_NOTICES = ("Failed to import warp:", "Failed to import mujoco_warp:")


def _import_mjx_quietly() -> None:
    """Imports mujoco.mjx with _WARP_NOTICES dropped from what it prints (the rest passes)."""
    if "mujoco.mjx" in sys.modules:
        return
    printed = io.StringIO()
    try:
        with contextlib.redirect_stdout(printed):
            importlib.import_module("mujoco.mjx")
    finally:  # what else it printed passes, also when the import fails
        sys.stdout.write("".join(line for line in printed.getvalue().splitlines(keepends=True)
                                 if not line.startswith(_WARP_NOTICES)))


_import_mjx_quietly()

from mjx_soccer.env.config import EnvConfig  # noqa: E402
from mjx_soccer.env.soccer import METRIC_NAMES, EnvState, SoccerEnv, make, vmap_matches  # noqa: E402

__all__ = ["EnvConfig", "EnvState", "METRIC_NAMES", "SoccerEnv", "make", "vmap_matches"]
