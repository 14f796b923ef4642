"""Write the URDF and MJCF of a variant to a directory."""

import logging
from pathlib import Path

from walkman_description.models import mjcf_string, urdf_string
from walkman_description.params import DEFAULT_FOOT_SIZE

_LOG = logging.getLogger(__name__)


def export(
    variant: str, out_dir: str | Path, foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE
) -> tuple[Path, Path]:
    """Write ``walkman_<variant>.urdf`` and ``walkman_<variant>.xml`` into ``out_dir``.

    Args:
        variant: ``"lower_body"`` or ``"full_body"``.
        out_dir: target directory (created if missing).
        foot_size: (length, width) of the foot boxes [m].

    Returns:
        (URDF path, MJCF path).

    Raises:
        DescriptionError: unknown variant or bad foot size (nothing is written).
    """
    urdf, mjcf = urdf_string(variant, foot_size), mjcf_string(variant, foot_size)  # validates
    directory = Path(out_dir)
    directory.mkdir(parents=True, exist_ok=True)
    urdf_path = directory / f"walkman_{variant}.urdf"
    mjcf_path = directory / f"walkman_{variant}.xml"
    urdf_path.write_text(urdf, encoding="utf-8")
    mjcf_path.write_text(mjcf, encoding="utf-8")
    _LOG.info("wrote %s and %s", urdf_path, mjcf_path)
    return urdf_path, mjcf_path
