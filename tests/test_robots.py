"""Robots as data: the Walker2d and the HalfCheetah train from their YAML, and a robot that is not in the
package (an MJCF and a YAML in a folder of the user's own, on Hydra's search path) trains through the command
and the Python API with no edit to warpevo."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import warpevo
from warpevo.cli import UsageError, check_overrides
from warpevo.log.reader import read

TINY = ["max_generations=2", "es.pairs=2", "env.max_steps=20", "device=cpu", "quiet=true"]

STRIDER_XML = """<mujoco model="strider">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.004125"/>
  <default>
    <joint limited="true"/>
    <geom type="capsule" density="1000" friction="0.8 0.1 0.1" contype="1" conaffinity="0"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="30"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05" contype="0" conaffinity="1"/>
    <body name="body" pos="0 0 0.5">
      <joint name="rootx" type="slide" axis="1 0 0" limited="false"/>
      <joint name="rootz" type="slide" axis="0 0 1" limited="false"/>
      <joint name="rooty" type="hinge" axis="0 1 0" limited="false"/>
      <geom name="body_geom" fromto="-0.3 0 0 0.3 0 0" size="0.05"/>
      <body name="front" pos="0.3 0 0">
        <joint name="front_hip" type="hinge" axis="0 1 0" range="-60 60"/>
        <geom name="front_leg" fromto="0 0 0 0 0 -0.4" size="0.04"/>
      </body>
      <body name="back" pos="-0.3 0 0">
        <joint name="back_hip" type="hinge" axis="0 1 0" range="-60 60"/>
        <geom name="back_leg" fromto="0 0 0 0 0 -0.4" size="0.04"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="front_hip"/>
    <motor joint="back_hip"/>
  </actuator>
</mujoco>
"""

STRIDER_YAML = """# @package _global_
env:
  name: strider
  reward_variant: go
  robot:
    mjcf: strider.xml
    torso: body
    feet: [front_leg, back_leg]
    fatal_contacts: [back_leg]
    z_fall: 0.2
    observation: [joints, feet, torso]
    terms:
      progress: {kind: progress}
      effort: {kind: ctrl_sq}
      upright: {kind: alive}
    rewards:
      go:
        - {progress: 1, effort: -0.1}
        - {progress: -1, effort: -0.1, upright: 1/dt}
    classes:
      commanded: [forward, backward]
network:
  hidden: 16
"""


@pytest.fixture(scope="module")
def own(tmp_path_factory) -> Path:
  """A folder of the user's: env/strider.yaml beside env/strider.xml."""
  d = tmp_path_factory.mktemp("own")
  (d / "env").mkdir()
  (d / "env" / "strider.xml").write_text(STRIDER_XML)
  (d / "env" / "strider.yaml").write_text(STRIDER_YAML)
  return d


def _logged(out: Path) -> tuple[dict, dict]:
  rec = read(str(out / "seed_1.mcap"))
  return rec.run, rec.generations[-1]


@pytest.mark.parametrize("robot,nobs,terms", [("walker2d", 8 + 12 + 2 + 2, ["progress", "alive"]), ("half_cheetah", 8 + 12 + 6 + 2, ["progress", "alive"])])
def test_new_robots_train(robot, nobs, terms, tmp_path):
  summaries = warpevo.train([f"env={robot}", *TINY], str(tmp_path))
  assert summaries[0]["generations"] == 2
  run, last = _logged(tmp_path)
  assert run["nobs"] == nobs and list(last["term_sums"]) == terms
  assert run["config"]["env"]["robot"]["classes"]["commanded"] == ["forward", "backward"]
  assert run["config"]["env"]["reward_variant"] == "progress_alive"  # the default: pybullet's alive bonus


def test_a_robot_of_ones_own_trains_through_the_api(own, tmp_path):
  search = f"hydra.searchpath=[file://{own}]"
  summaries = warpevo.train([search, "env=strider", *TINY], str(tmp_path))
  assert summaries[0]["generations"] == 2
  run, last = _logged(tmp_path)
  assert run["config"]["env"]["robot"]["mjcf"] == str(own / "env" / "strider.xml")  # absolute: readable anywhere
  assert run["nobs"] == 2 * 2 + 2 + 8 + 2 and run["nparam"] == (16 + 1) * 16 + (16 + 1) * 2  # 16 inputs, 16 hidden, 2 outputs
  assert list(last["term_sums"]) == ["progress", "effort", "upright"]
  assert last["term_sums"]["effort"] > 0  # the controls' mean square, summed
  policy = warpevo.Policy.load(str(tmp_path / "seed_1.mcap"))  # its log alone rebuilds the network
  assert policy.env == "strider" and policy.obs_size == 16 - 2  # act() appends the behaviour inputs


def test_a_robot_of_ones_own_trains_through_the_command(own, tmp_path):
  env = dict(os.environ, PYTHONUNBUFFERED="1")
  args = [f"hydra.searchpath=[file://{own}]", "env=strider", *TINY, f"hydra.run.dir={tmp_path}/run"]
  p = subprocess.run([sys.executable, "-m", "warpevo", *args], cwd=tmp_path, capture_output=True, text=True, env=env, timeout=600)
  assert p.returncode == 0, p.stderr
  assert json.loads((tmp_path / "run" / "summary.json").read_text())["replications"][0]["generations"] == 2


def test_a_robot_of_ones_own_is_a_choice_only_on_its_search_path(own):
  with pytest.raises(UsageError, match=r"^unknown env 'strider'; valid choices: ant, half_cheetah, hopper, walker2d$"):
    check_overrides(["env=strider"])
  with pytest.raises(UsageError, match=r"^unknown env 'striders'; valid choices: ant, half_cheetah, hopper, strider, walker2d$"):
    check_overrides([f"hydra.searchpath=[file://{own}]", "env=striders"])
  with pytest.raises(UsageError, match=r"^unknown reward term 'speed' in env.robot.rewards.go\[0\]; valid choices: progress, effort, upright$"):
    check_overrides([f"hydra.searchpath=[file://{own}]", "env=strider", "+env.robot.rewards.go.0.speed=1"])


@pytest.mark.parametrize(
  "overrides", [["env=hopper", "env.reward_variant=in_place", "env.displacement_weight=3"], ["env=ant", "env.reward_variant=reference_code"]]
)
def test_a_config_from_before_robots_were_data_is_the_packages_robot(overrides):
  """Logs before schema v5 hold no env.robot: their robot is the package's of env.name, with their settings."""
  from warpevo import envs
  from warpevo.config import from_dict, to_dict

  cfg = check_overrides(overrides)
  old = to_dict(cfg)
  del old["env"]["robot"]
  assert from_dict(old).env.robot is None
  assert envs.spec(from_dict(old).env) == envs.spec(cfg.env)
