# OpenAI-ES as the study ran it (PAPER-SPEC.md); every number here is a default of warpevo/config.py ESConfig.
name: openai
pairs: 20
sigma: 0.02
lr: 0.01
