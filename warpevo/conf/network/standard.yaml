# Feed-forward, one tanh hidden layer, linear outputs.
type: standard
