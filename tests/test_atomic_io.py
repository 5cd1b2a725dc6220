"""hazardworld.io: a write is whole or absent, and the file gets the mode a plain open() would give it."""

from __future__ import annotations

import os
import stat

import pytest

from hazardworld.io import atomic_path, write_atomic, write_text_atomic


def test_a_written_file_has_the_mode_of_a_plain_open(tmp_path):
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    written = write_text_atomic(tmp_path / "sub" / "atomic.txt", "x")
    binary = write_atomic(tmp_path / "atomic.bin", lambda fh: fh.write(b"\0"), mode="wb")
    mode = stat.S_IMODE(plain.stat().st_mode)
    assert mode & 0o044  # others can read it under the usual umask: mkstemp alone gave 0600
    assert stat.S_IMODE(written.stat().st_mode) == stat.S_IMODE(binary.stat().st_mode) == mode
    assert written.read_text() == "x" and binary.read_bytes() == b"\0"


def test_a_failed_write_leaves_nothing_behind(tmp_path):
    target = tmp_path / "result.json"
    target.write_text("old")
    with pytest.raises(RuntimeError, match="half-way"):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("half-way")
    assert target.read_text() == "old" and os.listdir(tmp_path) == ["result.json"]
