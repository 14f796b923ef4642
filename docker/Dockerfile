# walkman in a container: the same install as a checkout (`make venv`), the walkman CLI as entry point.
#   docker build -t walkman -f docker/Dockerfile .
#   docker run --rm -v "$PWD/runs:/opt/walkman/runs" walkman run scenarios/stand.yaml --out /opt/walkman/runs/stand
# See docker/README.md.
FROM python:3.11-slim-bookworm

# Build tools for the ROS 2 interface package walkman_msgs (compiled from the PyPI ROS wheels).
RUN apt-get update \
    && apt-get install -y --no-install-recommends gcc g++ cmake make git \
    && rm -rf /var/lib/apt/lists/*

ENV PIP_NO_CACHE_DIR=1 \
    PYTHONDONTWRITEBYTECODE=1 \
    ROS_LOG_DIR=/tmp/ros/log \
    MPLCONFIGDIR=/tmp/matplotlib \
    MPLBACKEND=Agg

WORKDIR /opt/walkman
COPY . /opt/walkman
# The one install recipe of the project (Makefile), as on a developer's machine and in CI.
RUN make venv PYTHON=python3.11 \
    && chmod -R a+rX /opt/walkman

ENTRYPOINT ["/opt/walkman/.venv/bin/walkman"]
CMD ["--help"]
