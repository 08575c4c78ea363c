"""Long lines are drawn through their per-bucket envelope (obs_mujoco.figures.save_figure): the
same pixels in a fraction of the drawing time."""
import numpy as np
from matplotlib.figure import Figure

from obs_mujoco.figures import BUCKETS, envelope_indices, save_figure


def test_the_envelope_keeps_each_buckets_first_last_lowest_and_highest_sample():
    rng = np.random.default_rng(5)
    n = 10 * BUCKETS + 7
    x = np.cumsum(rng.uniform(0.5, 1.5, n))
    y = np.cumsum(rng.normal(size=n))
    keep = envelope_indices(x, y)
    assert keep[0] == 0 and keep[-1] == n - 1 and np.all(np.diff(keep) > 0)
    edges = np.linspace(0, n, BUCKETS + 1).astype(int)
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = keep[(keep >= lo) & (keep < hi)]
        assert lo in inside and hi - 1 in inside
        assert y[inside].min() == y[lo:hi].min() and y[inside].max() == y[lo:hi].max()
        assert len(inside) <= 4
    assert len(keep) <= 4 * BUCKETS


def test_short_unsorted_or_non_finite_lines_are_kept_whole():
    n = 4 * BUCKETS + 1
    assert envelope_indices(np.arange(4 * BUCKETS), np.zeros(4 * BUCKETS)) is None
    assert envelope_indices(np.arange(n), np.zeros(n)) is not None
    assert envelope_indices(np.arange(n)[::-1], np.zeros(n)) is None          # a path, not time
    y = np.zeros(n)
    y[3] = np.nan
    assert envelope_indices(np.arange(n), y) is None


def test_save_figure_thins_plain_lines_and_keeps_marked_ones(tmp_path):
    t = np.linspace(0.0, 1.0, 50 * BUCKETS)
    fig = Figure()
    ax = fig.add_subplot()
    plain, = ax.plot(t, np.sin(40 * t))
    marked, = ax.plot(t, np.cos(40 * t), "o", markersize=1)
    save_figure(fig, tmp_path / "f.png")
    assert len(plain.get_xdata()) <= 4 * BUCKETS and len(marked.get_xdata()) == len(t)
    assert (tmp_path / "f.png").stat().st_size > 0
