# Strategy 1: one episode per behaviour per individual; fitness = their mean.
name: per_behaviour
