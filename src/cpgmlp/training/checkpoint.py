"""A trainer's checkpoint: its state, pickled, in a file that also says which run it belongs to
and which version of the code wrote it; one that cannot be loaded is set aside, and the run
starts from its beginning.

The file is the line :data:`MAGIC`, a line of JSON (the header: the run's identity, the package
version and commit that wrote it, the length and SHA-256 of the state) and the pickled state.
The header is read without unpickling anything, so a damaged checkpoint (its state shorter than
recorded, or not matching its checksum) is recognised before any of its classes is looked up,
and one whose classes this code no longer has is named as written by another version, with both
versions. A checkpoint without the header (the format before it) is one of another version too.

Unreadable checkpoints are moved aside in their folder
(:func:`cpgmlp.training.run_folder.set_aside`),
never loaded in part: training is deterministic, so the run started again ends with the champion
of an uninterrupted run. A checkpoint of another run is refused (:class:`RunFolderError`).
"""

from __future__ import annotations

import functools
import hashlib
import json
import pickle
import random
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

import cpgmlp
from cpgmlp.training.atomic import write_bytes_atomic
from cpgmlp.training.provenance import git_commit
from cpgmlp.training.run_folder import RunFolderError, set_aside

FORMAT = b"cpgmlp checkpoint "
MAGIC = FORMAT + b"1\n"
"""The first line of a checkpoint file: the format and its version."""

DAMAGED = "damaged"
OTHER_VERSION = "other-version"
"""The names an unreadable checkpoint is set aside under say why: ``checkpoint.damaged.pkl``,
``checkpoint.other-version.pkl``."""

RESTART = "the run trains from its beginning"

T = TypeVar("T")


class UnreadableCheckpoint(Exception):
    """A checkpoint that cannot be loaded: ``why`` is :data:`DAMAGED` or :data:`OTHER_VERSION`,
    ``reason`` says what was found."""

    def __init__(self, why: str, reason: str) -> None:
        super().__init__(reason)
        self.why = why
        self.reason = reason


@functools.cache
def written_by() -> dict[str, str | None]:
    """The version of the code this process runs, as a checkpoint records it: the package
    version and the source tree's commit (:func:`cpgmlp.training.provenance.git_commit`; None
    outside a
    checkout), taken once, when the process first writes or reads a checkpoint."""
    return {"cpgmlp": cpgmlp.__version__, "commit": git_commit()}


def describe(version: Mapping[str, Any]) -> str:
    """``cpgmlp 0.1.0 at commit 0123456789ab``: a version as :func:`written_by` records it."""
    commit = version.get("commit")
    return f"cpgmlp {version.get('cpgmlp', '?')}" + (f" at commit {commit}" if commit else "")


def _normalised(run: Mapping[str, Any]) -> dict[str, Any]:
    """``run`` as its JSON header holds it."""
    return json.loads(json.dumps(run))


def pack(run: Mapping[str, Any], payload: bytes,
         version: Mapping[str, Any] | None = None) -> bytes:
    """The checkpoint file of the pickled state ``payload`` of ``run``, written by ``version``
    (default: this code, :func:`written_by`)."""
    header = {"run": _normalised(run), "written_by": dict(version or written_by()),
              "bytes": len(payload), "sha256": hashlib.sha256(payload).hexdigest()}
    return MAGIC + json.dumps(header, sort_keys=True).encode() + b"\n" + payload


def unpack(data: bytes) -> tuple[dict[str, Any], bytes]:
    """The header and the pickled state of the checkpoint file ``data``, checked against its
    length and checksum; :class:`UnreadableCheckpoint` saying why if it is not whole."""
    if not data.startswith(MAGIC):
        if not data or MAGIC.startswith(data):
            raise UnreadableCheckpoint(DAMAGED, "damaged (empty)" if not data else
                                       "damaged (truncated in its first line)")
        if data.startswith(FORMAT):
            raise UnreadableCheckpoint(OTHER_VERSION, "written by another version (another "
                                                      "checkpoint format)")
        if data[:1] == pickle.PROTO:
            raise UnreadableCheckpoint(OTHER_VERSION, "written by another version (one from "
                                                      "before checkpoints recorded their version)")
        raise UnreadableCheckpoint(DAMAGED, "damaged (not a checkpoint: it does not start as one)")
    end = data.find(b"\n", len(MAGIC))
    try:
        header = json.loads(data[len(MAGIC):end]) if end >= 0 else None
        size, digest = header["bytes"], header["sha256"]
        if not (isinstance(size, int) and isinstance(digest, str)
                and isinstance(header["run"], dict) and isinstance(header["written_by"], dict)):
            raise TypeError("a field of another type")
    except (ValueError, TypeError, KeyError):
        raise UnreadableCheckpoint(DAMAGED, "damaged (its header is cut short or garbled)"
                                   ) from None
    payload = data[end + 1:]
    if len(payload) != size:
        raise UnreadableCheckpoint(DAMAGED, f"damaged (truncated: {len(payload)} of the {size} "
                                            f"bytes of its state)" if len(payload) < size else
                                   f"damaged ({len(payload)} bytes of state, {size} written)")
    if hashlib.sha256(payload).hexdigest() != digest:
        raise UnreadableCheckpoint(DAMAGED, "damaged (its state does not match its checksum)")
    return header, payload


def save_checkpoint(path: Path, run: Mapping[str, Any], state: Any) -> None:
    """Write ``state`` as the checkpoint of ``run`` at ``path``, whole or not at all."""
    write_bytes_atomic(Path(path), pack(run, pickle.dumps(state)))


def load_checkpoint(path: Path, run: Mapping[str, Any],
                    restore: Callable[[Any], T]) -> T | None:
    """``restore`` of the state checkpointed at ``path``, or None if there is none.

    A checkpoint that is damaged, or whose state this code cannot unpickle or ``restore``
    raises on (a class renamed or moved, a state of another layout, a checkpoint from before
    this format), is set aside in its folder under a name saying why, with one line naming it
    and the reason (:func:`cpgmlp.training.run_folder.set_aside`); None is then returned, and the
    run
    trains from its beginning. A failed ``restore`` leaves the process's random generators as
    they were. A checkpoint of another run raises :class:`RunFolderError` naming both runs.
    """
    path = Path(path)
    if not path.is_file():
        return None
    run = _normalised(run)
    try:
        header, payload = unpack(path.read_bytes())
    except UnreadableCheckpoint as unreadable:
        set_aside(path, "checkpoint", unreadable.why, unreadable.reason, RESTART)
        return None
    other_version = header["written_by"] != written_by()
    if header["run"] != run and other_version:  # identities may be laid out otherwise there
        set_aside(path, "checkpoint", OTHER_VERSION,
                  f"written by another version ({describe(header['written_by'])}; this is "
                  f"{describe(written_by())}) for the run {header['run']}", RESTART)
        return None
    if header["run"] != run:
        raise RunFolderError(
            f"{str(path)!r} holds a checkpoint of another run: {header['run']}, not {run}; "
            f"train that run into its own folder, or move the checkpoint away to train this "
            f"run from its beginning")
    generators = _random_states()
    try:
        return restore(pickle.loads(payload))
    except Exception as error:
        _set_random_states(generators)
        error_text = f"{type(error).__name__}: {error}"
        if other_version:
            why, reason = OTHER_VERSION, (f"written by another version "
                                          f"({describe(header['written_by'])}; this is "
                                          f"{describe(written_by())}), {error_text}")
        else:
            why, reason = DAMAGED, f"unreadable by the version that wrote it ({error_text})"
        set_aside(path, "checkpoint", why, reason, RESTART)
        return None


def read_state(path: Path) -> Any:
    """The state checkpointed at ``path``, whatever run it belongs to (for inspection);
    :class:`UnreadableCheckpoint` if it is not whole."""
    return pickle.loads(unpack(Path(path).read_bytes())[1])


def _random_states() -> dict[str, Any]:
    """The state of Python's, numpy's and (if loaded) torch's global generators."""
    states: dict[str, Any] = {"python": random.getstate(), "numpy": np.random.get_state()}
    torch = sys.modules.get("torch")
    if torch is not None:
        states["torch"] = torch.get_rng_state()
    return states


def _set_random_states(states: dict[str, Any]) -> None:
    random.setstate(states["python"])
    np.random.set_state(states["numpy"])
    if "torch" in states:
        sys.modules["torch"].set_rng_state(states["torch"])
