# One host, several GPUs: the jobs of a sweep run in parallel processes (joblib), with device=per_job each
# job takes GPU (job number mod GPU count). Set n_jobs to the GPU count:
#   warpevo-train -m hydra/launcher=multi_gpu hydra.launcher.n_jobs=8 device=per_job seed=1,2,3,4,5,6,7,8
defaults:
  - joblib
n_jobs: 2
backend: loky
