"""Atomic writes: whatever HazardWorld writes is either whole or absent."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO


def _process_umask() -> int:
    mask = os.umask(0o022)  # reading the umask means setting it; done once, at import, before any thread writes
    os.umask(mask)
    return mask


# mkstemp makes its files 0600; a file written here gets the mode open() would have given it
_FILE_MODE = 0o666 & ~_process_umask()


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to `path`; rename it onto `path` only if the block succeeds."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    os.fchmod(fd, _FILE_MODE)
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_atomic(path: str | os.PathLike[str], write: Callable[[IO], None], mode: str = "w") -> Path:
    """Open a temporary file, call `write(handle)`, fsync, and rename it onto `path`."""
    with atomic_path(path) as tmp:
        with open(tmp, mode) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
    return Path(path)


def write_text_atomic(path: str | os.PathLike[str], text: str) -> Path:
    return write_atomic(path, lambda fh: fh.write(text))


def save_png(path: str | os.PathLike[str], image) -> Path:
    """Write an RGB uint8 array as a PNG, atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with atomic_path(path) as tmp:
        plt.imsave(tmp, image, format="png")
    return Path(path)
