"""Developer scripts, run from the checkout and not installed: benchmarks (bench), the generated docs
(gendocs, from bad_inputs' cases), the version comparison (equivalence)."""
