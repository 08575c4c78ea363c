"""Run a scenario, read its arrays and metrics, change a gain, and get a pandas table."""
from obs_mujoco import Scenario, run_scenario

# chapter 7's arm in MuJoCo with the book's controller (preset P2), 2 s
run = run_scenario(Scenario.make("ch07.mujoco", settings={"duration": 2.0}))
print("q1 at the end:", run["y/q1"][-1], "rad; its reference", run["r/q1d"][-1])
print("RMS tracking error of q1:", run.metrics["y/q1"]["rms"], "rad")

# the same with a larger sliding gain k (any setting of `obs-mujoco show ch07.mujoco`)
stiffer = run_scenario(Scenario.make("ch07.mujoco", settings={"duration": 2.0, "k": 5.0}))
print("with k = 5:", stiffer.metrics["y/q1"]["rms"], "rad")

table = run.to_dataframe()               # one column per signal, indexed by time
print(table[["y/q1", "r/q1d", "u/u1"]].describe())
print("units:", table.attrs["units"]["u/u1"])
