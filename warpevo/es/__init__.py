"""Evolution strategies (numpy). Fitness is maximised throughout."""
