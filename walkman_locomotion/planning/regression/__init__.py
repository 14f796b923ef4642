"""Model-free foot placement by online regression (thesis ch. 2, eq. 2.2-2.5).

- `foot_placement`: the regression with its queue filter (2.3-2.4), Raibert's law (2.2) and the
  tuned hopper law (2.5) as baselines.
"""

from walkman_locomotion.planning.regression.foot_placement import (
    FootPlacementRegression,
    RegressionConfig,
    raibert_placement,
    tuned_hopper_placement,
)

__all__ = [
    "FootPlacementRegression",
    "RegressionConfig",
    "raibert_placement",
    "tuned_hopper_placement",
]
