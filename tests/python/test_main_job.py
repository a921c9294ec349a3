"""The main job, examples/paper_experiment.py, run once as the README's experiment command runs
it (short stop time, kinematic aircraft, so the test stays quick), and what it writes checked."""

import re
import subprocess
import sys

from conftest import REPO_ROOT, post_loss_speed_chain_lose_3

FIGURES = [
    "fig3a_trajectories.png",
    "fig3b_phase_errors.png",
    "fig4a_errors_after_loss.png",
    "fig4b_speeds_after_loss.png",
    "fig5a_speeds_adaptation.png",
    "fig5b_shifts_adaptation.png",
    "UavFormation_paper_scenario.png",  # the documentation page's figure (docs/figures/)
]


def test_the_paper_experiment_writes_its_figures_and_summary(fmu_path, params, tmp_path):
    out = tmp_path / "results"
    done = subprocess.run(
        [sys.executable, str(REPO_ROOT / "examples" / "paper_experiment.py"), "--fmu", str(fmu_path),
         "--out", str(out), "--uav-model", "kinematic", "--stop-time", "400"],
        capture_output=True, text=True, timeout=600,
    )
    assert done.returncode == 0, done.stderr
    for name in FIGURES:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, f"{name} is not a plotted PNG"
    summary = (out / "summary.md").read_text()
    assert "final values at t = 400 s" in summary
    assert f"= {post_loss_speed_chain_lose_3(params):.10f} m/s" in summary, summary
    rows = [line for line in summary.splitlines() if line.startswith("| ") and "scenario" not in line]
    assert [r.split("|")[1].strip() for r in rows] == [
        "no loss", "UAV 3 lost, no adaptation", "UAV 3 lost, adaptation tau_p = 0.1",
    ]
    # UAV 3 is reported lost in the two loss scenarios, flying in the other.
    assert [("lost" in r.split("|")[4]) for r in rows] == [False, True, True]
    assert re.search(r"uav_model = kinematic", summary)
    # One column per link, each with one meaning: the no-loss run ends with links 1-2, 2-3, 3-4;
    # after losing UAV 3, UAV 2 leads link 2-4 and links 2-3, 3-4 are gone ("-").
    header = next(line for line in summary.splitlines() if line.startswith("| scenario"))
    columns = [c.strip() for c in header.strip("|").split("|")]
    links = [c for c in columns if c.startswith("error of link")]
    assert links == [f"error of link {k} (rad)" for k in ("1-2", "2-3", "3-4", "2-4")], columns
    cells = [[c.strip() for c in r.strip().strip("|").split("|")] for r in rows]
    by_link = {k: [cell[columns.index(f"error of link {k} (rad)")] for cell in cells] for k in ("2-3", "3-4", "2-4")}
    assert by_link["2-4"][0] == "-" and by_link["2-3"][0] != "-" and by_link["3-4"][0] != "-"
    for row in (1, 2):
        assert by_link["2-4"][row] != "-" and by_link["2-3"][row] == "-" and by_link["3-4"][row] == "-"
    assert "UAV 2 re-links to UAV 4 and leads link 2-4" in summary
