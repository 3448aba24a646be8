# @package _global_
# Hopper with a large population, the fastest setting measured to the level the study's protocol reaches in
# warpevo's physics (889.8): 256 antithetic pairs (12.8× the study's 20; 517 worlds), Adam stepsize 0.1,
# σ 0.1, 10M steps — about 60 s of training on an H100 under MuJoCo-Warp 4.0.0, in which five of ten seeds
# passed 889.8 (after 26–46 s) and none the paper's 1137 (BENCHMARKS.md, "Time to fitness at lr 0.1, σ 0.1";
# MuJoCo-Warp 4.2.0 steps about twice as fast, so the same 10M steps take less). 1024 pairs did no better in
# the same 60 s. For GPUs: on the CPU one generation takes ~8 s.
defaults:
  - override /env: hopper
  - override /strategy: paired
es:
  pairs: 256
  lr: 0.1
  sigma: 0.1
budget_steps: 10000000
