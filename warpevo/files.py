"""Files that survive a crash or a full disk: written whole to a temporary name, fsynced, then renamed into
place (and the directory's entry fsynced), so a reader finds the old file or the new one, never half of one."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from typing import BinaryIO


def sync(path: str) -> None:
  """Forces ``path``'s bytes (a file) or its entries (a directory) to the disk."""
  fd = os.open(path, os.O_RDONLY)
  try:
    os.fsync(fd)
  finally:
    os.close(fd)


def replace(tmp: str, path: str) -> None:
  """Renames the written file ``tmp`` to ``path`` once its bytes are on the disk."""
  sync(tmp)
  os.replace(tmp, path)
  sync(os.path.dirname(os.path.abspath(path)))


def write_with(path: str, fill: Callable[[BinaryIO], object]) -> None:
  """Writes what ``fill`` writes into the open binary file it is given to ``path``, whole or not at all: a
  failed write (a full disk) leaves the old file and no temporary one."""
  tmp = path + ".tmp"
  try:
    with open(tmp, "wb") as f:
      fill(f)
    replace(tmp, path)
  except BaseException:
    with contextlib.suppress(OSError):
      os.remove(tmp)
    raise


def write_text(path: str, text: str) -> None:
  """Writes ``text`` to ``path`` whole or not at all (``write_with``)."""
  write_with(path, lambda f: f.write(text.encode()))
