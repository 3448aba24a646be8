# Neuro-regulated: half the hidden units (logistic) gate the other half (tanh); network.split chooses which
# (paper, the default, or reference_code).
type: gated
