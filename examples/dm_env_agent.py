"""Chapter 7's arm as a dm_env environment: a random agent within the action bounds, then the
book's controller driven through the same environment, and the episode saved like any run."""
import numpy as np

import obs_mujoco.env as envs

env = envs.make("ch07.mujoco", duration=1.0, reward=True)
print(env.observation_spec())
print(env.action_spec())

rng = np.random.default_rng(0)
ts, total = env.reset(), 0.0
while not ts.last():
    ts = env.step(rng.uniform(-50.0, 50.0, env.action_spec().shape))
    total += ts.reward
print(f"random torques: return {total:.3g} (minus the summed squared tracking error)")

ts, total = env.reset(), 0.0
while not ts.last():
    ts = env.step(env.controller_action())      # the scenario's own controller
    total += ts.reward
print(f"book controller: return {total:.3g}")
run = env.save("runs/dm_env_episode")
print(f"saved {len(run.t)} samples of {run.meta['scenario']} to runs/dm_env_episode")
