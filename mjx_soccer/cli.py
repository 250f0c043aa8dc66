"""The shared shape of every command: key=value options, --help, one-line errors with exit code 2."""

from __future__ import annotations

import dataclasses
import sys

from mjx_soccer.config import ConfigError, build, split_pairs


def split(args: list[str]) -> tuple[list[str], list[str]]:
    """(positional arguments, key=value tokens) in their given order."""
    return [a for a in args if "=" not in a], [a for a in args if "=" in a]


def options(cls, tokens: list[str]):
    """A frozen dataclass of options from key=value tokens (ConfigError for unknown keys, bad values)."""
    return build(cls, split_pairs(tokens, [f.name for f in dataclasses.fields(cls)]))


def refuse(message) -> int:
    """Prints `error: message` (its first line) to stderr; returns the exit code 2."""
    print(f"error: {str(message).splitlines()[0]}", file=sys.stderr)
    return 2


def command(doc: str, body, argv: list[str] | None, *, needs_args: bool = True) -> int:
    """Runs body(args) for a command line. -h/--help prints doc (as does no argument at all when
    the command needs some, then with exit code 2); a ConfigError prints `error: ...` on one line
    to stderr and returns 2, without a traceback; otherwise body's code (None: 0)."""
    args = sys.argv[1:] if argv is None else argv
    if any(a in ("-h", "--help") for a in args) or (needs_args and not args):
        print(doc)
        return 0 if args else 2
    try:
        from mjx_soccer.runtime import configure_compile_cache, configure_cpu_threads
        configure_cpu_threads()
        configure_compile_cache()
        return body(args) or 0
    except ConfigError as e:
        return refuse(e)
    except OSError as e:  # a path given on the command line: a file where a folder goes, no permission
        where = f" {e.filename!r}" + (f" -> {e.filename2!r}" if e.filename2 else "") if e.filename else ""
        why = "a file stands where a folder goes" if isinstance(e, (FileExistsError, NotADirectoryError)) else e.strerror or e
        return refuse(f"cannot use{where}: {why}")
