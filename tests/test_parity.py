"""Parity with dm_control's boxhead soccer: the same scripted scenarios in both engines.

Each quantity is compared within the tolerance listed (with its reason) in
mjx_soccer.parity.TOLERANCES; the README's table is printed by benchmarks/parity_table.py.
"""

import pytest

pytest.importorskip("dm_control")

from mjx_soccer import parity  # noqa: E402

# The defaults run in the default suite; the other settings (mjx_soccer.parity.VARIANTS) are slow.
VARIANTS = [pytest.param(options, marks=() if label == "default" else pytest.mark.slow, id=label)
            for label, options in parity.VARIANTS.items()]


@pytest.mark.parametrize("options", VARIANTS)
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
