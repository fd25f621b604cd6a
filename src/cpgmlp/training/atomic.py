"""Files written whole or not at all: written under a temporary name beside the target, then
renamed over it in one step, so that an interrupted writer never leaves half a file."""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any


def write_atomic(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write`` with a temporary path beside ``path``, then rename it to ``path``."""
    path = Path(path)
    partial = path.with_name(f"{path.name}.tmp")
    write(partial)
    os.replace(partial, path)


def write_bytes_atomic(path: Path, payload: bytes) -> None:
    write_atomic(path, lambda partial: partial.write_bytes(payload))


def write_json_atomic(path: Path, payload: dict[str, Any] | list[Any]) -> None:
    text = json.dumps(payload, indent=2, sort_keys=False) + "\n"
    write_atomic(path, lambda partial: partial.write_text(text))


def placed_after(record: Mapping[str, Any], anchor: str, key: str, value: Any) -> dict[str, Any]:
    """``record`` with ``key`` set to ``value`` right after ``anchor`` (an earlier ``key``
    dropped), so that a JSON record written again keeps its keys in their documented order."""
    placed: dict[str, Any] = {}
    for name, kept in record.items():
        if name != key:
            placed[name] = kept
        if name == anchor:
            placed[key] = value
    return placed
