"""BrakeWalk-v0's compiled control step (exo_envs.task.brake_batch) against its plain twin
(exo_envs.task.brake_reference.ReferenceBrakeBatch), step by step: the state, the brakes'
modes, the clock and every output, through touchdowns, brakes engaging, holding and slipping."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import exo_envs  # noqa: F401
from exo_envs import BRAKE_WALK
from exo_envs.task.brake_batch import Out
from exo_envs.task.brake_reference import ReferenceBrakeBatch


@pytest.mark.parametrize("brakes, brake_torque", [("rule", 300.0), ("learned", 40.0), ("none", 300.0)])
def test_the_compiled_control_step_equals_its_plain_twin(brakes, brake_torque):
    env = gym.make(BRAKE_WALK, brakes=brakes, brake_torque=brake_torque, reset_phase_max=1.0)
    u = env.unwrapped
    rng = np.random.default_rng(7)
    seen = {"touchdowns": 0, "slipping": 0, "held": 0}
    for episode in range(3):
        env.reset(seed=episode)
        kernel = u.batch
        twin = ReferenceBrakeBatch(u.model, kernel.P, 1)
        for name in ("S", "ENV", "MODE", "SIGMA", "CMD"):
            getattr(twin, name)[:] = getattr(kernel, name)
        for _ in range(120):
            gamma = rng.uniform(-0.15, 0.15, (1, 5)) * np.asarray(u.config.torque_limits)
            commands = rng.integers(0, 2, (1, 2)) if brakes == "learned" else kernel.CMD.copy()
            out_k = kernel.run(slice(None), gamma, commands).copy()
            out_t = twin.run(slice(None), gamma, commands).copy()
            np.testing.assert_allclose(twin.S, kernel.S, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(twin.ENV, kernel.ENV, rtol=1e-9, atol=1e-9)
            np.testing.assert_array_equal(twin.MODE, kernel.MODE)
            np.testing.assert_allclose(out_t, out_k, rtol=1e-7, atol=1e-7)
            seen["touchdowns"] += int(out_k[0, Out.TOUCHDOWNS])
            seen["slipping"] += int((kernel.MODE == 2).any())
            seen["held"] += int((kernel.MODE == 1).any())
            if out_k[0, Out.EVENT]:
                break
    assert seen["touchdowns"] >= 1
    if brakes != "none":
        assert seen["held"] > 0
    if brakes == "learned":
        assert seen["slipping"] > 0
