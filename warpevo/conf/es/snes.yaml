# SNES (Schaul et al. 2011) with mirrored samples (warpevo/es/snes.py): the paper's rank utilities and
# learning rates (η_μ 1, η_σ (3 + ln d)/(5√d)); σ starts at es.sigma.
name: snes
lr: 1.0
