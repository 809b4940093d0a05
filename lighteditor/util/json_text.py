"""JSON text made in pieces, for documents written off the UI thread.

json.dumps's C encoder holds Python's lock for the whole document: a 10,000-light autosave held it for about
100 ms, and every frame of the editor waited that long. Encoding a long list item by item gives the lock back
between items (Python switches threads every few milliseconds), at the same speed and with the same text.
"""

from __future__ import annotations

import json
from typing import Any

PIECE_ITEMS = 64  # lists longer than this are encoded item by item


def dumps_in_pieces(value: Any) -> str:
    """json.dumps(value) with its default separators (the same text); a long list inside dicts is made item by item."""
    if isinstance(value, dict) and all(isinstance(key, str) for key in value):  # json.dumps turns other keys to text
        return "{" + ", ".join(f"{json.dumps(key)}: {dumps_in_pieces(item)}" for key, item in value.items()) + "}"
    if isinstance(value, (list, tuple)) and len(value) > PIECE_ITEMS:
        return "[" + ", ".join(json.dumps(item) for item in value) + "]"  # an item (a light) is small
    return json.dumps(value)
