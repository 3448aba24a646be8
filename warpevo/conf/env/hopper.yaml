# @package _global_
# Hopper: jump forward (behaviour 1) vs jump in place (behaviour 2); 17 inputs, 50 hidden, 3 outputs.
env:
  name: hopper
network:
  hidden: 50
budget_steps: 50000000
