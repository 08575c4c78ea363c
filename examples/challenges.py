"""Chapter 7's design (adaptive global SMC, the MuJoCo arm's default P2) against computed torque
under challenges: the command delayed by 0 to 3 control periods (1 ms each) and every body's
mass scaled by a random factor in [0.8, 1.2], one campaign on Dask. Prints the worst joint's
max |e| on [4, 12] s per design and delay (the median over the mass draws) and writes the
campaign's report.

    python examples/challenges.py            # runs/challenges-ch07/report.md
"""

from pathlib import Path

from obs_mujoco.campaign import points, run_campaign
from obs_mujoco.campaign_report import write_report
from obs_mujoco.variation import combinations, parse

SCENARIO = "ch07.mujoco"
DESIGNS = ("agsmc", "computed_torque")
AXES = ("delay.action=0,1,2,3", "param.*.mass~uniform(0.8,1.2)")
MASS_DRAWS = 3
FIXED = {"metrics_from": 4.0}  # the window of the chapter's tracking claims, [4, 12] s
JOINTS = ("q1", "q2", "q3")
OUT = Path("runs/challenges-ch07")


def main() -> None:
    specs = [parse(a) for a in AXES]
    varied = combinations(specs, MASS_DRAWS, seed=0)
    todo = [p for d in DESIGNS for p in points(SCENARIO, d, varied, range(1), FIXED)]
    table = run_campaign(todo, OUT, workers=2, varied=[s.name for s in specs])
    worst = table[[f"y/{j}.max" for j in JOINTS]].max(axis=1)
    summary = (
        table.assign(worst=worst)
        .groupby(["controller", "setting.delay.action"])["worst"]
        .median()
        .unstack(0)
    )
    print("max |e| on [4, 12] s, worst joint, median over the mass draws (rad):")
    print(summary.to_string(float_format=lambda v: f"{v:.3g}"))
    print(f"report: {write_report(OUT)}")


if __name__ == "__main__":
    main()
