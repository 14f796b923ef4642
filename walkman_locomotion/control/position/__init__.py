"""Control of position-controlled joints (thesis §5.1-5.2).

- `com_stabilizer`: q_rev = q_d + k J_com^+ (C_d - C) (eq. 5.1).
- `impedance`: quasi-static Cartesian impedance in the pelvis frame (eq. 5.2-5.3), IPM gait.
- `ipm`: LIPM versus IPM walking patterns (§5.2.2, Fig. 5-3/5-4), straight-leg ZMP (§5.3.3).
"""

from walkman_locomotion.control.position.com_stabilizer import ComStabilizer, ComStabilizerConfig
from walkman_locomotion.control.position.impedance import (
    CartesianImpedance,
    ImpedanceConfig,
    IpmGait,
    IpmGaitConfig,
)

__all__ = [
    "CartesianImpedance",
    "ComStabilizer",
    "ComStabilizerConfig",
    "ImpedanceConfig",
    "IpmGait",
    "IpmGaitConfig",
]
