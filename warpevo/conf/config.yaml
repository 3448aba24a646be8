# warpevo-train's config. The schema (types, defaults, meaning of every key) is warpevo/config.py;
# docs/config.md lists it. Groups: env, network, strategy, es; presets: experiment=quickstart|paper_hopper|paper_ant|large_population.
defaults:
  - config_schema
  - env: hopper
  - network: standard
  - strategy: paired
  - es: openai
  - _self_
  - optional experiment: null

hydra:
  run:
    dir: runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: runs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
  callbacks:
    failures:
      _target_: warpevo.tools.train.FailureReport
