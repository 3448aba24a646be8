"""Command-line checks before Hydra runs: a bad override becomes one line naming the bad value and the
valid choices (exit 2), and no run directory is created for it."""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

from .conf import CONF_DIR, choices
from .config import GROUPS, nested


class UsageError(ValueError):
  """A bad command line; its message is the one line shown to the user."""


def search_dirs(searchpath: list[str]) -> list[str]:
  """The folders of Hydra search path entries (``hydra.searchpath=[file://DIR]``), absolute; pkg:// entries
  name packages, not folders, and are left out."""
  return [str(Path(p[len("file://") :]).absolute()) for p in searchpath if p.startswith("file://")]


def _schema_keys(cls, prefix: str = "") -> set[str]:
  """Every key of the schema, dotted; a dict-valued key (``env.robot.terms``) as ``KEY.*``: any name under it."""
  keys = set()
  hints = typing.get_type_hints(cls)
  for f in dataclasses.fields(cls):
    inner, by_name = nested(hints[f.name])
    keys.add(prefix + f.name)
    if by_name:
      keys.add(prefix + f.name + ".*")
    elif inner is not None:
      keys |= _schema_keys(inner, prefix + f.name + ".")
  return keys


def _known(key: str, keys: set[str]) -> bool:
  parts = key.split(".")
  return key in keys or any(".".join(parts[:i]) + ".*" in keys for i in range(1, len(parts)))


def _first_line(e: BaseException) -> str:
  """One line from an exception and its cause (Hydra wraps OmegaConf's type errors)."""
  parts = []
  cur: BaseException | None = e
  while cur is not None:
    lines = [ln.strip() for ln in str(cur).splitlines() if ln.strip()]
    if lines:
      parts.append(lines[0])
    cur = cur.__cause__
  return ": ".join(parts) or "invalid override"


def located(cfg, dirs: list[str]):
  """cfg with its robot's MJCF, if given relative to a search folder's env/, made absolute (envs.locate)."""
  from .envs import locate

  cfg.env = locate(cfg.env, dirs)
  return cfg


def _check_writable(key: str, path: str) -> None:
  """The output dir must be creatable: its nearest existing ancestor must take a new directory."""
  import tempfile

  parent = Path(path).absolute()
  while not parent.exists():
    parent = parent.parent
  try:
    Path(tempfile.mkdtemp(dir=parent, prefix=".warpevo-write-check-")).rmdir()
  except OSError as e:
    raise UsageError(f"{key}={path!r} cannot be created: {parent} is not writable ({e.strerror})") from None


def check_overrides(args: list[str]):
  """Raises UsageError for an unknown group choice, an unknown key, a value of the wrong type or out of
  range, or an unknown device: every value of every sweep is checked. Returns the config of the sweep's
  first job (the command's own for a single run)."""
  from hydra import compose, initialize_config_dir
  from hydra.core.global_hydra import GlobalHydra
  from hydra.core.override_parser.overrides_parser import OverridesParser

  from .config import register, to_config

  try:
    overrides = OverridesParser.create().parse_overrides([a for a in args if not a.startswith("-")])
  except Exception as e:  # Hydra's grammar errors
    raise UsageError(_first_line(e)) from None
  search = [o for o in overrides if o.key_or_group == "hydra.searchpath"]  # a user's own groups (robots)
  searched = [o.input_line or "" for o in search]
  dirs = search_dirs(list(search[-1].value())) if search else []  # type: ignore[arg-type]
  cases = _named(overrides, dirs)
  first = [f"{line.split('=', 1)[0]}={values[0]}" for line, values in cases]
  register()
  GlobalHydra.instance().clear()
  with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
    _composed(cases, searched, dirs, [o.input_line or "" for o in overrides])
    cfg = located(to_config(compose("config", searched + first)), dirs)
  GlobalHydra.instance().clear()
  return cfg


def _named(overrides: list, dirs: list[str]) -> list[tuple[str, list[str]]]:
  """Each override's command-line text and values, once its group choices and key are known to exist
  (UsageError otherwise); Hydra's own settings are left to Hydra."""
  from .config import Config

  keys = _schema_keys(Config)
  cases: list[tuple[str, list[str]]] = []
  for o in overrides:
    key = o.key_or_group
    if key in ("hydra.run.dir", "hydra.sweep.dir") and not o.is_sweep_override():
      _check_writable(key, o.get_value_element_as_str())
    if key == "hydra" or key.startswith(("hydra.", "hydra/")):  # Hydra's own settings and groups (launchers)
      continue
    values = list(o.sweep_string_iterator()) if o.is_sweep_override() else [o.get_value_element_as_str()]
    if key in GROUPS:
      for v in values:
        if v not in choices(key, dirs):
          raise UsageError(f"unknown {key} {v!r}; valid choices: {', '.join(choices(key, dirs))}")
    elif not _known(key, keys):
      parent = key.rpartition(".")[0]
      while parent and parent not in keys:
        parent = parent.rpartition(".")[0]
      near = sorted(k for k in keys | set(GROUPS) if k.rpartition(".")[0] == parent and not k.endswith(".*"))
      raise UsageError(f"unknown key {key!r}; valid keys{' under ' + parent if parent else ''}: {', '.join(near)}")
    cases.append((o.input_line or f"{key}={','.join(values)}", values))
  return cases


def _composed(cases: list[tuple[str, list[str]]], searched: list[str], dirs: list[str], lines: list[str]) -> None:
  """Composes every value of every case beside the command's fixed overrides and validates the config it
  gives (types, ranges, device, a resume's allowed overrides): UsageError for the first that fails. Runs
  inside Hydra's initialised config dir."""
  from hydra import compose

  from .config import to_config, validate
  from .device import resolve

  fixed = [line for line, values in cases if len(values) == 1]
  for line, values in cases:
    key = line.split("=", 1)[0].lstrip("+~")
    for v in values:
      try:
        cfg = located(to_config(compose("config", searched + [f for f in fixed if f != line] + [f"{key}={v}"])), dirs)
        validate(cfg)
        resolve(cfg.device)
        if cfg.resume:
          from . import resume

          resume.resolve(resume.load(cfg.resume, restartable=True), lines, cfg.resume_force)
      except Exception as e:
        raise UsageError(_first_line(e)) from None
