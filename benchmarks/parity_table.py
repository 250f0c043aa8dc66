"""Prints the side-by-side parity table (dm_control vs mjx_soccer) that the README shows.

    python benchmarks/parity_table.py            # parity.VARIANTS: defaults, Newton, the coarser steps
    python benchmarks/parity_table.py --variant solver=cg,solver_iterations=4 --variant ls_iterations=2

Each --variant is a comma-separated list of EnvConfig options (as env_sps --set takes them),
compared against dm_control next to the defaults; a ✗ marks a value outside its tolerance.
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from mjx_soccer.runtime import configure_cpu_threads  # noqa: E402

configure_cpu_threads()
from mjx_soccer import parity  # noqa: E402


def main() -> int:
    import argparse

    from mjx_soccer.config import cast_field
    from mjx_soccer.env.config import EnvConfig

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variant", action="append", default=[], metavar="KEY=VALUE[,KEY=VALUE]")
    args = p.parse_args()
    variants = dict(parity.VARIANTS) if not args.variant else {"default": parity.VARIANTS["default"]}
    for v in args.variant:
        variants[v] = {key: cast_field(EnvConfig, key, value)
                       for key, _, value in (item.partition("=") for item in v.split(","))}
    runners = {label: {(1, 0): parity.MjxRunner(1, 0, **o), (1, 1): parity.MjxRunner(1, 1, **o)}
               for label, o in variants.items()}
    rows = parity.compare(runners, control_timestep=0.05)
    print("| scenario | quantity | dm_control | " + " | ".join(variants) + " | tolerance |")
    print("|---|---|---|" + "---|" * len(variants) + "---|")
    for r in rows:
        kind, bound, why = parity.TOLERANCES[r["quantity"]]
        if kind == "rel":
            tol = f"±{bound:.0%}"
        elif kind == "abs":
            tol = f"±{bound:g}"
        else:
            tol = f"both in [{bound[0]}, {bound[1]}]"
        cells = [f"{r[label]:.3f}" + ("" if parity.within(r["quantity"], r[label], r["dm_control"]) else " ✗")
                 for label in variants]
        print(f"| {r['scenario']} | {r['quantity']} | {r['dm_control']:.3f} | " + " | ".join(cells)
              + f" | {tol}: {why} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
