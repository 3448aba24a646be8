# Strategy 2: both members of a pair run the same behaviour, drawn per pair; one episode each.
# Post-evaluation: 4 episodes alternating the behaviours (the study ran 3 of one; 4 covers both equally).
name: paired
