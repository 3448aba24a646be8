"""Warp kernels of warpevo: per-world observation, policy, reward, termination and bookkeeping.

Pure Warp, no orchestration: each module holds the kernels or functions of one concern, and the host code in
``warpevo.step`` launches them. ``outcome`` runs a step's observation, reward, descriptors and termination
functions as one kernel. Every kernel runs one thread per world (or per contact) and skips worlds whose
episode has ended, so a finished world's return and length freeze; ``noop`` alone is for tools/bench.py,
which times launches that do no work.
"""
