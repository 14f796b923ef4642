"""Export the WALK-MAN URDF and MJCF.

Usage: ``walkman description export --variant V [--foot-size L W] DIR``.
"""

import argparse
import sys
from collections.abc import Sequence

from walkman_description.errors import DescriptionError
from walkman_description.export import export
from walkman_description.params import DEFAULT_FOOT_SIZE
from walkman_description.tree import VARIANTS


def build_parser(prog: str = "walkman description") -> argparse.ArgumentParser:
    """The argument parser of the ``description`` subcommand."""
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    export_cmd = commands.add_parser(
        "export", help="write walkman_<variant>.urdf and walkman_<variant>.xml into DIR"
    )
    export_cmd.add_argument("--variant", choices=VARIANTS, default="lower_body")
    export_cmd.add_argument(
        "--foot-size",
        nargs=2,
        type=float,
        metavar=("LENGTH", "WIDTH"),
        default=DEFAULT_FOOT_SIZE,
        help="foot box length and width in m (default: %(default)s; narrow feet: 0.32 0.02)",
    )
    export_cmd.add_argument("dir", metavar="DIR", help="output directory (created if missing)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI.

    Args:
        argv: arguments after ``walkman description`` (default: ``sys.argv[1:]``).

    Returns:
        Process exit code (0 on success, 2 on a bad argument).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        paths = export(args.variant, args.dir, tuple(args.foot_size))
    except DescriptionError as exc:
        parser.error(str(exc))
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
