"""Prints the side-by-side parity table (dm_control vs mjx_soccer) that the README shows.

    python benchmarks/parity_table.py            # default settings and the 0.00625 s physics step
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from mjx_soccer.runtime import configure_cpu_threads  # noqa: E402

configure_cpu_threads()
from mjx_soccer import parity  # noqa: E402

VARIANTS = {"mjx_soccer": {}, "mjx_soccer, physics 0.00625 s": dict(physics_timestep=0.00625)}


def main() -> int:
    runners = {label: {(1, 0): parity.MjxRunner(1, 0, **o), (1, 1): parity.MjxRunner(1, 1, **o)}
               for label, o in VARIANTS.items()}
    rows = parity.compare(runners, control_timestep=0.05)
    print("| scenario | quantity | dm_control | " + " | ".join(VARIANTS) + " | tolerance |")
    print("|---|---|---|" + "---|" * len(VARIANTS) + "---|")
    for r in rows:
        kind, bound, why = parity.TOLERANCES[r["quantity"]]
        if kind == "rel":
            tol = f"±{bound:.0%}"
        elif kind == "abs":
            tol = f"±{bound:g}"
        else:
            tol = f"both in [{bound[0]}, {bound[1]}]"
        cells = [f"{r[label]:.3f}" + ("" if parity.within(r["quantity"], r[label], r["dm_control"]) else " ✗")
                 for label in VARIANTS]
        print(f"| {r['scenario']} | {r['quantity']} | {r['dm_control']:.3f} | " + " | ".join(cells)
              + f" | {tol}: {why} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
