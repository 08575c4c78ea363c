"""Run a scenario, read its arrays and metrics, change a setting, and get a pandas table.

Chapter 7's arm in MuJoCo over its default 12 s, so that the metrics window (the second half of
the run, 6-12 s) lies after the transient: the book's printed law (preset P1) against this
project's per-joint reconstruction (P2, the default)."""
from obs_mujoco import Scenario, run_scenario

run = run_scenario(Scenario.make("ch07.mujoco"))             # P2, 12 s
t0, t1 = run.meta["metrics_window"]
print("q1 at the end:", run["y/q1"][-1], "rad; its reference", run["r/q1d"][-1], "rad")
print(f"RMS tracking error of q1 on [{t0:g}, {t1:g}] s with P2:", run.metrics["y/q1"]["rms"],
      "rad")

# any setting of `obs-mujoco show ch07.mujoco`: here the book's printed law
printed = run_scenario(Scenario.make("ch07.mujoco", settings={"preset": "P1"}))
print("the same with the printed law P1:", printed.metrics["y/q1"]["rms"], "rad")
print("P1 / P2 RMS ratio:", printed.metrics["y/q1"]["rms"] / run.metrics["y/q1"]["rms"])

table = run.to_dataframe()               # one column per signal, indexed by time
print(table[["y/q1", "r/q1d", "u/u1"]].describe())
print("units:", table.attrs["units"]["u/u1"])
