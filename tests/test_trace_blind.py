"""tools/trace_blind.py: privileged traces of evaluation episodes, and their timelines."""

import re

import pytest

from tactile_lfd.config import compose
from tactile_lfd.evaluation.agents import AGENTS
from tactile_lfd.evaluation.protocols import plan
from tactile_lfd.testing.tools import load_tool

trace_blind = load_tool("trace_blind")


def parsed(line: str) -> tuple[float, str]:
    """A timeline line's time and phase."""
    time, phase = re.match(r"t=\s*([\d.]+) (\S+)", line).groups()
    return float(time), phase


def row(t: float, phase: str, touch=(False, False)) -> dict:
    """A trace row as ``trace_episode`` records it (metres, seconds)."""
    return {"t": t, "phase": phase, "tip_z": [0.02, 0.021], "gap": 0.0412,
            "obj": [0.001, -0.002, 0.0063], "lift": 0.0, "touch": list(touch),
            "depth": [0.0015, 0.0]}


def test_the_timeline_has_a_line_at_each_phase_change_and_every_half_second():
    rows = [row(k / 60, "close" if k < 40 else "squeeze", (k >= 40, False)) for k in range(100)]
    lines = trace_blind.timeline(rows)
    # close at 0 s and 0.5 s, squeeze from 40/60 s on, every 0.5 s (the last row, 99/60 s, is
    # within 0.5 s of the line at 70/60 s)
    times, phases = zip(*map(parsed, lines), strict=True)
    assert times == pytest.approx([0.0, 0.5, 0.67, 1.17], abs=0.006)
    assert phases == ("close", "close", "squeeze", "squeeze")
    assert "gap  41.2" in lines[0] and "lift   0.0" in lines[0]
    assert "contacts L-" in lines[2] and "depth 1.50 0.00" in lines[2]


def test_only_keeps_the_named_episodes_and_names_an_index_beyond_the_plan():
    cfg = compose(["eval.episodes=4", "eval.protocols=[initial_pose,regrasp]"])
    specs = plan(cfg)
    kept = trace_blind.selected(specs, "1,3")
    assert [(s.protocol, s.index) for s in kept] == [
        ("initial_pose", 1), ("initial_pose", 3), ("regrasp", 1), ("regrasp", 3)]
    assert trace_blind.selected(specs, None) == specs
    with pytest.raises(ValueError, match=r"--only 2,7: no episode \[7\] among the first 4"):
        trace_blind.selected(specs, "2,7")


@pytest.mark.e2e
def test_an_expert_episode_traces_its_phases_in_order_with_the_privileged_summary():
    cfg = compose(["eval.agent=expert", "eval.episodes=1", "eval.protocols=[initial_pose]",
                   "tactile.width=64", "tactile.height=64", "eval.time_limit=6"])
    spec = next(iter(plan(cfg)))
    summary = trace_blind.trace_episode(cfg, spec, AGENTS["expert"](cfg, None), True)
    phases = [parsed(line)[1] for line in summary["timeline"]]
    firsts = list(dict.fromkeys(phases))
    assert firsts[:5] == ["approach", "lower", "close", "squeeze", "roll"]
    assert summary["protocol"] == "initial_pose" and "first_both_contact" in summary
    assert summary["max_lift_mm"] > 10.0  # the vial left the desk within the 6 s
