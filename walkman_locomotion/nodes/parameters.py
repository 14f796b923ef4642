"""The nodes' own parameters, one frozen dataclass per node (their algorithms' are elsewhere).

Each node declares its dataclass's fields as ROS parameters (`walkman_msgs_py.params`), next to
those of its algorithm's config; `orchestrator.registry` names both, so a scenario's parameters
are checked before any process starts.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import cast

from walkman_description.params import DEFAULT_FOOT_SIZE
from walkman_locomotion.exceptions import ConfigError
from walkman_locomotion.planning.forward_model.touchdown_correction import ForwardModelConfig
from walkman_locomotion.planning.walking_pattern import WalkingPatternConfig as PatternConfig


def foot_size_pair(foot_size: Sequence[float]) -> tuple[float, float]:
    """A `foot_size` parameter (a ROS double array) as walkman_description's (length, width) [m].

    The tuple of its entries, unchecked: walkman_description rejects one that is not two positive
    lengths, with the value in its message.
    """
    return cast("tuple[float, float]", tuple(foot_size))


@dataclass(frozen=True)
class WbcNodeConfig:
    """The wbc node's own parameters: how it waits for the planner's references (lockstep)."""

    reference_lockstep: bool = False  # tick k waits for the reference of an estimate before
    reference_lag: int = 1  # [ticks] lockstep: tick k uses the reference of the estimate of k - lag
    # [s] lockstep: the planner answers the first estimate of each period (its `reference_period`)
    reference_period: float = 0.0
    reference_timeout: float = 10.0  # [s] wall clock, then the latest reference is used (logged)
    estimate_readers: int = 1  # lockstep: the first tick waits for this many estimate readers

    def __post_init__(self) -> None:
        """Reject a non-positive timeout, reader count or lag, a period outside [0, 0.1] s."""
        if not (
            self.reference_timeout > 0.0
            and self.estimate_readers >= 1
            and self.reference_lag >= 1
            and 0.0 <= self.reference_period <= 0.1
        ):
            raise ConfigError(
                "reference_timeout > 0 s, estimate_readers >= 1, reference_lag >= 1 "
                f"and reference_period in [0, 0.1] s expected: {self}"
            )


@dataclass(frozen=True)
class MpcPlannerConfig:
    """MPC planner node parameters: the plot topics' rate and the walking pattern generator.

    `decision_period` is the footstep planner's (lockstep): a plan that merged a foothold
    correction while a step is walked is then taken `plan_delay` after the decision instant it was
    made at (`planning.footsteps.decisions.plan_decided_at`), which needs plan_delay <= half of it.
    """

    plot_rate: float = 10.0  # [Hz] of sim time, /mpc/zmp_reference and /mpc/com_path
    plan_delay: float = 0.0  # [s] sim time from a started plan's making to its hand-over
    # [s] sim time: the first estimate of each period is answered (0: every estimate); the wbc's
    # `reference_period` must be the same in lockstep
    reference_period: float = 0.0
    decision_period: float = 0.0  # [s] the footstep planner's decision grid (0: none)
    walking: PatternConfig = field(default_factory=PatternConfig)

    def __post_init__(self) -> None:
        """Reject a rate <= 0, a delay outside [0, 1] s or over half the decision period, etc."""
        if not (
            self.plot_rate > 0.0
            and 0.0 <= self.plan_delay <= 1.0
            and 0.0 <= self.reference_period <= 0.1
            and 0.0 <= self.decision_period <= 1.0
            and (self.decision_period == 0.0 or self.plan_delay <= 0.5 * self.decision_period)
        ):
            raise ConfigError(
                "plot_rate > 0 Hz, plan_delay in [0, 1] s and <= decision_period / 2, "
                f"reference_period in [0, 0.1] s, decision_period in [0, 1] s expected: {self}"
            )


@dataclass(frozen=True)
class FootstepPlannerNodeConfig:
    """The node's own parameter (the algorithm's are FootstepSequencerConfig)."""

    decision_period: float = 0.0  # [s] sim time grid of input handling (0: any tick)

    def __post_init__(self) -> None:
        """Reject a negative period."""
        if not 0.0 <= self.decision_period <= 1.0:
            raise ConfigError(f"decision_period = {self.decision_period} s: expected in [0, 1]")


@dataclass(frozen=True)
class ForwardModelReplannerNodeConfig:
    """Node parameters: the check rate and the replanner's configuration."""

    rate: float = 100.0  # [Hz] of the node clock (sim time under the orchestrator)
    model: ForwardModelConfig = field(default_factory=ForwardModelConfig)

    def __post_init__(self) -> None:
        """Reject a non-positive rate."""
        if not self.rate > 0.0:
            raise ConfigError(f"rate must be > 0 Hz, got {self.rate}")


@dataclass(frozen=True)
class ScenarioNodeConfig:
    """Scenario node parameters.

    Attributes:
        variant: robot variant whose URDF is published.  foot_size: (length, width) [m].
        urdf_file: publish this file instead of generating the URDF ('' = generate).
        commands: the schedule, JSON (written by the orchestrator).
        cmd_vel_period: [s] sim-time period of /cmd_vel re-sends (0 = send once).
        clock_poll_period: [s] wall time between takes of the latest /clock.
    """

    variant: str = "lower_body"
    foot_size: tuple[float, ...] = DEFAULT_FOOT_SIZE  # [m]
    urdf_file: str = ""
    commands: str = "[]"
    cmd_vel_period: float = 0.1  # [s]
    clock_poll_period: float = 0.002  # [s] wall

    def __post_init__(self) -> None:
        """Reject a non-positive clock poll period."""
        if not self.clock_poll_period > 0.0:
            raise ConfigError(f"clock_poll_period > 0 s expected: {self.clock_poll_period}")
