"""The scenario loop's log: one preallocated array per logged quantity.

Each column is allocated once, at its first value, for every control step of the run, and
filled in place (a log of Python lists of small arrays grew 2.2 KB per simulated millisecond,
132 MB a minute; these columns hold about 0.7 KB per control step on HURON, as float64).
With a ``folder`` the columns are memory-mapped ``.npy`` files there: the log streams to disk
and the process's own memory stays flat however long the run (the soak's way).
"""

from __future__ import annotations

import os

import numpy as np


class Column:
    """One logged quantity: a (capacity, *shape) array filled row by row, in memory or in
    ``path`` (a memory-mapped ``.npy`` file)."""

    def __init__(self, capacity: int, path: str | None = None) -> None:
        self.capacity = capacity
        self.path = path
        self.data: np.ndarray | None = None
        self.size = 0

    def append(self, value) -> None:
        value = np.asarray(value, dtype=float)
        if self.data is None:
            shape = (self.capacity, *value.shape)
            self.data = (np.empty(shape) if self.path is None
                         else np.lib.format.open_memmap(self.path, mode="w+", dtype=float, shape=shape))
        self.data[self.size] = value
        self.size += 1

    def array(self) -> np.ndarray:
        """The rows filled so far (the array itself when full; a run that ended early, a copy, so
        that the unfilled rows are freed)."""
        if self.data is None:
            return np.zeros((0,))
        if self.size == self.capacity:
            return self.data
        rows = self.data[: self.size].copy()
        if self.path is not None:  # the file holds the rows filled, as the array does
            np.save(self.path, rows)
        self.data, self.capacity = rows, self.size
        return rows


class RunLog(dict):
    """Named :class:`Column` s of one capacity: ``log[name].append(value)`` every control step;
    in memory, or streamed to ``folder/<name>.npy``."""

    def __init__(self, names, capacity: int, folder: str | None = None) -> None:
        if folder is not None:
            os.makedirs(folder, exist_ok=True)
        super().__init__((name, Column(capacity, None if folder is None else os.path.join(folder, f"{name}.npy")))
                         for name in names)

    def arrays(self) -> dict[str, np.ndarray]:
        return {name: column.array() for name, column in self.items()}

    @property
    def nbytes(self) -> int:
        """The memory the columns hold [bytes]."""
        return sum(column.data.nbytes for column in self.values() if column.data is not None)
