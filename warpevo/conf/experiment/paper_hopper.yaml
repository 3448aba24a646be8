# @package _global_
# The study's Hopper condition: strategy 2, standard network, 20 pairs, σ 0.02, 50M steps. Sweep network,
# strategy and seeds from the command line; replications=R batches R seeds in one process.
defaults:
  - override /env: hopper
  - override /strategy: paired
