# @package _global_
# Walker2d, beyond the study: walk forward (behaviour 1) vs backward (behaviour 2), commanded by the same two
# inputs; 22 inputs, 6 outputs; the Hopper's 50 hidden units and 50M steps. docs/protocol.md, "More robots".
env:
  name: walker2d
  reward_variant: progress
  robot:
    mjcf: walker2d.xml
    root: planar
    torso: torso
    feet: [foot_geom, foot_left_geom]
    z_fall: 0.8
    pitch_limit: 1.0
    terms:
      progress: {kind: progress}
    rewards:
      progress:
        - {progress: 1}
        - {progress: -1}
    classes:
      rule: axis
      commanded: [forward, backward]
