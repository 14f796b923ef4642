"""`python -m walkman_locomotion.planning.forward_model.build_native`: compile the default queries.

Builds the compiled Algorithm 1 (`codegen.py`) of the default sagittal and lateral models (the
replanner's), unless built; for `make venv`. Exits 0 also without a compiler (the planners then
run casadi's path).
"""

from __future__ import annotations

import sys

from walkman_locomotion.planning.forward_model.codegen import NativeBuildError, build
from walkman_locomotion.planning.forward_model.lateral import LateralModel
from walkman_locomotion.planning.forward_model.sagittal import SagittalModel


def main() -> int:
    """Build unless built; print where."""
    for model in (SagittalModel(), LateralModel()):
        try:
            print(f"forward-model query: {build(model, verbose=True)}")
        except NativeBuildError as exc:
            print(f"forward-model query NOT built, the planner will run casadi's path: {exc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
