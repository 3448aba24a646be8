# @package _global_
# Hopper with a large population, the fastest setting measured to the paper's level: strategy 1 (one episode
# per behaviour per candidate), 512 antithetic pairs (25.6× the study's 20), Adam stepsize 0.1, σ 0.1. Its
# step budget is about what the 60 s of training cover that BENCHMARKS.md's "Time to fitness" times (how many
# seeds reach the paper's 1137 within them, on which GPU). For GPUs: on the CPU a generation takes minutes. es.lr
# is Adam's stepsize (openai, pgpe's centre); with es=snes, whose es.lr is η_μ (1 in its file), add es.lr=1.
defaults:
  - override /env: hopper
  - override /strategy: per_behaviour
es:
  pairs: 512
  lr: 0.1
  sigma: 0.1
budget_steps: 50000000
