"""docs/parameters.md lists every node's ROS parameters, generated from the config dataclasses."""

from __future__ import annotations

from walkman_locomotion.orchestrator.launch import config_fields
from walkman_locomotion.orchestrator.registry import NODE_MODULES
from walkman_locomotion.tools.parameters_doc import PAGE, render


def test_page_is_generated_from_the_configs() -> None:
    assert PAGE.read_text() == render(), "run python -m walkman_locomotion.tools.parameters_doc"


def test_every_checked_parameter_is_on_the_page_with_a_meaning_for_the_wbc() -> None:
    page = PAGE.read_text()
    for key, entry in NODE_MODULES.items():
        for name in config_fields(entry.config) if entry.config else ():
            assert f"| `{name}` |" in page, (key, name)
    section = page.split("## `wbc`")[1].split("\n## ")[0]
    rows = [line for line in section.splitlines() if line.startswith("| `")]
    assert rows and all(not line.endswith("|  |") for line in rows)  # every wbc row explained
