# @package _global_
# Walker2d, beyond the study: walk forward (behaviour 1) vs backward (behaviour 2), commanded by the same two
# inputs; 24 inputs, 6 outputs; the Hopper's 50 hidden units and 50M steps. docs/protocol.md, "More robots".
env:
  name: walker2d
  reward_variant: progress_alive
  robot:
    mjcf: walker2d.xml
    root: planar
    torso: torso
    feet: [foot_geom, foot_left_geom]
    z_fall: 0.8
    pitch_limit: 1.0
    terms:
      progress: {kind: progress}
      alive: {kind: alive}
    rewards:
      progress_alive:  # pybullet's alive bonus beside the progress: 1 a live step
        - {progress: 1, alive: 1}
        - {progress: -1, alive: 1}
      progress:  # progress alone: most replications then never learn to walk forward (docs/study.md)
        - {progress: 1}
        - {progress: -1}
    classes:
      rule: axis
      commanded: [forward, backward]
