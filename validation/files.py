"""Result files written whole or not at all: into a temporary file beside the target, then renamed into place."""

from __future__ import annotations

import os
import tempfile

__all__ = ["write_whole", "write_whole_bytes", "save_figure"]


def write_whole(path, text):
    """Write ``text`` to ``path`` whole or not at all (readable by everyone, as a result file should be)."""
    write_whole_bytes(path, text.encode("utf-8"))


def write_whole_bytes(path, data):
    """Write the bytes ``data`` to ``path`` whole or not at all."""
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=directory, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)  # mkstemp makes it private
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def save_figure(fig, path, dpi=110):
    """Save a matplotlib figure to ``path`` whole or not at all, and close it; the format from the extension
    (.png, .svg, .pdf: matplotlib's own)."""
    import matplotlib.pyplot as plt

    path = os.fspath(path)
    tmp = path + ".tmp" + (os.path.splitext(path)[1] or ".png")
    try:
        fig.savefig(tmp, dpi=dpi)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
        plt.close(fig)
