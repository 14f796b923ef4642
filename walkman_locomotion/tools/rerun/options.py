"""What to re-run and how (`RerunOptions`), and what a re-run did (`RerunResult`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from walkman_locomotion.tools.rerun.comparison import TopicDiff

IGNORED = ("/rosout", "/parameter_events")  # every node has them; never inputs nor outputs
MODES = ("auto", "lockstep", "timed")


@dataclass(frozen=True)
class RerunOptions:
    """What to re-run and how.

    Attributes:
        node: registry key (`walkman_locomotion.orchestrator.registry.NODE_MODULES`) or a module
            with a `main()` runnable by `python -m` (its last name component is the node name).
        overrides: parameters set on top of the original ones (values as YAML would parse them).
        outputs: the node's output topics (None: the topic table's rows it publishes, plus whatever
            it advertises once started).
        out: output MCAP (None: `rerun_KEY.mcap` beside the recording).
        params_file: parameters of the original run (None: `RUN_DIR/params/KEY.yaml` if it exists).
        mode: 'lockstep' publishes the next /clock tick only once the node answered the previous
            one on `lockstep_topic` (stamp >= tick; the bridge's protocol, for controllers), as fast
            as the node goes; 'timed' replays with the recorded timing scaled by `rate` (planners);
            'auto' = lockstep when the node outputs /joint_command.
        lockstep_topic: output whose stamp answers a tick (None: /joint_command, else the first
            stamped output).
        lockstep_timeout: wall time to wait for an answer before going on (counted) [s].
        rate: replay speed factor in 'timed' mode [-] (< 1 gives a slow node more time per tick).
        prefix: topic prefix of the new outputs.
        ready_timeout: how long the node may take to start [s].
        settle: wall time without new outputs after the last input before the node is stopped [s].
    """

    node: str
    overrides: dict[str, Any] = field(default_factory=dict)
    outputs: tuple[str, ...] | None = None
    out: Path | None = None
    params_file: Path | None = None
    mode: str = "auto"
    lockstep_topic: str | None = None
    lockstep_timeout: float = 1.0
    rate: float = 1.0
    prefix: str = "/rerun"
    ready_timeout: float = 60.0
    settle: float = 1.0

    def __post_init__(self) -> None:
        """Validate the options."""
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")


@dataclass(frozen=True)
class RerunResult:
    """What a re-run did: output file, topics fed and compared, the differences, the node's log."""

    out: Path
    inputs: list[str]
    outputs: list[str]
    diffs: list[TopicDiff]
    node_log: Path
