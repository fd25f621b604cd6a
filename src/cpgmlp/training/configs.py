"""Study config files: a config that ``extends`` another overrides only what differs, and a
config with ``settings`` stands for one config per servo setting (the servo screen).

``extends: paper.yaml`` names a base file relative to the file that says it; the base is read the
same way (a chain of bases ends at a file that extends nothing) and the config's own keys are
merged over it: mappings merge key by key, a null removes the base's key, anything else (a list,
a scalar) replaces the base's value (JSON Merge Patch, RFC 7396). The resolved config has no
``extends``; ``config/schema.yaml`` validates it.

``settings`` maps servo settings to what differs for each (often nothing): the config of setting
``s`` is the config with ``servo: s``, ``name: <name>-s``, its runs under ``<data_root>/s`` and its
report under ``<report_root>/s``, merged with the setting's own keys (:func:`setting_configs`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

EXTENDS = "extends"
SETTINGS = "settings"


def merged(base: Mapping[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``changes`` over it: a mapping in both merges key by key, a null removes
    the key, any other value of ``changes`` (a list, a scalar, a mapping over a non-mapping)
    replaces the base's."""
    result = dict(base)
    for key, value in changes.items():
        if value is None:
            result.pop(key, None)
        elif isinstance(value, Mapping) and isinstance(result.get(key), Mapping):
            result[key] = merged(result[key], value)
        else:
            result[key] = value
    return result


def chain(path: str | Path) -> list[Path]:
    """The files a config is made of, its first base first and ``path`` last; ``ValueError``
    naming a base that does not exist, is not a mapping, or extends a file of its own chain."""
    files: list[Path] = []
    path = Path(path)
    while True:
        if path.resolve() in [file.resolve() for file in files]:
            raise ValueError(f"config {files[-1]} extends {path}, which extends it back (a cycle)")
        if not path.is_file():
            named_by = f"config {files[-1]} extends {path}" if files else f"config {path}"
            raise ValueError(f"{named_by}, which does not exist")
        files.append(path)
        base = _read(path).get(EXTENDS)
        if base is None:
            return files[::-1]
        if not isinstance(base, str):
            raise ValueError(f"config {path}: extends must name one file, not {base!r}")
        path = path.parent / base


def load_config(path: str | Path) -> dict[str, Any]:
    """The config of a file with its bases resolved (see :func:`chain`), without ``extends``."""
    config: dict[str, Any] = {}
    for file in chain(path):
        config = merged(config, _read(file))
    config.pop(EXTENDS, None)
    return config


def setting_configs(config: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The config of each of ``config``'s servo ``settings``, by setting (none without them)."""
    study = {key: value for key, value in config.items() if key != SETTINGS}
    return {setting: merged(study, {
        "name": f"{config['name']}-{setting}", "servo": setting,
        "data_root": f"{config['data_root']}/{setting}",
        "report_root": f"{config['report_root']}/{setting}",
        **(changes or {})})
        for setting, changes in config.get(SETTINGS, {}).items()}


def _read(path: Path) -> dict[str, Any]:
    content = yaml.safe_load(path.read_text())
    if not isinstance(content, dict):
        raise ValueError(f"config {path} is not a mapping of keys to values")
    return content
