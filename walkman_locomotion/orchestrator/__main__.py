"""`python -m walkman_locomotion.orchestrator` = the `walkman` command."""

import sys

from walkman_locomotion.orchestrator.cli import main

sys.exit(main())
