"""`python -m walkman_locomotion.tools.replay`: the `walkman replay` command."""

import sys

from walkman_locomotion.tools.replay.cli import main

if __name__ == "__main__":
    sys.exit(main())
