"""Checkpoint files: the run and the version that wrote them, and an unreadable one set aside."""

import pickle
import random
import sys
import types

import numpy as np
import pytest

import cpgmlp
from cpgmlp.training import checkpoint
from cpgmlp.training.provenance import git_commit
from cpgmlp.training.run_folder import RunFolderError

RUN = {"trainer": "cma", "reward": "speed", "arch": "cpg-0", "seed": 1}
STATE = {"generation": 3, "mean": [0.5, 0.25]}
OLDER = {"cpgmlp": "0.0.1", "commit": "0123456789abcdef0123456789abcdef01234567"}


def fails(state):
    raise AssertionError("an unreadable checkpoint reached restore")


def one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    return err.strip()


def gone_class_payload() -> bytes:
    """A pickled state of a class its module no longer has (renamed or moved since)."""
    module = types.ModuleType("cpgmlp_renamed_since")

    class Renamed:
        pass

    Renamed.__module__ = module.__name__
    Renamed.__qualname__ = "Renamed"
    module.Renamed = Renamed
    sys.modules[module.__name__] = module
    try:
        return pickle.dumps(Renamed())
    finally:
        del sys.modules[module.__name__]


def test_a_checkpoint_records_its_run_and_the_version_that_wrote_it(tmp_path):
    path = tmp_path / "checkpoint.pkl"
    checkpoint.save_checkpoint(path, RUN, STATE)
    header, payload = checkpoint.unpack(path.read_bytes())
    assert header["run"] == RUN and pickle.loads(payload) == STATE
    assert header["written_by"] == {"cpgmlp": cpgmlp.__version__, "commit": git_commit()}
    assert checkpoint.load_checkpoint(path, RUN, lambda state: state["generation"]) == 3
    assert checkpoint.read_state(path) == STATE
    assert checkpoint.load_checkpoint(tmp_path / "none.pkl", RUN, fails) is None


@pytest.mark.parametrize(("damage", "reason"), [
    (lambda data: data[: len(data) - 7], "damaged (truncated: "),
    (lambda data: data[:-1] + bytes([data[-1] ^ 1]), "does not match its checksum"),
    (lambda data: data[:30], "header is cut short"),
    (lambda data: data[:8], "truncated in its first line"),
    (lambda data: b"", "damaged (empty)"),
    (lambda data: b"\0" * 64, "not a checkpoint"),
])
def test_a_damaged_checkpoint_is_set_aside_with_one_line(tmp_path, capsys, damage, reason):
    path = tmp_path / "checkpoint.pkl"
    checkpoint.save_checkpoint(path, RUN, STATE)
    path.write_bytes(damage(path.read_bytes()))
    damaged = path.read_bytes()
    assert checkpoint.load_checkpoint(path, RUN, fails) is None
    line = one_line(capsys)
    assert line.startswith(f"cpgmlp: set aside the checkpoint {path}: ") and reason in line
    assert "kept as checkpoint.damaged.pkl, the run trains from its beginning" in line
    assert not path.exists() and (tmp_path / "checkpoint.damaged.pkl").read_bytes() == damaged


def test_a_checkpoint_from_before_the_version_was_recorded_is_of_another_version(tmp_path,
                                                                                 capsys):
    path = tmp_path / "checkpoint.pkl"
    path.write_bytes(pickle.dumps({"run": RUN, **STATE}))  # as checkpoints were written before
    assert checkpoint.load_checkpoint(path, RUN, fails) is None
    line = one_line(capsys)
    assert str(path) in line and "written by another version (one from before" in line
    assert (tmp_path / "checkpoint.other-version.pkl").is_file()


def test_a_class_gone_since_names_both_versions_and_leaves_the_generators_alone(tmp_path,
                                                                                capsys):
    path = tmp_path / "checkpoint.pkl"
    path.write_bytes(checkpoint.pack(RUN, gone_class_payload(), OLDER))
    random.seed(5)
    np.random.seed(5)
    expected = (random.random(), np.random.random())
    random.seed(5)
    np.random.seed(5)
    assert checkpoint.load_checkpoint(path, RUN, fails) is None
    assert (random.random(), np.random.random()) == expected
    line = one_line(capsys)
    assert (f"written by another version (cpgmlp 0.0.1 at commit {OLDER['commit']}; this is "
            f"{checkpoint.describe(checkpoint.written_by())})") in line
    assert "ModuleNotFoundError" in line and str(path) in line
    assert (tmp_path / "checkpoint.other-version.pkl").is_file()


def test_a_failed_restore_is_undone_and_named_as_unreadable(tmp_path, capsys):
    path = tmp_path / "checkpoint.pkl"
    checkpoint.save_checkpoint(path, RUN, STATE)
    np.random.seed(7)
    expected = np.random.random()
    np.random.seed(7)

    def restore_partly(state):
        np.random.seed(99)
        raise KeyError("layout")

    assert checkpoint.load_checkpoint(path, RUN, restore_partly) is None
    assert np.random.random() == expected
    line = one_line(capsys)
    assert "unreadable by the version that wrote it (KeyError: 'layout')" in line
    assert (tmp_path / "checkpoint.damaged.pkl").is_file()


def test_a_checkpoint_of_another_run_is_refused_naming_it(tmp_path, capsys):
    path = tmp_path / "checkpoint.pkl"
    checkpoint.save_checkpoint(path, RUN, STATE)
    with pytest.raises(RunFolderError, match="holds a checkpoint of another run") as error:
        checkpoint.load_checkpoint(path, {**RUN, "seed": 2}, fails)
    assert str(path) in str(error.value) and "move the checkpoint away" in str(error.value)
    assert path.is_file() and capsys.readouterr().err == ""
    # Written by another version, the run may only be named otherwise: set aside.
    path.write_bytes(checkpoint.pack({"run": "laid out otherwise"}, pickle.dumps(STATE), OLDER))
    assert checkpoint.load_checkpoint(path, RUN, fails) is None
    assert "written by another version" in one_line(capsys)


def test_a_second_unreadable_checkpoint_keeps_the_first(tmp_path, capsys):
    path = tmp_path / "checkpoint.pkl"
    for _ in range(3):
        path.write_bytes(b"garbage")
        assert checkpoint.load_checkpoint(path, RUN, fails) is None
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "checkpoint.damaged-2.pkl", "checkpoint.damaged-3.pkl", "checkpoint.damaged.pkl"]
    assert capsys.readouterr().err.count("\n") == 3
