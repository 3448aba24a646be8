# @package _global_
# Hopper: jump forward (behaviour 1) vs jump in place (behaviour 2); 17 inputs, 3 outputs. Its study settings
# (50 hidden units, 50M steps) are warpevo/config.py's defaults. docs/protocol.md states the robot and its rewards.
env:
  name: hopper
  robot:
    mjcf: hopper.xml
    root: planar
    torso: torso
    feet: [foot_geom]
    z_fall: 0.8
    pitch_limit: 1.0
    terms:
      progress: {kind: progress}
      abs_progress: {kind: abs_progress}
      jump: {kind: jump}
      displacement: {kind: displacement}
    rewards:
      paper:
        - {progress: 1}
        - {progress: -0.5, jump: jump_weight}
      reference_code:
        - {progress: 1}
        - {abs_progress: -0.5, jump: jump_weight}
      in_place:  # beyond the study: the paper's, less displacement_weight per metre from the start, every step
        - {progress: 1}
        - {progress: -0.5, jump: jump_weight, displacement: -displacement_weight}
    classes:
      rule: axis
      commanded: [forward, in place]
