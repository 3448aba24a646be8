# PGPE (Sehnke et al. 2010): symmetric sampling, a per-parameter σ adapted by its own gradient, the centre
# stepped by Adam (warpevo/es/pgpe.py). Settings as ESConfig's (docs/config.md); σ starts at es.sigma.
name: pgpe
