# OpenAI-ES as the study ran it; its settings and their defaults (the study's numbers) are warpevo/config.py's
# ESConfig (docs/config.md).
name: openai
