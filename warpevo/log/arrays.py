"""Arrays in JSON: ``{"dtype": "<f8", "shape": [...], "data": base64 of the little-endian bytes}``.
No pickle anywhere; shapes and dtypes are checked on the way back."""

from __future__ import annotations

import base64

import numpy as np

_DTYPES = {"<f8", "<f4", "<i8", "<i4"}


def encode(a: np.ndarray) -> dict:
  a = np.asarray(a)
  dt = a.dtype.newbyteorder("<")
  if dt.str not in _DTYPES:
    raise TypeError(f"dtype {a.dtype} is not storable; valid: {sorted(_DTYPES)}")
  return {"dtype": dt.str, "shape": list(a.shape), "data": base64.b64encode(a.astype(dt).tobytes()).decode("ascii")}


def decode(obj: dict, shape: tuple[int, ...] | None = None) -> np.ndarray:
  if obj.get("dtype") not in _DTYPES:
    raise ValueError(f"array dtype {obj.get('dtype')!r} is not one of {sorted(_DTYPES)}")
  raw = base64.b64decode(obj["data"], validate=True)
  a = np.frombuffer(raw, dtype=np.dtype(obj["dtype"])).copy()
  want = tuple(obj["shape"])
  if a.size != int(np.prod(want)):
    raise ValueError(f"array data holds {a.size} values; its shape {want} needs {int(np.prod(want))}")
  a = a.reshape(want)
  if shape is not None and a.shape != tuple(shape):
    raise ValueError(f"array has shape {a.shape}; expected {tuple(shape)}")
  return a
