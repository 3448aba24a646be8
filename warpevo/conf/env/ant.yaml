# @package _global_
# Ant: walk 45° left (behaviour 1) vs 45° right (behaviour 2); 30 inputs, 8 outputs; the study's 100 hidden
# units and 100M steps.
env:
  name: ant
network:
  hidden: 100
budget_steps: 100000000
