"""A few recent results kept by the identity of what they were worked out from (no GL, no UI).

The editor's undo and redo go back and forth between a few frozen tuples of lights: what was worked out from
each (its light table, its lit rows, whether any light moves) is kept by the objects themselves, compared with
`is` (an equality test at 100,000 lights costs what the result does). The keys are held, so no id is reused.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Generic, TypeVar

T = TypeVar("T")

RECENT = 4  # an edit, its undo and redo, and one more: the frames of an undo at 100,000 lights find them all


class Recent(Generic[T]):
    def __init__(self, size: int = RECENT) -> None:
        self.size = size
        self._entries: list[tuple[tuple[object, ...], T]] = []  # newest last

    def get(self, key: tuple[object, ...], make: Callable[[], T]) -> T:
        """The value kept for objects identical to `key`'s (and equal scalars), else make()'s, kept."""
        for held, value in reversed(self._entries):
            if len(held) == len(key) and all(a is b or (_scalar(a) and a == b) for a, b in zip(held, key, strict=True)):
                return value
        value = make()
        kept = self._entries[max(0, len(self._entries) + 1 - self.size):]
        self._entries = [*kept, (key, value)]  # a new list: safe to read from threads
        return value

    def latest(self) -> T | None:
        return self._entries[-1][1] if self._entries else None


def _scalar(value: object) -> bool:
    return value is None or isinstance(value, (int, float, str, bool))
