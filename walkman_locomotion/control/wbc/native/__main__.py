"""`python -m walkman_locomotion.control.wbc.native`: build the compiled WBC kernel (make venv)."""

from __future__ import annotations

import sys
import time

from walkman_locomotion.control.wbc.native.kernel import NativeBuildError, build, library_path


def main() -> int:
    """Build unless built; print where. Exit 0 also without a compiler (the Python QP runs)."""
    t0 = time.monotonic()
    try:
        path = library_path()
        if path.exists():
            print(f"native WBC kernel: {path} (up to date)")
            return 0
        path = build(verbose=True)
    except NativeBuildError as exc:
        print(f"native WBC kernel NOT built, the controller will run the Python QP: {exc}")
        return 0
    print(f"native WBC kernel: built {path} in {time.monotonic() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
