"""Gymnasium spaces from the Rust core's space specs, and the views that cut a flat
observation into a dict one (no copy)."""

from __future__ import annotations

from typing import Any, Dict, List, Tuple

import numpy as np
from gymnasium import spaces


def box_from_spec(spec: Dict[str, Any]) -> spaces.Box:
    return spaces.Box(
        low=np.asarray(spec["low"], dtype=np.float32),
        high=np.asarray(spec["high"], dtype=np.float32),
        shape=tuple(spec["shape"]),
        dtype=np.float32,
    )


def space_from_spec(spec: Dict[str, Any]) -> spaces.Space:
    kind = spec["type"]
    if kind == "discrete":
        return spaces.Discrete(int(spec["n"]))
    if kind == "box":
        return box_from_spec(spec)
    if kind == "dict":
        return spaces.Dict([(name, box_from_spec(b)) for name, b in spec["fields"]])
    raise ValueError(f"unknown space spec {kind!r}")


class FlatLayout:
    """Where each field of a dict observation sits in the flat buffer."""

    def __init__(self, spec: Dict[str, Any]):
        self.is_dict = spec["type"] == "dict"
        self.fields: List[Tuple[str, int, int, Tuple[int, ...]]] = []
        start = 0
        if self.is_dict:
            for name, b in spec["fields"]:
                shape = tuple(b["shape"])
                size = int(np.prod(shape)) if shape else 1
                self.fields.append((name, start, start + size, shape))
                start += size
        else:
            shape = tuple(spec["shape"])
            start = int(np.prod(shape))
            self.shape = shape
        self.size = start

    def single(self, flat: np.ndarray):
        """One observation (1-D flat array) as the space's value."""
        if not self.is_dict:
            return flat.reshape(self.shape)
        return {name: flat[a:b].reshape(shape) for name, a, b, shape in self.fields}

    def batch(self, flat: np.ndarray):
        """N observations (2-D `(n, size)` array) as the batched space's value."""
        n = flat.shape[0]
        if not self.is_dict:
            return flat.reshape((n,) + self.shape)
        return {name: flat[:, a:b].reshape((n,) + shape) for name, a, b, shape in self.fields}
