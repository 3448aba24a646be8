# @package _global_
# Hopper with a large population: 1024 antithetic pairs (2053 worlds), Adam stepsize 0.03, 18M steps —
# about 60 s of training on an H200, where it reached a best post-evaluation fitness of ~530 (the study's
# level, 1137–1382, is not reached in that time; BENCHMARKS.md, "Time to fitness"). For GPUs only: on the
# CPU one generation takes minutes.
defaults:
  - override /env: hopper
  - override /strategy: paired
es:
  pairs: 1024
  lr: 0.03
budget_steps: 18000000
