# @package _global_
# Hopper with a large population, the fastest setting measured to the paper's level: strategy 1 (one episode
# per behaviour per candidate), 256 antithetic pairs (12.8× the study's 20), Adam stepsize 0.1, σ 0.1 —
# about a minute of training on one GPU for 10M steps. How many seeds reach the paper's 1137 in 60 s is in
# BENCHMARKS.md ("Time to fitness"). For GPUs: on the CPU one generation takes several seconds. es.lr is
# Adam's stepsize (openai, pgpe's centre); with es=snes, whose es.lr is η_μ (1 in its file), add es.lr=1.
defaults:
  - override /env: hopper
  - override /strategy: per_behaviour
es:
  pairs: 256
  lr: 0.1
  sigma: 0.1
budget_steps: 10000000
