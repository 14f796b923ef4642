"""The feet: box geometry and the support rectangle, one definition for everybody.

The sole frames ``l_sole`` / ``r_sole`` lie on the bottom face of the foot box (z up, x forward,
axes parallel to the foot links). In the sole frame the default left footprint spans
x in [-0.16, 0.16] m and y in [-0.07, 0.09] m (the original's foot corner frames); the right one
is its mirror image. Other foot sizes keep the same centre, (0, +-0.01) m.
"""

import math

from walkman_description.errors import DescriptionError
from walkman_description.params import DEFAULT_FOOT_SIZE, FOOT_BOX_HEIGHT, FOOT_CENTER_Y_LEFT

SIDES = ("left", "right")
SOLE_FRAMES = {"left": "l_sole", "right": "r_sole"}


def check_foot_size(foot_size: tuple[float, float]) -> tuple[float, float]:
    """Validate a foot size and return it as a tuple of two floats.

    Args:
        foot_size: (length along x, width along y) of the foot box [m].

    Returns:
        (length, width) [m].

    Raises:
        DescriptionError: not two finite positive numbers.
    """
    try:
        length, width = (float(v) for v in foot_size)
    except (TypeError, ValueError) as exc:
        raise DescriptionError(
            f"foot_size must be (length, width) in m, got {foot_size!r}"
        ) from exc
    if not all(math.isfinite(v) and v > 0.0 for v in (length, width)):
        raise DescriptionError(f"foot_size must be two positive lengths in m, got {foot_size!r}")
    return length, width


def _side_sign(side: str) -> float:
    if side not in SIDES:
        raise DescriptionError(f"side must be one of {SIDES}, got {side!r}")
    return 1.0 if side == "left" else -1.0


def sole_rectangle(
    side: str, foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE
) -> tuple[float, float, float, float]:
    """The support rectangle of one foot in its sole frame.

    This is the single definition of the support area (CoP checks, MPC, WBC use it).

    Args:
        side: ``"left"`` or ``"right"``.
        foot_size: (length, width) of the foot box [m].

    Returns:
        (x_min, x_max, y_min, y_max) in the sole frame [m].

    Raises:
        DescriptionError: unknown side or bad foot size.
    """
    sign = _side_sign(side)
    length, width = check_foot_size(foot_size)
    y_center = sign * FOOT_CENTER_Y_LEFT
    return (-0.5 * length, 0.5 * length, y_center - 0.5 * width, y_center + 0.5 * width)


def foot_box(
    side: str, foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The foot collision box, placed in the sole frame.

    Args:
        side: ``"left"`` or ``"right"``.
        foot_size: (length, width) of the box [m]; its height is the original's 0.015 m.

    Returns:
        (full sizes (x, y, z) [m], box centre in the sole frame [m]); the bottom face is z = 0.
    """
    sign = _side_sign(side)
    length, width = check_foot_size(foot_size)
    center = (0.0, sign * FOOT_CENTER_Y_LEFT, 0.5 * FOOT_BOX_HEIGHT)
    return (length, width, FOOT_BOX_HEIGHT), center
