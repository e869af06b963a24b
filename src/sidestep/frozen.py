"""Frozen objects whose read-only arrays stay read-only through pickling.

numba types a read-only array apart from a writable one, and unpickling (a worker of
`sidestep run -j` / `sidestep bench -j`) brings every array back writable: each kernel would
compile again in each worker (issue 14). The frozen dataclasses whose arrays reach the kernels
(`Chain`, `TipPath`, `Motion`, `Obstacles`) inherit `KeepsArraysReadOnly`, which records which
of their arrays (attributes, or items of tuple attributes) were read-only and freezes those again.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: Where an array sits in an object: an attribute name, then indices into nested tuples.
ArrayPath = tuple[Any, ...]


def _read_only_paths(value: Any, path: ArrayPath) -> list[ArrayPath]:
    if isinstance(value, np.ndarray):
        return [] if value.flags.writeable else [path]
    if isinstance(value, tuple):
        return [p for k, item in enumerate(value) for p in _read_only_paths(item, (*path, k))]
    return []


class KeepsArraysReadOnly:
    """Mixin for frozen dataclasses: their read-only arrays are read-only again when unpickled."""

    def __getstate__(self) -> tuple[dict[str, Any], list[ArrayPath]]:
        state = dict(self.__dict__)
        read_only = [p for name, value in state.items() for p in _read_only_paths(value, (name,))]
        return state, read_only

    def __setstate__(self, saved: tuple[dict[str, Any], list[ArrayPath]]) -> None:
        state, read_only = saved
        for name, value in state.items():
            object.__setattr__(self, name, value)
        for name, *indices in read_only:
            array = state[name]
            for k in indices:
                array = array[k]
            array.setflags(write=False)
