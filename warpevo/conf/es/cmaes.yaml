# Separable CMA-ES (Ros & Hansen 2008) with mirrored samples (warpevo/es/cmaes.py): its own step size and
# diagonal covariance, the tutorial's constants; σ starts at es.sigma, es.lr and the Adam settings are unused.
name: cmaes
