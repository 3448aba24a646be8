"""One control step of a rollout's worlds, as Warp launches: ``policy (3 launches) → substeps × mjw.step →
outcome (observation, reward, descriptors, termination) → feet_contact``, and the reset that starts an
episode. Launches only, no host sync (but for recording a trajectory), so that a rollout can capture them as
a graph; what runs them, on which stream, and what is read back is warpevo/rollout.py's."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import mujoco_warp as mjw
import warp as wp

from warpevo.kernels import contacts, outcome, policy, reset

from .config import EnvConfig
from .envs import BEHAVIOUR_VALUE, EnvSpec
from .envs.layout import EnvLayout
from .network import NetworkSpec

if TYPE_CHECKING:
  from .rollout import DeviceArrays, ModelArrays, Trajectory

# MJWarp overflow bits that mean a capacity was exceeded (its results are then wrong, not just inexact).
OVERFLOW_MASK = int(mjw.OverflowType.NEFC | mjw.OverflowType.NJMAX_NNZ | mjw.OverflowType.BROADPHASE | mjw.OverflowType.NARROWPHASE | mjw.OverflowType.CCD)


class ControlStep:
  """The launches of one control step over nworld worlds: the robot (env, layout), its MJWarp model and
  data (m, d), the rollout's device arrays and constants (warpevo.rollout's DeviceArrays, ModelArrays)."""

  def __init__(
    self,
    env: EnvSpec,
    env_cfg: EnvConfig,
    layout: EnvLayout,
    net: NetworkSpec,
    substeps: int,
    m: mjw.Model,
    d: mjw.Data,
    arrays: DeviceArrays,
    consts: ModelArrays,
    device: str,
  ):
    self.env, self.env_cfg, self.layout, self.net, self.substeps = env, env_cfg, layout, net, substeps
    self.m, self.d, self.arrays, self.consts, self.device = m, d, arrays, consts, device
    self.nworld = d.nworld
    self.noise_std = 0.0  # the action noise's std, baked into the launches (and a captured graph)
    # Called after every substep when set; only while launching eagerly (a host read cannot be captured):
    # tools/bench.py's solver case reads the solver's iterations there.
    self.after_substep: Callable[[], None] | None = None
    # The kernels' constant arguments, built once rather than at every launch.
    self.observation_model = [  # observation.observe_world's model group, leading the reset's and the outcome's
      env.root_kind,
      wp.vec3(*layout.root_offset),
      layout.z_initial,
      wp.vec2(*env.target),
      consts.joint_qposadr,
      consts.joint_dofadr,
      consts.joint_lower,
      consts.joint_upper,
      BEHAVIOUR_VALUE,
      *layout.obs_bases,
    ]

  def _launch(self, kernel, dim, inputs):
    wp.launch(kernel, dim=dim, inputs=inputs, device=self.device)

  def reset(self) -> None:
    """Starts an episode in the worlds marked in arrays.reset_mask (MJWarp's reset, the robot's initial
    state, the episode's sums zeroed, its first observation)."""
    mjw.reset_data(self.m, self.d, reset=self.arrays.reset_mask)
    self._launch(
      reset.reset_worlds,
      self.nworld,
      [
        *self.observation_model,
        self.env_cfg.reset_noise,
        self.consts.qpos0,
        self.consts.park_qpos,
        self.arrays.reset_mask,
        self.arrays.reset_seed,
        self.arrays.active,
        self.arrays.behaviour,
        self.d.qpos,
        self.d.qvel,
        self.arrays.track,
        self.arrays.done,
        self.arrays.returns,
        self.arrays.term_sums,
        self.arrays.lengths,
        self.arrays.reasons,
        self.arrays.episode_overflow,
        self.arrays.feet,
        self.arrays.descriptors,
        self.arrays.obs_sum,
        self.arrays.obs_sumsq,
        self.arrays.obs_count,
        self.arrays.obs,
      ],
    )

  def policy(self) -> None:
    n, net, L, done = self.nworld, self.net, self.layout, self.arrays.done
    self._launch(
      policy.normalize_inputs,
      (L.nobs, n),
      [
        self.arrays.obs,
        self.arrays.norm_mean,
        self.arrays.norm_std,
        self.arrays.world_group,
        self.arrays.collect,
        done,
        self.arrays.x,
        self.arrays.obs_sum,
        self.arrays.obs_sumsq,
        self.arrays.obs_count,
      ],
    )
    self._launch(
      policy.hidden_layer,
      (net.nhidden - net.nhidden // 2, n),
      [self.arrays.ngated, self.arrays.params, self.arrays.x, self.arrays.world_group, done, self.arrays.hidden],
    )
    self._launch(
      policy.output_layer,
      (L.nact, n),
      [net.nin, self.noise_std, self.arrays.params, self.arrays.hidden, self.arrays.noise_seed, self.arrays.lengths, done, self.d.ctrl],
    )

  def physics(self) -> None:
    for _ in range(self.substeps):
      mjw.step(self.m, self.d)
      if self.after_substep is not None:
        self.after_substep()

  def outcome(self) -> None:
    """Observes, rewards, describes and terminates every live world, then clears the feet contacts."""
    env = self.env
    self._launch(
      outcome.outcome,
      self.nworld,
      [
        *self.observation_model,
        self.layout.dt,
        self.consts.term_kind,
        self.consts.term_angle,
        self.consts.weights,
        max(env.z_fall, -1.0e30),
        min(env.pitch_limit, 1.0e30),
        self.env_cfg.max_steps,
        OVERFLOW_MASK,
        self.consts.park_qpos,
        self.consts.foot_fatal,
        self.d.overflow,
        self.arrays.behaviour,
        self.d.qpos,
        self.d.qvel,
        self.d.ctrl,
        self.arrays.feet,
        self.arrays.obs,
        self.arrays.track,
        self.arrays.returns,
        self.arrays.term_sums,
        self.arrays.descriptors,
        self.arrays.lengths,
        self.arrays.reasons,
        self.arrays.done,
        self.arrays.episode_overflow,
      ],
    )

  def feet_contact(self) -> None:
    """Marks the feet on the floor (into the rows the outcome cleared)."""
    self._launch(
      contacts.feet_contact,
      self.d.naconmax,
      [self.layout.floor_geom, self.consts.geom_foot, self.d.nacon, self.d.contact.geom, self.d.contact.worldid, self.arrays.done, self.arrays.feet],
    )

  def stages(self) -> dict:
    """The launches of one control step, in order, by stage name (for per-stage timing)."""
    return {
      "policy": self.policy,
      "physics": self.physics,
      "outcome": self.outcome,
      "feet_contact": self.feet_contact,
    }

  def run(self, trajectory: Trajectory | None = None) -> None:
    """One control step of every world (launches only, unless recording a trajectory)."""
    if trajectory is not None:
      trajectory.obs.append(self.arrays.obs.numpy().copy())
      trajectory.live.append(self.arrays.done.numpy() == 0)
    self.policy()
    if trajectory is not None:
      trajectory.ctrl.append(self.d.ctrl.numpy().copy())
    self.physics()
    if trajectory is not None:  # the state the reward sees, before a finished world is parked
      trajectory.qpos.append(self.d.qpos.numpy().copy())
    self.outcome()
    self.feet_contact()
