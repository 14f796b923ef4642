# walkman: make venv | demo | test | bench | lock | clean | distclean
#
# `make venv` is the ONE place that installs the project (.ci/run and docker/Dockerfile call it):
#   1. create .venv with $(PYTHON) if it is missing, or recreate it if its python is broken;
#   2. build and install the ROS 2 interface package walkman_msgs from the PyPI ROS wheels
#      (non-editable, into the venv root: .venv/lib, .venv/share/walkman_msgs, site-packages);
#   3. install this project editable with its test extra;
#   4. touch .venv/.stamp;
#   5. build the compiled WBC kernel unless built (walkman_locomotion/control/wbc/native, a few
#      minutes, once) and the forward models' compiled query (planning/forward_model, seconds);
#      both kept in ~/.cache/walkman/native, shared by venvs with the same wheels.
# Steps 2-4 run again only when pyproject.toml, constraints.txt or the msg package files are newer
# than the stamp; an existing working venv is updated in place, never deleted.

PYTHON ?= python3.11
VENV ?= .venv
VENV_PY := $(VENV)/bin/python
STAMP := $(VENV)/.stamp
MSG_PKG := walkman_msgs_py/walkman_msgs
MSG_SRCS := $(MSG_PKG)/CMakeLists.txt $(MSG_PKG)/package.xml $(MSG_PKG)/pyproject.toml \
	$(wildcard $(MSG_PKG)/msg/*.msg)
CONSTRAINTS := constraints.txt
# PIP_CONSTRAINT (not -c) so that pip's isolated build environments get the same versions too.
PIP := PIP_CONSTRAINT=$(abspath $(CONSTRAINTS)) PIP_DISABLE_PIP_VERSION_CHECK=1 $(VENV_PY) -m pip
PIP_FLAGS ?= --progress-bar off

.PHONY: venv venv-unlocked demo test bench lock clean distclean

# Serialised with flock: several `make test` at once in one checkout must not pip-install together.
venv:
	@if command -v flock >/dev/null 2>&1; then \
		flock "$(VENV).lock" $(MAKE) --no-print-directory venv-unlocked; \
	else \
		$(MAKE) --no-print-directory venv-unlocked; \
	fi

venv-unlocked:
	@if [ -e "$(VENV)" ] && ! "$(VENV_PY)" -c 'import sys; sys.exit(sys.version_info < (3, 11))' >/dev/null 2>&1; then \
		echo "make venv: $(VENV) has no working python >= 3.11: recreating it"; \
		rm -rf "$(VENV)"; \
	fi
	@$(MAKE) --no-print-directory "$(STAMP)"
	@$(VENV_PY) -m walkman_locomotion.control.wbc.native
	@$(VENV_PY) -m walkman_locomotion.planning.forward_model.build_native

$(STAMP): pyproject.toml $(CONSTRAINTS) $(MSG_SRCS)
	@test -x "$(VENV_PY)" || { echo "make venv: creating $(VENV) with $(PYTHON)"; $(PYTHON) -m venv "$(VENV)"; }
	@echo "make venv: building and installing walkman_msgs (ROS 2 interfaces, about a minute)"
	$(PIP) install $(PIP_FLAGS) "./$(MSG_PKG)"
	@echo "make venv: installing walkman (editable) with the test extra"
	$(PIP) install $(PIP_FLAGS) -e ".[test]"
	@touch "$@"
	@echo "make venv: ready: $(VENV_PY)"

# The main job: WALK-MAN walks 2.4 m on /cmd_vel through the whole graph (scenarios/walk_forward.yaml),
# then the verdict (the CLI's summary: each criterion with its measured value) and where the
# run's files are. Standing alone: `walkman run scenarios/stand.yaml`.
DEMO_SCENARIO ?= scenarios/walk_forward.yaml
DEMO_OUT ?= runs/demo

demo: venv
	@rm -rf "$(DEMO_OUT)"
	@status=0; $(VENV)/bin/walkman run $(DEMO_SCENARIO) --out "$(DEMO_OUT)" --quiet || status=$$?; \
	echo "make demo: the report's plots are in $(DEMO_OUT)/figures/ (the CLI named the rest)"; \
	exit $$status

test: venv
	$(VENV_PY) -m pytest -q --durations=25

bench: venv
	@set -e; found=0; for f in bench/*.py; do \
		[ -e "$$f" ] || continue; found=1; \
		echo "== $$f"; $(VENV_PY) "$$f"; \
	done; [ $$found = 1 ] || echo "make bench: no bench/*.py"

# Re-pin constraints.txt to what the venv holds now (after changing a dependency on purpose).
define LOCK_PY
import importlib.metadata as md
skip = {"pip", "setuptools", "wheel", "walkman", "walkman-msgs"}
pins = {}
for d in md.distributions():
    name = (d.metadata["Name"] or "").lower().replace("_", "-")
    # wheel installs only: the ROS wheels also leave egg-info metadata under other names
    if name and name not in skip and str(getattr(d, "_path", "")).endswith(".dist-info"):
        pins[name] = d.version
print("# Every version `make venv` installs (PIP_CONSTRAINT), as last resolved; written by `make lock`.")
print("# To change a dependency: edit pyproject.toml, delete the lines here that conflict, then")
print("# `make venv && make lock`.")
print("\n".join(f"{n}=={v}" for n, v in sorted(pins.items())))
endef
export LOCK_PY

lock: venv
	$(VENV_PY) -c "$$LOCK_PY" > $(CONSTRAINTS).new
	mv $(CONSTRAINTS).new $(CONSTRAINTS)
	@touch "$(STAMP)"

clean:
	rm -rf runs build _skbuild .pytest_cache .ruff_cache *.egg-info
	find . -path ./.venv -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf "$(VENV)" "$(VENV).lock"
