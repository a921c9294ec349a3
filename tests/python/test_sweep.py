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
    points = sweep.grid(loss_time=[200.0, 300.0], lost_uav=[3], adaptation=[0], uav_model=[1])
    fmu_bytes = fmu_path.read_bytes()
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, Client(cluster) as client:
        rows = sweep.run_sweep(client, fmu_bytes, points, stop_time=900.0)
    assert [r["loss_time"] for r in rows] == [200.0, 300.0]
    expected = post_loss_speed_chain_lose_3(params)
    for point, row in zip(points, rows):
        assert row == sweep.simulate_point(fmu_bytes, point, 900.0, 0.1)
        assert row["alive"] == "1 2 4"
        assert abs(row["min_airspeed"] - expected) < 1e-9 and abs(row["max_airspeed"] - expected) < 1e-9
