"""What a run's figure shows: estimates over their truth, one unit per axis, overlays, labelled
categorical steps, thresholds as lines, distinct colours beyond ten lines, at most ten panels a
page, and a chattering controller that no longer hides the others in ``compare``."""
import numpy as np
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure

from obs_mujoco import Scenario, run_scenario
from obs_mujoco.figures import (MAX_PAGES, PAGE_PANELS, chattering, page_paths, paginate,
                                plot_run, run_panels)
from obs_mujoco.folders import RUN_FILES
from shared import shared_run


def drawn(run) -> list:  # noqa: ANN001
    """Every panel of the run drawn into its own axis."""
    panels = [p for p in run_panels(run) if callable(p)]
    fig = Figure()
    axes = fig.subplots(len(panels), 1)
    for a, draw in zip(axes, panels):
        draw(a, run.t)
    return list(axes)


def test_every_page_a_run_can_write_is_a_run_file():
    names = [p.name for p in page_paths("run.png", MAX_PAGES)]
    assert names[0] == "run.png" and set(names) <= RUN_FILES and len(set(names)) == MAX_PAGES


def test_ch09_fault_residuals_overlaid_isolation_labelled_threshold_drawn(tmp_path):
    run = shared_run(Scenario.make("ch09.fault", settings={"duration": 36.0}))
    axes = drawn(run)
    overlay = next(a for a in axes if a.get_ylabel().startswith("UIO output error norms"))
    assert len(overlay.get_lines()) == 7 and overlay.get_yscale() == "log"
    assert [t.get_text() for t in overlay.get_legend().get_texts()][:2] == ["|S1|", "|S2|"]
    iso = next(a for a in axes if a.get_ylabel() == "isolated")
    assert [t.get_text() for t in iso.get_yticklabels()] == ["none", "S2", "S3", "S4", "S5",
                                                             "S14", "S23"]
    assert iso.get_lines()[0].get_ydata()[-1] == 0            # S2, the set of thruster 5
    glr = next(a for a in axes if a.get_ylabel().startswith("detector.glr"))
    h = float(run.meta["settings"]["threshold"])
    assert glr.get_yscale() == "log"
    assert any(np.allclose(l.get_ydata(), h) and "threshold" in l.get_label()
               for l in glr.get_lines())
    u = next(a for a in axes if a.get_ylabel().startswith("u [duty]"))
    lines = u.get_lines()
    assert len(lines) == 12 and len({to_rgba(l.get_color()) for l in lines}) == 12
    faulty = next(l for l in lines if l.get_label().startswith("u5"))
    assert faulty.get_linewidth() == 2.0 and to_rgba(faulty.get_color()) == to_rgba("k")
    assert not any("mixed" in a.get_ylabel() for a in axes)
    assert len(paginate(run_panels(run))) == 1
    assert plot_run(run, tmp_path / "run.png").is_file()


def test_ch04_estimates_are_drawn_over_their_truth_one_unit_per_axis(tmp_path):
    run = run_scenario(Scenario.make("ch04.s2", settings={"duration": 5.0}))
    axes = drawn(run)
    over = [a for a in axes if any(l.get_label().startswith("estimate (obs.x_hat")
                                   for l in a.get_lines())]
    assert len(over) == 6
    for i, a in enumerate(over):
        truth, estimate = a.get_lines()
        assert truth.get_label() == f"state/x{i + 1} (truth)"
        np.testing.assert_array_equal(estimate.get_ydata(), run["signals/obs.x_hat"][:, i])
    errors = [a for a in axes if a.get_ylabel().startswith("|estimation error|")]
    assert [a.get_ylabel() for a in errors] == ["|estimation error| [g/L]",
                                                "|estimation error| [mmol/L]"]
    assert all(a.get_yscale() == "log" for a in errors)
    assert not any("mixed" in a.get_ylabel() for a in axes)
    pages = paginate(run_panels(run))
    assert all(len(p) <= PAGE_PANELS for p in pages) and len(pages) <= MAX_PAGES
    plot_run(run, tmp_path / "run.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == [p.name for p in sorted(
        page_paths(tmp_path / "run.png", len(pages)))]


def test_a_chattering_run_is_singled_out_and_the_smooth_ones_are_not():
    t = np.linspace(0, 1, 1001)
    smooth = np.sin(2 * np.pi * t)
    band = smooth + 5 * np.where(np.arange(len(t)) % 2, 1.0, -1.0)
    assert chattering({"smc": band, "ct": smooth, "pd": 1.1 * smooth}) == {"smc"}
    assert chattering({"ct": smooth, "pd": 1.1 * smooth}) == set()
