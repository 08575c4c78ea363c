"""Campaign speed-up: a 16-point ch07.mujoco campaign (mass mismatch x seeds, 4 s each) on a
Dask LocalCluster of 2 process workers (one thread each) against 1; the clusters are started
and their workers' imports warmed before the clock starts. Higher is better."""
import tempfile
import time
from pathlib import Path

from obs_mujoco.campaign import grid, points, run_campaign

NAME, TARGET, UNIT = "campaign_speedup", 1.8, "time with 1 worker / time with 2 (>= target)"
HIGHER_IS_BETTER = True


def _warm() -> bool:
    import obs_mujoco.chapters  # noqa: F401 - the workers import the chapters once, untimed
    from obs_mujoco.scenario import registry
    return bool(registry())


def _time(workers: int) -> float:
    from distributed import Client, LocalCluster
    todo = points("ch07.mujoco", None, grid(mismatch=[0.8, 0.9, 1.1, 1.2]), range(4),
                  {"duration": 4.0})
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        client.run(_warm)
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            run_campaign(todo, Path(tmp), scheduler=cluster.scheduler_address)
            return time.perf_counter() - start


def measure() -> tuple[float, str]:
    one, two = _time(1), _time(2)
    return one / two, (f"16 points: {one:.1f} s with 1 worker ({16 / one * 60:.0f} points/min), "
                       f"{two:.1f} s with 2 ({16 / two * 60:.0f} points/min)")


if __name__ == "__main__":
    print(NAME, *measure())
