"""``python -m walkman_description export --variant V [--foot-size L W] DIR``."""

import sys

from walkman_description.cli import main

if __name__ == "__main__":
    sys.exit(main())
