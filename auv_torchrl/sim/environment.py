"""composer.Environment with a leaner physics substep: the same calls, less overhead per substep."""

from __future__ import annotations

import mujoco
import numpy as np
from dm_control import composer
from dm_control.mujoco import engine
from dm_control.rl import control

_WARNING_NAMES = list(mujoco.mjtWarning.__members__)
_SUBSTEP_HOOKS = ("_before_substep", "_after_substep")


class Environment(composer.Environment):
    """Each substep runs what composer's does, in its order: the task's before_substep hook, dm_control's
    (legacy) physics step, the PhysicsError check on MuJoCo's warning counters, the task's after_substep.

    composer calls these through its hook dispatcher and `Physics.step`, whose context manager, integrator
    lookup and wrappers are a visible share of a substep (docs/SIM.md). The same MuJoCo functions
    run on the same data, so states are bit-identical (tested). Where an entity or extra hook listens to
    substeps, or the physics is not dm_control's legacy step, composer's own substep runs."""

    def _substep(self, action):
        if self._lean_for is not self._physics:  # checked once per Physics (composer may build a new one)
            self._lean_for, self._lean_ok = self._physics, self._can_be_lean()
        if not self._lean_ok:
            return super()._substep(action)
        physics, proxy, rs = self._physics, self._physics_proxy, self._random_state
        self._task.before_substep(proxy, action, rs)
        m, d = physics.model.ptr, physics.data.ptr
        warnings, before = physics._warnings, self._warnings_before
        np.copyto(before, warnings)
        if self._rk4:
            mujoco.mj_step(m, d)
        else:
            mujoco.mj_step2(m, d)
        mujoco.mj_step1(m, d)
        if (warnings > before).any():
            self._raise_physics_error(warnings > before)
        self._task.after_substep(proxy, rs)

    _lean_for = _lean_ok = None  # the Physics the check was made for, and its outcome

    def _can_be_lean(self) -> bool:
        physics = self._physics
        hooks = (getattr(self._hooks, name) for name in _SUBSTEP_HOOKS)
        if any(h.entity_hooks or h.extra_hooks for h in hooks) or not getattr(physics, "legacy_step", False):
            return False
        if not hasattr(physics, "_warnings") or not hasattr(physics, "_warnings_cause_exception"):
            return False
        self._rk4 = physics.model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4.value
        self._warnings_before = np.empty_like(physics._warnings)
        return True

    def _raise_physics_error(self, new):
        message = engine._INVALID_PHYSICS_STATE.format(
            warning_names=", ".join(np.compress(new, _WARNING_NAMES))
        )
        if self._physics._warnings_cause_exception:
            raise control.PhysicsError(message)
        from absl import logging

        logging.warning(message)
