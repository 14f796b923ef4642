"""docker/Dockerfile installs exactly as `make venv` does and runs the walkman CLI.

No Docker engine is needed: the Dockerfile, Makefile and .ci/run are read as text.
"""

from __future__ import annotations

import json
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _instructions(path: pathlib.Path) -> list[tuple[str, str]]:
    """(INSTRUCTION, arguments) pairs, with continuation lines joined and comments dropped."""
    logical, current = [], ""
    for line in path.read_text().splitlines():
        if not current and line.lstrip().startswith("#"):
            continue
        if line.rstrip().endswith("\\"):
            current += line.rstrip()[:-1] + " "
            continue
        current += line
        if current.strip():
            logical.append(current.strip())
        current = ""
    pairs = []
    for item in logical:
        keyword, _, rest = item.partition(" ")
        pairs.append((keyword.upper(), rest.strip()))
    return pairs


DOCKER = _instructions(ROOT / "docker" / "Dockerfile")
RUNS = [args for keyword, args in DOCKER if keyword == "RUN"]


def _makefile_default_python() -> str:
    match = re.search(r"^PYTHON\s*\?=\s*(\S+)", (ROOT / "Makefile").read_text(), re.M)
    assert match, "Makefile must define PYTHON ?= python3.X"
    return match.group(1)


def test_makefile_has_the_targets() -> None:
    text = (ROOT / "Makefile").read_text()
    for target in ("venv", "demo", "test", "bench", "clean"):
        assert re.search(rf"^{target}:", text, re.M), f"no `{target}` target"


def test_image_installs_with_make_venv() -> None:
    assert any(re.search(r"\bmake\b(\s+-\S+)*\s+venv\b", run) for run in RUNS), RUNS


def test_image_has_no_install_steps_of_its_own() -> None:
    for run in RUNS:
        rest = re.sub(r"\bmake\b(\s+-\S+)*\s+venv\b", "", run)
        assert not re.search(r"\bpip3?\b|-m\s+(pip|venv)\b", rest), (
            f"install steps belong in the Makefile (`make venv`), not the Dockerfile: {run}"
        )


def test_image_copies_the_checkout_into_workdir() -> None:
    workdir = [args for keyword, args in DOCKER if keyword == "WORKDIR"]
    assert workdir and workdir[-1].rstrip("/") == "/opt/walkman", (
        "README mounts results at /opt/walkman/runs"
    )
    assert any(keyword == "COPY" and args.split()[0] == "." for keyword, args in DOCKER)


def test_image_python_is_the_makefile_python() -> None:
    base = next(args for keyword, args in DOCKER if keyword == "FROM")
    version = _makefile_default_python().removeprefix("python")
    assert re.match(rf"python:{re.escape(version)}(\.\d+)?-", base), (base, version)


def test_image_has_the_build_tools() -> None:
    apt = " ".join(run for run in RUNS if "apt-get install" in run)
    for tool in ("gcc", "g++", "cmake", "make", "git"):
        assert re.search(rf"(^|\s){re.escape(tool)}(\s|$)", apt), f"apt-get install lacks {tool}"


def test_entrypoint_is_the_walkman_cli() -> None:
    entry = [args for keyword, args in DOCKER if keyword == "ENTRYPOINT"]
    assert len(entry) == 1
    argv = json.loads(entry[0])
    assert pathlib.PurePosixPath(argv[0]).name == "walkman"
    assert ".venv/bin/" in argv[0]
    workdir = [args for keyword, args in DOCKER if keyword == "WORKDIR"][-1]
    assert argv[0] == f"{workdir.rstrip('/')}/.venv/bin/walkman", (argv, workdir)


def test_readme_shows_build_and_mounted_run() -> None:
    readme = (ROOT / "docker" / "README.md").read_text()
    assert "docker build" in readme and "-f docker/Dockerfile" in readme
    assert re.search(
        r"docker run --rm -v \S+:/opt/walkman/runs walkman run scenarios/\S+\.yaml"
        r" --out /opt/walkman/runs/",
        readme,
    )


def test_ci_runs_make_test() -> None:
    text = (ROOT / ".ci" / "run").read_text()
    assert text.startswith("#!/usr/bin/env bash") or text.startswith("#!/bin/bash")
    assert "set -euo pipefail" in text
    assert re.search(r"^\s*(stage\s+\S+\s+)?make\b.*\btest\b", text, re.M)


def test_ci_lints_and_type_checks_before_the_tests() -> None:
    """.ci/run: set-up, `ruff check .`, `ruff format --check .`, `mypy`, then `make test`."""
    text = (ROOT / ".ci" / "run").read_text()
    name = r"^\s*stage\s+(\"[^\"]*\"|\S+)\s+"
    order = [
        name + r"make\s+venv\s*$",
        name + r"\S*ruff\s+check\s+\.",
        name + r"\S*ruff\s+format\s+--check\s+\.",
        name + r"\S*mypy\s*$",
        name + r"make\s+test\b",
    ]
    positions = []
    for pattern in order:
        match = re.search(pattern, text, re.M)
        assert match, f".ci/run has no stage matching {pattern}"
        positions.append(match.start())
    assert positions == sorted(positions), "the stages are out of order"
    assert 'echo "ci: == $name' in text, "each stage prints its name and time"


def test_image_has_what_the_readme_says_a_machine_needs() -> None:
    """The README's prerequisites line, tool by tool, is what the image installs (or builds on)."""
    readme = (ROOT / "README.md").read_text()
    need = re.search(r"^Needs Python (3\.\d+)[^,]*, (.+?)(?:; nothing else|\.$)", readme, re.M)
    assert need, "README must say what a machine needs: 'Needs Python 3.X ..., <tools>'"
    base = next(args for keyword, args in DOCKER if keyword == "FROM")
    assert base.startswith(f"python:{need.group(1)}"), (base, need.group(1))
    apt = " ".join(run for run in RUNS if "apt-get install" in run).split()
    tools = re.findall(r"[A-Za-z][\w+]*", re.sub(r"≥\s*[\d.]+|\band\b", " ", need.group(2)))
    for tool in tools:
        for name in tool.lower().split("/") if "/" in tool else [tool.lower()]:
            assert name in apt, f"README needs {tool}; the image does not apt-get install {name}"


def test_readme_install_is_the_images_install() -> None:
    """README's two commands both run `make venv`, the one recipe the image runs too."""
    text = (ROOT / "Makefile").read_text()
    for target in ("demo", "test"):
        deps = re.search(rf"^{target}:(.*)$", text, re.M)
        assert deps and "venv" in deps.group(1).split(), f"`make {target}` must depend on venv"
    readme = (ROOT / "README.md").read_text()
    assert re.search(r"^make demo\b", readme, re.M) and re.search(r"^make test\b", readme, re.M)
