from obs_mujoco.campaign import done_keys, points, point_key, run_campaign


def test_campaign_runs_on_dask_and_resumes(tmp_path):
    todo = points("demo.pendulum.ode", None, {"mass_scale": [0.8, 1.0]}, range(2),
                  {"duration": 0.5})
    assert len({point_key(sc) for sc in todo}) == 4
    table = run_campaign(todo, tmp_path)
    assert len(table) == 4 and set(table["setting.mass_scale"]) == {0.8, 1.0}
    exact = table[table["setting.mass_scale"] == 1.0]["y/q1.max"]
    off = table[table["setting.mass_scale"] == 0.8]["y/q1.max"]
    assert off.min() > exact.max()
    # an interrupted campaign: one result lost; the rerun computes only that one
    lost = sorted((tmp_path / "results").glob("*.parquet"))[0]
    lost.unlink()
    calls = []
    table = run_campaign(todo, tmp_path, on_done=lambda i, n: calls.append(n))
    assert calls == [1] and len(table) == 4 and len(done_keys(tmp_path)) == 4
