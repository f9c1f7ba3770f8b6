"""Trace blind (or expert, or learned) rollouts with privileged state: why does one grasp?

For a few evaluation episodes of each protocol (the same episode plans, seeds and agents as
``stage=evaluate``), every control step's object pose, tip heights and gap, tip-object and
tip-desk contacts are read from the simulator (privileged, analysis only), and each
episode is summarised: where the object was at the first two-tip contact, how far the
closing tips pushed it, how high the tips were, when it first was held, and after a
knock-off where it landed and whether it still touched the tips.

    python tools/trace_blind.py --episodes 3 --json /tmp/trace.json -- eval.agent=replay \
        tactile.width=64 tactile.height=64 data.root=/tmp/unc/data

A learned policy: ``--policy <run>/bc/policy.pt -- eval.agent=policy`` with the overrides of
the run that trained it. Each step also records both tips' deepest taxel, so a summary says
how hard the tips pressed when the object was first held and when it slipped.

``--only 75,91`` traces only those episode indices (of the first ``--episodes``), whose
seeds and plans are the evaluation's: a single loss of a 100-episode run traced in seconds.

``--timeline`` also prints each episode's course, one line at every change of the
scripted expert's phase (for other agents, of which tips touch the object: ``touch_L-``)
and every 0.5 s: the tips' heights and gap, the object's position and lift, the
tip-object contacts and the deepest taxels (millimetres), e.g. the expert on the slim
marker with the arms:

    python tools/trace_blind.py --episodes 2 --timeline -- eval.agent=expert robot=panda \
        "eval.protocols=[unseen_objects]" "eval.objects=[marker]" tactile.width=64 tactile.height=64
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tactile_lfd.config import compose  # noqa: E402
from tactile_lfd.demos.base import rollout  # noqa: E402
from tactile_lfd.evaluation.agents import AGENTS  # noqa: E402
from tactile_lfd.evaluation.protocols import plan  # noqa: E402
from tactile_lfd.evaluation.schema import agent_kind  # noqa: E402
from tactile_lfd.sim import load  # noqa: E402
from tactile_lfd.sim.scene import SIDES  # noqa: E402

TIMELINE_PERIOD = 0.5
"""Seconds between the timeline's lines when nothing changes."""


def touching_sides(touch: list[bool]) -> str:
    """``L``, ``R`` for the tips that touch the object, ``-`` for those that do not."""
    return "".join("LR"[i] if touching else "-" for i, touching in enumerate(touch))


def phase_of(agent, row: dict) -> str:
    """The scripted expert's phase, or for other agents which tips touch the object."""
    phase = getattr(getattr(agent, "demonstrator", None), "phase", None)
    return phase.value if phase is not None else "touch_" + touching_sides(row["touch"])


def timeline(rows: list[dict]) -> list[str]:
    """The lines of an episode's course (module docstring): millimetres, seconds."""
    lines, last_phase, last_t = [], None, -np.inf
    for r in rows:
        if r["phase"] == last_phase and r["t"] < last_t + TIMELINE_PERIOD - 1e-9:
            continue
        last_phase, last_t = r["phase"], r["t"]
        z, obj = (v * 1e3 for v in r["tip_z"]), [v * 1e3 for v in r["obj"]]
        lines.append(
            "t={:5.2f} {:14s} tips z {:5.1f} {:5.1f} gap {:5.1f} | object {:6.1f} {:6.1f} {:5.1f} "
            "lift {:5.1f} | contacts {} depth {:.2f} {:.2f}".format(
                r["t"], r["phase"], *z, r["gap"] * 1e3, *obj, r["lift"] * 1e3,
                touching_sides(r["touch"]),
                *(d * 1e3 for d in r["depth"])))
    return lines


def selected(specs: list, only: str | None) -> list:
    """The episode specs whose ``index`` is in ``only`` (comma-separated), or all of them.

    Raises:
        ValueError: If ``only`` names an index that no spec has.
    """
    if only is None:
        return specs
    wanted = {int(i) for i in only.split(",")}
    missing = wanted - {spec.index for spec in specs}
    if missing:
        raise ValueError(f"--only {only}: no episode {sorted(missing)} among the first "
                         f"{max(spec.index for spec in specs) + 1}; raise --episodes")
    return [spec for spec in specs if spec.index in wanted]


def trace_episode(cfg, spec, agent, with_timeline: bool = False) -> dict:
    """One episode's privileged trace, summarised (with its ``timeline`` lines if asked)."""
    env = load(spec.task, seed=spec.seed, tactile=cfg.tactile, robot=cfg.robot, **spec.settings)
    rows: list[dict] = []

    def on_step(time_step, action) -> None:
        physics = env.physics
        poses = physics.ee_poses()
        obj = physics.object_pose()
        rows.append({
            "t": float(physics.data.time),
            "obj": obj[:3].tolist(),
            "lift": physics.object_lift(),
            "tip_z": poses[:, 2].tolist(),
            "gap": float(np.linalg.norm(poses[1, :3] - poses[0, :3])),
            "tips_mid_x": float(poses[:, 0].mean()),
            "touch": [physics.tip_contacts(s) > 0 for s in SIDES],
            "depth": [float(env.task.last_taxels[s].depth.max()) for s in SIDES],
            "held": env.task.is_held(physics),
            "uncertainty": env.task.rig.summary() if env.task.rig is not None else None,
        })
        rows[-1]["phase"] = phase_of(agent, rows[-1])

    agent.start_episode(spec.index)
    rollout(env, agent, seed=spec.seed, on_step=on_step)
    start = rows[0]["obj"]
    both = next((r for r in rows if all(r["touch"])), None)
    held = next((r for r in rows if r["held"]), None)
    summary = {
        "protocol": spec.protocol,
        "index": spec.index,
        "group": spec.group,
        "outcome": env.task.outcome.value,
        "start_xy_mm": [round(v * 1e3, 1) for v in start[:2]],
        "uncertainty": rows[0]["uncertainty"],
    }
    if both is not None:
        summary["first_both_contact"] = {
            "t": round(both["t"], 2),
            "obj_xy_mm": [round(v * 1e3, 1) for v in both["obj"][:2]],
            "tips_mid_x_mm": round(both["tips_mid_x"] * 1e3, 1),
            "tip_z_mm": [round(v * 1e3, 2) for v in both["tip_z"]],
            "gap_mm": round(both["gap"] * 1e3, 1),
        }
    if held is not None:
        summary["first_held"] = {
            "t": round(held["t"], 2),
            "obj_xy_mm": [round(v * 1e3, 1) for v in held["obj"][:2]],
            "pushed_x_mm": round((held["obj"][0] - start[0]) * 1e3, 1),
            "depth_mm": [round(v * 1e3, 2) for v in held["depth"]],
        }
        after = [r for r in rows if r["t"] > held["t"]]
        released = next((r for r in after if not r["held"]), None)
        if released is not None:
            later = [r for r in after if r["t"] >= released["t"]]
            low = min(later, key=lambda r: r["lift"])
            summary["after_release"] = {
                "t": round(released["t"], 2),
                "depth_mm": [round(v * 1e3, 2) for v in released["depth"]],
                "lowest_lift_mm": round(low["lift"] * 1e3, 1),
                "landed_xy_mm": [round(v * 1e3, 1) for v in low["obj"][:2]],
                "tips_mid_x_mm": round(low["tips_mid_x"] * 1e3, 1),
                "gap_at_landing_mm": round(low["gap"] * 1e3, 1),
                "touch_at_landing": low["touch"],
                "regrasped": any(r["held"] for r in later[later.index(low):]),
            }
    summary["max_lift_mm"] = round(max(r["lift"] for r in rows) * 1e3, 1)
    if with_timeline:
        summary["timeline"] = timeline(rows)
    return summary


def main() -> None:
    """Trace the episodes the command line selects; print one JSON line each."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--policy", type=Path, default=None,
                        help="a trained policy file (bc/policy.pt), for eval.agent=policy")
    parser.add_argument("--timeline", action="store_true",
                        help="print each episode's course (module docstring)")
    parser.add_argument("--only", default=None,
                        help="comma-separated episode indices to trace (of the first --episodes)")
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    cfg = compose([*args.overrides, f"eval.episodes={args.episodes}"])
    agent = AGENTS[agent_kind(cfg).value](cfg, args.policy)
    out = []
    for spec in selected(plan(cfg), args.only):
        summary = trace_episode(cfg, spec, agent, args.timeline)
        for line in summary.get("timeline", []):
            print(line)
        print(json.dumps({k: v for k, v in summary.items() if k != "timeline"}), flush=True)
        out.append(summary)
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
