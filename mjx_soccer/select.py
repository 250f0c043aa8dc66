"""python -m mjx_soccer.select RUN_DIR [task_episodes=1000] [payoff_episodes=1000] [max_finalists=16] ...

Selects a finished 1v0 or 1v1 run's best agent (or team) for the next stage, as the paper does
(mjx_soccer.evaluation.selection): writes RUN_DIR/selection.json and RUN_DIR/selected.msgpack,
which `opponent=RUN_DIR` then reads. Keys: the fields of SelectionConfig.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys

from mjx_soccer.config import ConfigError, build, split_pairs


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or any(a in ("-h", "--help") for a in argv):
        print(__doc__)
        return 0 if argv else 2
    from mjx_soccer.evaluation.selection import SelectionConfig, select

    run_dir, tokens = argv[0], argv[1:]
    try:
        if not os.path.isfile(os.path.join(run_dir, "config.json")):
            raise ConfigError(f"run directory {run_dir!r} is not allowed: it holds no config.json of a training run")
        cfg = build(SelectionConfig, split_pairs(tokens, [f.name for f in dataclasses.fields(SelectionConfig)]))
        from mjx_soccer.runtime import configure_cpu_threads
        configure_cpu_threads()
        report = select(run_dir, cfg)
    except (ConfigError, FileNotFoundError, ValueError) as e:
        print(f"error: {str(e).splitlines()[0]}", file=sys.stderr)
        return 2
    print(json.dumps(report["selected"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
