"""Sweeps on Dask distributed (examples/sweep.py) give exactly what a local fmpy run gives.

A LocalCluster of two worker processes runs a small loss-time sweep; every point must equal, bit
for bit, the same simulation run directly in this process (same FMU, same inputs, deterministic
model), and every survivor speed must be the analytic post-loss speed (at least 600 s after the
loss: docs/derivation.md section 3 puts the deviation near 1e-13 m/s then; 1e-9 m/s).
"""

import sys

from dask.distributed import Client, LocalCluster

from conftest import REPO_ROOT, post_loss_speed_chain_lose_3

sys.path.insert(0, str(REPO_ROOT / "examples"))
import sweep  # noqa: E402


def test_local_cluster_sweep_matches_direct_runs(fmu_path, params):
    # Points whose outcomes differ: without adaptation the survivors settle at V*, with it at V0;
    # losing UAV 3 or UAV 1 (an end of the chain: the pattern stays attainable, V0) tells the
    # points' lost UAVs apart. A sweep that mixed up its points fails the per-point expectations.
    points = sweep.grid(lost_uav=[3, 1], adaptation=[0, 1], uav_model=[1])
    fmu_bytes = fmu_path.read_bytes()
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, Client(cluster) as client:
        rows = sweep.run_sweep(client, fmu_bytes, points, stop_time=900.0)
    assert [(r["lost_uav"], r["adaptation"]) for r in rows] == [(3, 0), (3, 1), (1, 0), (1, 1)]
    v_star = post_loss_speed_chain_lose_3(params)
    expected = {(3, 0): (v_star, "1 2 4"), (3, 1): (params["V0"], "1 2 4"),
                (1, 0): (params["V0"], "2 3 4"), (1, 1): (params["V0"], "2 3 4")}
    for point, row in zip(points, rows):
        assert row == sweep.simulate_point(fmu_bytes, point, 900.0, 0.1), "distributed = direct, bit for bit"
        speed, alive = expected[(row["lost_uav"], row["adaptation"])]
        assert row["alive"] == alive
        assert abs(row["min_airspeed"] - speed) < 1e-9 and abs(row["max_airspeed"] - speed) < 1e-9, row
