# @package _global_
# A small Hopper run: a few minutes on a 2-core CPU, seconds on a GPU. Shows the whole pipeline, not the study.
defaults:
  - override /env: hopper
  - override /strategy: paired
env:
  max_steps: 100
es:
  pairs: 8
budget_steps: 1000000
max_generations: 10
