# Neuro-regulated: half the hidden units (logistic) gate the other half (tanh); split: paper | reference_code.
type: gated
split: paper
