"""Evaluation strategies: which behaviour each episode of each individual is asked for, and how its
episode returns combine into one fitness. A new strategy is one module here and one entry in STRATEGIES."""

from .base import Strategy
from .paired import Paired
from .per_behaviour import PerBehaviour

STRATEGIES: dict[str, type[Strategy]] = {"per_behaviour": PerBehaviour, "paired": Paired}


def get_strategy(name: str, post_episodes: int) -> Strategy:
  if name not in STRATEGIES:
    raise ValueError(f"unknown strategy {name!r}; valid choices: {', '.join(STRATEGIES)}")
  return STRATEGIES[name](post_episodes=post_episodes)
