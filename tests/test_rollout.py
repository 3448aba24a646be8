"""Starting new episodes in some worlds while the others run on (how replications keep their own pace), and
the launches a control step and a reset are made of."""

import numpy as np
import warp as wp
from conftest import make_rollout, random_params


def test_start_restarts_only_the_marked_worlds():
  """After 10 steps, worlds 0–2 start new episodes: the other worlds' observations are untouched by the
  restart and their episodes end exactly as without it; the restarted worlds' episodes equal fresh ones
  with the same inputs."""
  n = 8
  r = make_rollout("hopper", n, max_steps=60)
  params = random_params(r.net, n, seed=4, scale=0.3)
  s = np.arange(n)
  collect = np.ones(n, np.int32)
  plain = r.evaluate(params, s % 2, s, s + 7, collect=collect, action_noise=0.01)

  r.reset(params, s % 2, s, s + 7, collect=collect, action_noise=0.01)
  r.advance()  # check_every = 10 steps
  assert not r.done_worlds().all()
  obs_before = r.arrays.obs.numpy().copy()
  feet = r.arrays.feet.numpy().copy()
  r.arrays.feet.fill_(0.5)  # as if every foot's contact had changed in the last step: a re-observation would show it
  restarted_feet = feet.copy()
  new_params = params.copy()
  new_params[:3] = random_params(r.net, 3, seed=9, scale=0.3)
  new_seeds = s + 100
  r.upload(new_params, s % 2, np.where(s < 3, new_seeds, s), s + 7, collect=collect, action_noise=0.01)
  restart = s < 3
  r.start(restart)
  np.testing.assert_array_equal(r.arrays.obs.numpy()[~restart], obs_before[~restart])
  assert np.all(r.arrays.feet.numpy()[restart] == 0) and np.all(r.arrays.feet.numpy()[~restart] == 0.5)
  r.arrays.feet.assign(np.where(restart[:, None], 0.0, restarted_feet).astype(np.float32))
  while not r.advance().all():
    pass
  mixed = r.results()
  for field in ("returns", "lengths", "reasons", "term_sums", "obs_sum", "obs_sumsq", "obs_count"):
    np.testing.assert_array_equal(getattr(mixed, field)[~restart], getattr(plain, field)[~restart], err_msg=field)

  fresh = r.evaluate(new_params, s % 2, np.where(s < 3, new_seeds, s), s + 7, collect=collect, action_noise=0.01)
  for field in ("returns", "lengths", "reasons", "term_sums", "obs_sum", "obs_sumsq", "obs_count"):
    np.testing.assert_array_equal(getattr(mixed, field)[restart], getattr(fresh, field)[restart], err_msg=field)
  assert r.done_worlds().all()


def test_a_control_step_launches_five_kernels_of_its_own(monkeypatch):
  """Besides MJWarp's substeps a control step is the policy's three launches, the outcome (observation,
  reward, descriptors, termination in one) and the feet contacts; a reset is one launch beside MJWarp's."""
  r = make_rollout("hopper", 2)
  own: list[str] = []
  launch = wp.launch

  def counting(kernel, *args, **kwargs):
    if kernel.module.name.startswith("warpevo."):
      own.append(kernel.key)
    return launch(kernel, *args, **kwargs)

  monkeypatch.setattr(wp, "launch", counting)
  with wp.ScopedDevice("cpu"):
    r.step.run()
    assert own == ["normalize_inputs", "hidden_layer", "output_layer", "outcome", "feet_contact"]
    own.clear()
    r.step.reset()
  assert own == ["reset_worlds"]
