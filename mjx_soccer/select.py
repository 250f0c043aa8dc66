"""python -m mjx_soccer.select RUN_DIR [task_episodes=1000] [payoff_episodes=1000] [max_finalists=16] ...

Selects a finished 1v0 or 1v1 run's best agent (or team of two) for the next stage, as the
paper does, or a 2v2 run's best team by the same rule (mjx_soccer.evaluation.selection): writes
RUN_DIR/selection.json and RUN_DIR/selected.msgpack, which `opponent=RUN_DIR`, `evaluate` and
`render` then read. Keys: the fields of SelectionConfig.
"""

from __future__ import annotations

import json
import os
import sys

from mjx_soccer.cli import command, options, split
from mjx_soccer.config import ConfigError


def main(argv: list[str] | None = None) -> int:
    def body(args):
        from mjx_soccer.evaluation.selection import SelectionConfig, select

        positional, tokens = split(args)
        if len(positional) != 1:
            raise ConfigError(f"arguments {positional!r} are not allowed: one RUN_DIR, then key=value options")
        run_dir = positional[0]
        cfg = options(SelectionConfig, tokens)
        if not os.path.isfile(os.path.join(run_dir, "config.json")):
            raise ConfigError(f"run directory {run_dir!r} is not allowed: it holds no config.json of a training run")
        try:
            report = select(run_dir, cfg)
        except (FileNotFoundError, ValueError) as e:
            raise ConfigError(str(e)) from None
        print(json.dumps(report["selected"]))
    return command(__doc__, body, argv)


if __name__ == "__main__":
    sys.exit(main())
