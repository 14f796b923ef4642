"""`python -m walkman_locomotion.tools.rerun`: the `walkman rerun` command."""

import sys

from walkman_locomotion.tools.rerun.cli import main

if __name__ == "__main__":
    sys.exit(main())
