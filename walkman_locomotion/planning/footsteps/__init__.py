"""Footsteps (thesis §3.2.1, eq. 3.6): where the feet go, when, and how the swing foot gets there.

- `velocity`: footsteps from a velocity command with turning (eq. 3.6); footstep-plan validation.
- `sequencer`: the walking timeline: which footsteps are walked, lift-off and touch-down times.
- `corrections`: foothold corrections (thesis ch. 4) merged into the active plan, clamped to reach.
- `decisions`: the lockstep decision grid: when inputs and corrections are applied.
- `contact_schedule`: timed double/single-support phases, their polygons and ZMP references.
- `swing`: swing-foot trajectories from lift-off to touch-down.
"""

from walkman_locomotion.planning.footsteps.contact_schedule import (
    ContactPhase,
    ContactSchedule,
    FootPose,
    Support,
)
from walkman_locomotion.planning.footsteps.sequencer import (
    FootstepSequencer,
    FootstepSequencerConfig,
)
from walkman_locomotion.planning.footsteps.swing import FootTrajectoryPoint, SwingTrajectory
from walkman_locomotion.planning.footsteps.velocity import (
    Footstep,
    FootstepConfig,
    FootstepGenerator,
    validate_footsteps,
)

__all__ = [
    "ContactPhase",
    "ContactSchedule",
    "FootPose",
    "FootTrajectoryPoint",
    "Footstep",
    "FootstepConfig",
    "FootstepGenerator",
    "FootstepSequencer",
    "FootstepSequencerConfig",
    "Support",
    "SwingTrajectory",
    "validate_footsteps",
]
