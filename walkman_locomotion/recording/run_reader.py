"""A run's `run.mcap` as topic times, counts and decoded messages (cached), read by `mcap_io`.

Messages decode from the schemas embedded in the file (`mcap_ros2`, through `mcap_io`). A file
whose recorder was killed has no summary section; it is read record by record up to the last
complete chunk (`complete` is False then) and `mcap_io.recover_mcap` rewrites it into a
finalized file.
"""

from __future__ import annotations

from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from walkman_locomotion.recording import mcap_io

NS = 1e-9


class RunRecording:
    """Lazy, cached access to one `run.mcap`.

    Attributes:
        path: the file.
        complete: False when the file lacks its summary (killed recorder): read tolerantly.
    """

    path: Path
    complete: bool

    def __init__(self, path: Path | str) -> None:
        """Build it (see the class docstring)."""
        p = Path(path)
        if not p.is_file():
            raise FileNotFoundError(f"no recording at {p}")
        self.path = p
        self.complete = mcap_io.is_complete(p)
        self._decoded: dict[str, list[tuple[float, Any]]] = {}

    def _raw(self, topics: list[str] | None = None) -> Any:
        return mcap_io.iter_raw(self.path, topics, tolerant=not self.complete)

    @cached_property
    def _index(self) -> tuple[dict[str, str], dict[str, np.ndarray]]:
        """One pass without decoding: topic -> type, topic -> sorted log times [s]."""
        types: dict[str, str] = {}
        times: dict[str, list[int]] = {}
        for raw in self._raw():
            types.setdefault(raw.topic, raw.type)
            times.setdefault(raw.topic, []).append(raw.log_time)
        return types, {k: np.sort(np.asarray(v, dtype=np.int64)) * NS for k, v in times.items()}

    @property
    def topics(self) -> dict[str, str]:
        """Topic -> ROS type ('pkg/msg/Name') of every topic with at least one message."""
        return dict(self._index[0])

    def counts(self) -> dict[str, int]:
        """Topic -> number of messages."""
        return {k: int(v.size) for k, v in self._index[1].items()}

    def times(self, topic: str) -> np.ndarray:
        """Sorted log times [s] of `topic` ((0,) if absent)."""
        return self._index[1].get(topic, np.zeros(0))

    def sim_span(self) -> tuple[float, float]:
        """(first, last) sim time [s] of /clock, else of all messages; (0, 0) for an empty file."""
        t = self.times("/clock")
        if t.size == 0:
            all_t = [v for v in self._index[1].values() if v.size]
            if not all_t:
                return 0.0, 0.0
            t = np.concatenate(all_t)
        return float(t.min()), float(t.max())

    def messages(self, topic: str) -> list[tuple[float, Any]]:
        """(log time [s], decoded message) of `topic` in time order (cached).

        Messages without a decodable schema are left out.
        """
        if topic not in self._decoded:
            decoders = mcap_io.Decoders()
            out: list[tuple[float, Any]] = []
            for raw in self._raw([topic]):
                decode = decoders.decoder(raw)
                if decode is not None:
                    out.append((raw.log_time * NS, decode(raw.data)))
            out.sort(key=lambda x: x[0])
            self._decoded[topic] = out
        return self._decoded[topic]


__all__ = ["RunRecording"]
