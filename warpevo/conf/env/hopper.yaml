# @package _global_
# Hopper: jump forward (behaviour 1) vs jump in place (behaviour 2); 17 inputs, 3 outputs. Its study settings
# (50 hidden units, 50M steps) are warpevo/config.py's defaults.
env:
  name: hopper
