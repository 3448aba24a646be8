# @package _global_
# The study's Ant condition: strategy 2, standard network, 20 pairs, σ 0.02, 100M steps.
defaults:
  - override /env: ant
  - override /strategy: paired
