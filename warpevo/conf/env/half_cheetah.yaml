# @package _global_
# HalfCheetah, beyond the study: run forward (behaviour 1) vs backward (behaviour 2), commanded by the same two
# inputs; 28 inputs, 6 outputs; the Hopper's 50 hidden units and 50M steps. It falls when it flips
# (|pitch| ≥ 1) or a thigh or shin touches the floor, as pybullet's HalfCheetah. docs/protocol.md, "More robots".
env:
  name: half_cheetah
  reward_variant: progress_alive
  robot:
    mjcf: half_cheetah.xml
    root: planar
    torso: torso
    feet: [ffoot_geom, fshin_geom, fthigh_geom, bfoot_geom, bshin_geom, bthigh_geom]
    fatal_contacts: [fshin_geom, fthigh_geom, bshin_geom, bthigh_geom]
    pitch_limit: 1.0
    terms:
      progress: {kind: progress}
      alive: {kind: alive}
    rewards:
      progress_alive:  # pybullet's alive bonus beside the progress: 1 a live step
        - {progress: 1, alive: 1}
        - {progress: -1, alive: 1}
      progress:  # progress alone: fewer replications perform both commands (docs/study.md)
        - {progress: 1}
        - {progress: -1}
    classes:
      rule: axis
      commanded: [forward, backward]
