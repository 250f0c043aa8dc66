"""Parity with dm_control's boxhead soccer: the same scripted scenarios in both engines.

Each quantity is compared within the tolerance listed (with its reason) in
mjx_soccer.parity.TOLERANCES; the README's table is printed by benchmarks/parity_table.py.
"""

import pytest

pytest.importorskip("dm_control")

from mjx_soccer import parity  # noqa: E402

VARIANTS = {
    "default": dict(),
    # The coarser physics step offered for speed (8 substeps per 0.05 s control step): it passes
    # with Newton's 2 iterations, not with CG's 3 or 4 (benchmarks/RESULTS.md).
    "physics 0.00625 s, Newton": pytest.param(dict(physics_timestep=0.00625, solver="newton", solver_iterations=2),
                                              marks=pytest.mark.slow),
    # A coarser step for CG (6 substeps per control step): it passes, where 0.00625 s and 0.01 s fail.
    "physics 1/120 s": pytest.param(dict(physics_timestep=0.05 / 6), marks=pytest.mark.slow),
    # The arena's solver before CG became the default.
    "Newton, 2 iterations": pytest.param(dict(solver="newton", solver_iterations=2), marks=pytest.mark.slow),
}


@pytest.mark.parametrize("options", list(VARIANTS.values()), ids=list(VARIANTS))
def test_scripted_scenarios_match_dm_control(options):
    runners = {"mjx": {(1, 0): parity.MjxRunner(1, 0, **options), (1, 1): parity.MjxRunner(1, 1, **options)}}
    rows = parity.compare(runners, control_timestep=0.05)
    assert {r["quantity"] for r in rows} == set(parity.TOLERANCES)
    bad = [f"{r['scenario']}: {r['quantity']} = {r['mjx']:.3f}, dm_control {r['dm_control']:.3f}"
           for r in rows if not parity.within(r["quantity"], r["mjx"], r["dm_control"])]
    assert not bad, "; ".join(bad)


def test_pyramidal_cone_is_caught():
    """The check can fail: the pyramidal cone (our earlier choice) misses the rolling ball."""
    runners = {"mjx": {(1, 0): parity.MjxRunner(1, 0, cone="pyramidal")}}
    rows = parity.compare(runners, control_timestep=0.05, only={"ball rolling"})
    assert not all(parity.within(r["quantity"], r["mjx"], r["dm_control"]) for r in rows)
