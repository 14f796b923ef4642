"""The start-up contract that makes a recording complete (DEVELOPERS.md, "The loop", 4)."""

from __future__ import annotations

import pathlib
from types import SimpleNamespace

from walkman_locomotion.nodes import runtime
from walkman_locomotion.orchestrator.launch import plan_run
from walkman_locomotion.orchestrator.registry import NODE_MODULES, NODE_READY, RECORDER, SIM_BRIDGE
from walkman_locomotion.scenario.loader import load_scenario

ROOT = next(p for p in pathlib.Path(__file__).resolve().parents if (p / "pyproject.toml").exists())


def test_the_orchestrator_waits_for_the_line_the_nodes_print() -> None:
    assert NODE_READY == runtime.READY
    for key in ("standing_controller", "wbc", "scenario", "mpc_planner", "footstep_planner"):
        assert NODE_MODULES[key].ready_line == NODE_READY, key


def test_every_node_but_the_recorder_waits_for_the_recorder(tmp_path: pathlib.Path) -> None:
    stand = load_scenario(ROOT / "scenarios" / "stand.yaml")
    plan = {p.key: p.params for p in plan_run(stand, tmp_path, "lockstep")}
    assert "startup_readers" not in plan[RECORDER]
    assert all(p["startup_readers"] == 1 for k, p in plan.items() if k != RECORDER)
    assert plan[SIM_BRIDGE]["expected_subscribers"] == 1  # the controller: the bridge journals
    over_dds = {p.key: p.params for p in plan_run(stand, tmp_path, "lockstep", journal=False)}
    assert over_dds[SIM_BRIDGE]["expected_subscribers"] == 2  # the controller and the recorder
    assert not any("journal" in p for p in over_dds.values())
    no_recorder = {k: e for k, e in NODE_MODULES.items() if k != RECORDER}
    plan = {p.key: p.params for p in plan_run(stand, tmp_path, "lockstep", no_recorder)}
    assert all(p["startup_readers"] == 0 for p in plan.values())


def test_unmatched_publishers_ignores_rclpys_own() -> None:
    def pub(topic: str, readers: int) -> SimpleNamespace:
        return SimpleNamespace(topic_name=topic, get_subscription_count=lambda: readers)

    node = SimpleNamespace(
        publishers=[
            pub("/parameter_events", 0),
            pub("/rosout", 0),
            pub("/joint_command", 1),
            pub("/wbc/diagnostics", 2),
        ]
    )
    assert runtime.unmatched_publishers(node, 0) == []
    assert runtime.unmatched_publishers(node, 2) == ["/joint_command"]


def test_what_the_nodes_journal_the_recorder_merges_and_does_not_subscribe(
    tmp_path: pathlib.Path,
) -> None:
    walk = load_scenario(ROOT / "scenarios" / "walk_forward.yaml")
    plan = {p.key: p.params for p in plan_run(walk, tmp_path, "lockstep")}
    journaled = {
        k: p["journal_topics"].split(",") for k, p in plan.items() if "journal_topics" in p
    }
    assert journaled == {k: list(NODE_MODULES[k].journaled) for k in journaled}
    assert set(journaled) == {SIM_BRIDGE, "wbc", "mpc_planner"}
    recorder = plan[RECORDER]
    assert set(recorder["exclude"].split(",")) == {t for ts in journaled.values() for t in ts}
    assert recorder["journals"].split(",") == [plan[k]["journal"] for k in journaled]
    assert recorder["journal"].endswith("journals/recorder.journal")  # what it receives waits
    assert "/clock" in recorder["exclude"]  # journaled (the recorder still reads it: time base)
    assert plan["wbc"]["estimate_readers"] == 1  # the planning process; the recorder: journal
