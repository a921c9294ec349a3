"""Sweeps on Dask distributed (examples/sweep.py) give exactly what a local fmpy run gives, as a
tidy table: one row per run, its parameters and its final values.

A LocalCluster of two worker processes runs a small sweep; every point must equal, bit for bit,
the same simulation run directly in this process (same FMU, same inputs, deterministic model:
tolerance 0), and every survivor speed must be the analytic post-loss speed (at least 600 s after
the loss: docs/derivation.md section 3 puts the deviation near 1e-13 m/s then; 1e-9 m/s).
"""

import csv
import subprocess
import sys

from dask.distributed import Client, LocalCluster

from conftest import REPO_ROOT, post_loss_speed_chain_lose_3

sys.path.insert(0, str(REPO_ROOT / "examples"))
import sweep  # noqa: E402

# The table's columns, as docs/python.md and the README document them.
DOCUMENTED_COLUMNS = [
    "run", "lost_uav", "loss_time", "adaptation", "tau_p", "uav_model", "topology", "wind_north", "stop_time", "step",
    "alive_count", "alive", "airspeed_1", "airspeed_2", "airspeed_3", "airspeed_4",
    "mean_airspeed", "min_airspeed", "max_airspeed", "max_abs_error", "E",
]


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
        direct = sweep.simulate_point(fmu_bytes, point, 900.0, 0.1)
        assert {k: row[k] for k in sweep.RESULTS} == direct, "distributed = direct, bit for bit"
        speed, alive = expected[(row["lost_uav"], row["adaptation"])]
        assert row["alive"] == alive
        assert abs(row["min_airspeed"] - speed) < 1e-9 and abs(row["max_airspeed"] - speed) < 1e-9, row


def test_the_sweep_command_writes_one_row_per_run(fmu_path, defaults, sim, tmp_path):
    """examples/sweep.py as a user runs it: the CSV has the documented columns, one row per run
    with the run's parameters (the FMU's defaults where the sweep sets none), and final values
    equal to those of the same run made on its own through fmpy (tolerance 0: same binary, same
    inputs; the CSV's floats are repr, which reads back exactly)."""
    out = tmp_path / "sweep.csv"
    done = subprocess.run(
        [sys.executable, str(REPO_ROOT / "examples" / "sweep.py"), "--fmu", str(fmu_path), "--out", str(out),
         "--lost-uav", "3", "1", "--adaptation", "off", "after_loss", "--uav-model", "kinematic"],
        capture_output=True, text=True, timeout=600, cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    with open(out, newline="") as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames == DOCUMENTED_COLUMNS
        rows = list(reader)
    assert [r["run"] for r in rows] == ["0", "1", "2", "3"], "one row per run"
    assert [(int(r["lost_uav"]), int(r["adaptation"])) for r in rows] == [(3, 0), (3, 1), (1, 0), (1, 1)]
    for r in rows:
        # Parameters the sweep does not set are the FMU's defaults; uav_model is kinematic's code.
        assert int(r["uav_model"]) == 1 and int(r["topology"]) == defaults["topology"]
        assert float(r["loss_time"]) == defaults["loss_time"] and float(r["tau_p"]) == defaults["tau_p"]
        assert float(r["wind_north"]) == defaults["wind_north"]
        assert (float(r["stop_time"]), float(r["step"])) == (900.0, 0.1)
        # The same run on its own.
        lost = int(r["lost_uav"])
        res = sim({"lost_uav": lost, "adaptation": int(r["adaptation"]), "uav_model": 1}, force_kinematic=False)
        alive = [i for i in range(1, 5) if i != lost]
        assert r["alive"] == " ".join(map(str, alive)) and int(r["alive_count"]) == res.final("alive_count") == 3
        speeds = [float(res.final(f"uav[{i}].airspeed")) for i in alive]
        for i in range(1, 5):
            expected = str(float(res.final(f"uav[{i}].airspeed"))) if i in alive else ""
            assert r[f"airspeed_{i}"] == expected, (r, i)
        assert float(r["mean_airspeed"]) == sum(speeds) / len(speeds)
        assert (float(r["min_airspeed"]), float(r["max_airspeed"])) == (min(speeds), max(speeds))
        assert float(r["max_abs_error"]) == max(abs(float(res.final(f"uav[{i}].error_next"))) for i in alive)
        assert float(r["E"]) == float(res.final("E"))


def test_a_sweep_point_is_simulate_fmus_run_bit_for_bit(fmu_path):
    """The sweep drives the FMU itself and reads only the final values (no recorder); what it reads
    is what fmpy's simulate_fmu ends with, bit for bit, also with an input, a loss and a stop time
    off the grid's multiples of 1 s (so the last step and the isclose rule at the end are those of
    fmpy)."""
    from fmpy import simulate_fmu

    unzipdir = sweep._unpacked_fmu(fmu_path.read_bytes())
    names = ["uav[1].airspeed", "uav[2].airspeed", "uav[3].airspeed", "uav[4].airspeed", "uav[2].alive",
             "uav[4].error_next", "E", "alive_count"]
    for start, stop in [({"lost_uav": 2, "loss_time": 50.0, "uav_model": 1, "wind_north": 1.5, "tau_p": 0.2}, 123.4),
                        ({"uav_model": 2, "lost_uav": 3, "loss_time": 10.0}, 20.0)]:
        got = sweep.final_values(unzipdir, start, stop, 0.1, names)
        ref = simulate_fmu(unzipdir, stop_time=stop, output_interval=0.1, start_values=start, output=names)
        for name in names:
            assert got[name] == ref[name][-1], (name, got[name], ref[name][-1])
        assert not got["uav[2].alive"] if start["lost_uav"] == 2 else got["uav[2].alive"]

