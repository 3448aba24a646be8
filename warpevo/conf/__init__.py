"""warpevo's Hydra config groups (``GROUP/NAME.yaml``) and their one reader: the folder Hydra composes from,
a group's choices, and one choice's file as a dict."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

CONF_DIR = str(resources.files(__name__))


def choices(group: str, search: list[str] | tuple[str, ...] = ()) -> list[str]:
  """A group's choices: warpevo/conf's and those in the ``search`` folders (Hydra search path folders)."""
  return sorted({p.stem for d in (CONF_DIR, *search) for p in Path(d, group).glob("*.yaml")})


def group_file(group: str, name: str) -> dict:
  """warpevo/conf/GROUP/NAME.yaml as a plain dict (what ``GROUP=NAME`` sets); a ValueError naming the
  choices where the package has no such file."""
  from omegaconf import OmegaConf

  path = Path(CONF_DIR, group, f"{name}.yaml")
  if not path.is_file():
    raise ValueError(f"unknown {group} {name!r}; valid choices: {', '.join(choices(group))}")
  return OmegaConf.to_container(OmegaConf.load(path))  # type: ignore[return-value]
