"""Prints the side-by-side parity table (dm_control vs mjx_soccer) that the README shows.

    python benchmarks/parity_table.py            # parity.VARIANTS: defaults, Newton, the coarser steps
    python benchmarks/parity_table.py --variant solver=cg,solver_iterations=4 --variant ls_iterations=2

Each --variant is a comma-separated list of EnvConfig options (as env_sps --set takes them),
compared against dm_control next to the defaults; a ✗ marks a value outside its tolerance. The
run-in's quantities are means over its starts (parity.RUN_IN_OFFSETS).

The first C-engine column is the arena's model stepped by MuJoCo's C engine with dm_control's solver
(parity.MujocoRunner, parity.DM_CONTROL_SOLVER) in the scenarios only physics decides, checked
against the tighter parity.MODEL_TOLERANCES: the model's own differences from dm_control, apart
from those of MJX's solver settings. --c-variant adds C-engine columns with dm_control's solver
and the given options (for example physics_timestep=1/120), checked against the tolerance column
(parity.TOLERANCES) as the MJX columns are:

    python benchmarks/parity_table.py --variant physics_timestep=0.01 --c-variant physics_timestep=0.01

    python benchmarks/parity_table.py --run-in-offsets 0,0.03,0.06 --variant physics_timestep=0.01

plays the "run into ball" scenario from start positions that many metres further back instead
(the hit then falls on other substeps) and prints the ball's top speed and travel per start,
their means and each mean over dm_control's.
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from mjx_soccer.runtime import configure_cpu_threads  # noqa: E402

configure_cpu_threads()
from mjx_soccer import parity  # noqa: E402

MODEL_COLUMN = "model, dm_control's solver (MuJoCo C)"  # checked against parity.MODEL_TOLERANCES


def main(argv=None) -> int:
    import argparse

    from benchmarks.env_sps import parse_env_options
    from mjx_soccer.cli import refuse
    from mjx_soccer.config import parse_number
    from mjx_soccer.env.config import EnvConfig

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variant", action="append", default=[], metavar="KEY=VALUE[,KEY=VALUE]")
    p.add_argument("--c-variant", action="append", default=[], metavar="KEY=VALUE[,KEY=VALUE]",
                   help="a MuJoCo C column: dm_control's solver with these arena options")
    p.add_argument("--run-in-offsets", default="", metavar="M[,M...]",
                   help="the run-in scenario from these extra distances behind its start instead")
    args = p.parse_args(argv)
    variants = dict(parity.VARIANTS) if not args.variant else {"default": parity.VARIANTS["default"]}
    c_variants = {MODEL_COLUMN: parity.DM_CONTROL_SOLVER}
    try:
        for v in args.variant:
            variants[v] = parse_env_options(v.split(","))
            EnvConfig(home=1, away=1, **variants[v])
        for v in args.c_variant:
            c_variants[f"C: {v}"] = {**parity.DM_CONTROL_SOLVER, **parse_env_options(v.split(","))}
            parity.MujocoRunner(1, 0, **c_variants[f"C: {v}"])
        offsets = [parse_number(x) for x in args.run_in_offsets.split(",") if x.strip()]
        if offsets and args.c_variant:
            raise ValueError(f"--c-variant {args.c_variant[0]!r} is not allowed with --run-in-offsets: "
                             "the per-start scan plays MJX variants only")
    except ValueError as e:
        return refuse(e)
    if offsets:
        return run_in_scan(variants, offsets)
    runners = {label: {(1, 0): parity.MjxRunner(1, 0, **o), (1, 1): parity.MjxRunner(1, 1, **o)}
               for label, o in variants.items()}
    references = {}  # dm_control plays each scenario once for both tables
    rows = parity.compare(runners, control_timestep=0.05, references=references)
    c_runners = {label: {(1, 0): parity.MujocoRunner(1, 0, **o)} for label, o in c_variants.items()}
    c_rows = {(r["scenario"], r["quantity"]): r for r in
              parity.compare(c_runners, control_timestep=0.05, only=set(parity.PHYSICS_SCENARIOS),
                             references=references)}
    print("| scenario | quantity | dm_control | " + " | ".join([*variants, *c_variants]) + " | tolerance |")
    print("|---|---|---|" + "---|" * (len(variants) + len(c_variants)) + "---|")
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
        c = c_rows.get((r["scenario"], r["quantity"]))
        for label in c_variants:
            if c is None:
                cells.append("–")
            else:
                check = parity.model_within if label == MODEL_COLUMN else parity.within
                cells.append(f"{c[label]:.3f}" + ("" if check(r["quantity"], c[label], c["dm_control"]) else " ✗"))
        print(f"| {r['scenario']} | {r['quantity']} | {r['dm_control']:.3f} | " + " | ".join(cells)
              + f" | {tol}: {why} |")
    return 0


def run_in_scan(variants: dict, offsets: list[float]) -> int:
    import numpy as np

    home, away, _, actions, steps, stats = parity.scenarios(0.05)["run into ball"]
    setups = [parity.run_in_setup(d) for d in offsets]
    env = parity.dm_control_env(home, away, 0.05)
    results = {"dm_control": [stats(parity.run_dm_control(env, s, actions, steps)) for s in setups]}
    for label, options in variants.items():
        runner = parity.MjxRunner(home, away, **options)
        results[label] = [stats(runner.run(s, actions, steps)) for s in setups]
    for quantity in (parity.RUN_IN_SPEED, parity.RUN_IN_TRAVEL):
        ref = np.mean([r[quantity] for r in results["dm_control"]])
        name = quantity.replace(f", mean of {len(parity.RUN_IN_OFFSETS)} starts", "")
        print(f"\n| {name}, start offset (m) | " + " | ".join(f"{d:g}" for d in offsets) + " | mean | mean / dm_control's |")
        print("|---|" + "---|" * (len(offsets) + 2))
        for label, rows in results.items():
            values = np.array([r[quantity] for r in rows])
            print(f"| {label} | " + " | ".join(f"{v:.3f}" for v in values)
                  + f" | {values.mean():.3f} | {values.mean() / ref - 1:+.1%} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
