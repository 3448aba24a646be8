# @package _global_
# Ant: walk 45° left (behaviour 1) vs 45° right (behaviour 2); 30 inputs, 8 outputs; the study's 100 hidden
# units and 100M steps. docs/protocol.md states the robot and its rewards.
env:
  name: ant
  robot:
    mjcf: ant.xml
    root: free
    torso: torso
    feet: [front_left_foot_geom, front_right_foot_geom, back_left_foot_geom, back_right_foot_geom]
    z_fall: 0.26
    terms:
      left: {kind: heading, angle_deg: 45}
      right: {kind: heading, angle_deg: -45}
      alive: {kind: alive}
      ctrl_sq: {kind: ctrl_sq}
      at_limit: {kind: at_limit}
    rewards:
      paper:
        - {left: 1}
        - {right: 1}
      reference_code:
        - {left: 1/dt, alive: 0.01, ctrl_sq: -0.01, at_limit: -0.1}
        - {right: 1/dt, alive: 0.01, ctrl_sq: -0.01, at_limit: -0.1}
    classes:
      rule: heading
      headings: [45, -45]
network:
  hidden: 100
budget_steps: 100000000
