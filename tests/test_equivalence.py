"""tools/equivalence.py: the comparison of two replays against hand-computed numbers, and its refusals."""

import pytest
from scipy import stats

from tools import equivalence


def _replay(returns, lengths, reasons, version="4.2.0"):
  # 3 policies × 2 episodes per behaviour: policy p's episodes are 4p … 4p + 3, behaviour 0 then 1.
  policy = [p for p in range(3) for _ in range(4)]
  behaviour = [0, 0, 1, 1] * 3
  run = {"env": "hopper", "policies": 3, "policy": policy, "behaviour": behaviour, "returns": returns, "lengths": lengths, "reasons": reasons}
  run["ls_limit"] = [1, 0] * 6
  return {"versions": {"warp": "1.20.1", "mujoco_warp": version}, "device": "CPU", "episodes": 2, "seed": 0, "runs": {"hopper_x": run}}


def test_compare_pairs_policies_and_episodes():
  ra = [10.0, 20.0, 1.0, 3.0, 30.0, 40.0, 5.0, 7.0, 50.0, 60.0, 9.0, 11.0]
  rb = [12.0, 22.0, 1.0, 3.0, 33.0, 41.0, 5.0, 7.0, 50.0, 66.0, 9.0, 11.0]
  a = _replay(ra, [100] * 12, [2] * 11 + [1], version="4.0.0")
  b = _replay(rb, [100] * 11 + [90], [2] * 12)
  lines = equivalence.compare(a, b).splitlines()
  assert lines[0].startswith("A: MJWarp 4.0.0 + Warp 1.20.1 on CPU; B: MJWarp 4.2.0")
  beh1 = next(line for line in lines if line.startswith("| hopper_x | 1 |"))
  # behaviour 1: policy means A 15, 35, 55 (mean 35) against B 17, 37, 58 (mean 37.33)
  p_means = stats.wilcoxon([15.0, 35.0, 55.0], [17.0, 37.0, 58.0]).pvalue
  p_episodes = stats.wilcoxon(ra[0:2] + ra[4:6] + ra[8:10], rb[0:2] + rb[4:6] + rb[8:10]).pvalue
  assert beh1 == f"| hopper_x | 1 | 3 | 35.0 | 37.3 | {p_means:.2g} | {p_episodes:.2g} | 100.0 | 100.0 | 0 | 0 | 50% | 50% |"
  beh2 = next(line for line in lines if line.startswith("| hopper_x | 2 |"))
  assert beh2 == "| hopper_x | 2 | 3 | 6.0 | 6.0 | 1 | 1 | 100.0 | 98.3 | 1 | 0 | 50% | 50% |"


def test_compare_refuses_other_episodes():
  a = _replay([0.0] * 12, [1] * 12, [2] * 12)
  b = _replay([0.0] * 12, [1] * 12, [2] * 12)
  b["seed"] = 1
  with pytest.raises(ValueError, match="different episodes"):
    equivalence.compare(a, b)
  b["seed"] = 0
  b["runs"]["hopper_x"]["behaviour"] = [1, 0, 1, 1] * 3
  with pytest.raises(ValueError, match="different policies or behaviours"):
    equivalence.compare(a, b)
