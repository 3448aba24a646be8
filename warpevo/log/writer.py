"""Writes one replication's MCAP log, crash-safe: zstd chunks, flushed (chunk closed, stream flushed)
after every generation and fsynced at every checkpoint, so a killed run keeps all but the generation in
progress and a machine that loses power keeps every checkpoint."""

from __future__ import annotations

import contextlib
import json
import math
import os
import time

import numpy as np
from mcap.writer import CompressionType, Writer

from .. import files
from . import schemas


def _clean(value):
  """JSON-safe: numpy scalars to Python, NaN/inf to null."""
  if isinstance(value, dict):
    return {k: _clean(v) for k, v in value.items()}
  if isinstance(value, (list, tuple)):
    return [_clean(v) for v in value]
  if isinstance(value, np.generic):
    value = value.item()
  if isinstance(value, float) and not math.isfinite(value):
    return None
  return value


class RunLog:
  def __init__(self, path: str):
    self.path = path
    self._file = open(path, "wb")
    # No summary offsets: mcap 1.6 writes some for index groups it leaves empty, which MCAP's doctor flags.
    self._writer = Writer(self._file, chunk_size=64 * 1024, compression=CompressionType.ZSTD, use_summary_offsets=False)
    self._writer.start(profile="", library="warpevo")
    self._channels = {}
    for topic in schemas.CHANNELS:
      sid = self._writer.register_schema(name=schemas.schema_name(topic), encoding="jsonschema", data=schemas.schema_bytes(topic))
      self._channels[topic] = self._writer.register_channel(topic=topic, message_encoding="json", schema_id=sid)
    sid = self._writer.register_schema(name=schemas.FOXGLOVE_TRANSFORMS, encoding="jsonschema", data=schemas.foxglove_bytes())
    self._channels[schemas.FOXGLOVE_TOPIC] = self._writer.register_channel(topic=schemas.FOXGLOVE_TOPIC, message_encoding="json", schema_id=sid)
    self._sequence = 0

  def metadata(self, name: str, values: dict) -> None:
    self._writer.add_metadata(name, {k: str(v) for k, v in values.items()})

  def write(self, topic: str, message: dict, log_time: int | None = None) -> None:
    now = time.time_ns() if log_time is None else log_time
    self._writer.add_message(self._channels[topic], log_time=now, publish_time=now, data=json.dumps(_clean(message)).encode(), sequence=self._sequence)
    self._sequence += 1

  def flush(self, sync: bool = False) -> None:
    """Closes the chunk in progress and hands it to the OS; with ``sync``, also to the disk (fsync)."""
    self._writer.flush()
    if sync:
      os.fsync(self._file.fileno())

  def close(self) -> None:
    self._writer.finish()
    self._file.flush()
    os.fsync(self._file.fileno())
    self._file.close()

  def abandon(self) -> None:
    """Closes the file as a kill would leave it, after a write failed (a full disk): what was flushed
    stays readable; nothing more is attempted."""
    with contextlib.suppress(OSError):
      self._file.close()


KEPT_ON_RESUME = ("/run", "/generation", "/checkpoint")


def kept_on_resume(messages: list[tuple[str, int, dict]], generation: int) -> list[tuple[str, int, dict]]:
  """What a log continued from the end of ``generation`` keeps of ``messages``: its /run message and the
  /generation and /checkpoint messages up to that generation (the best policy's episodes and the summary
  are written again at the end)."""
  return [m for m in messages if m[0] in KEPT_ON_RESUME and m[2].get("generation", 0) <= generation]


def continue_log(path: str, messages: list[tuple[str, int, dict]], generation: int) -> RunLog:
  """A log that continues ``path`` from the end of ``generation``: its /run message and the /generation and
    /checkpoint messages up to that generation are copied (log times kept) into a new file that then replaces
    the old one, so no generation is logged twice. Until the replacement the old file stays as it was; a failed
  write (a full disk) leaves it so and removes the new one."""
  tmp = path + ".resume"
  log = RunLog(tmp)
  try:
    for topic, log_time, data in kept_on_resume(messages, generation):
      log.write(topic, data, log_time=log_time)
    log.flush(sync=True)
    files.replace(tmp, path)
  except OSError:
    log.abandon()
    with contextlib.suppress(OSError):
      os.remove(tmp)
    raise
  log.path = path
  return log
