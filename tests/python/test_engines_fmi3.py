"""FMI 3.0 archives in the co-simulation engines.

- Ecos (ecospy) runs the FMI 3.0 archive of UavFormation; its run gives exactly the bits of the
  same Ecos run of the FMI 2.0 archive (one library, the same arithmetic; tolerance 0).
- libcosim (libcosimpy 0.0.6) is not run on FMI 3.0 archives: adding one as a local slave ends
  the Python process with a segmentation fault inside libcosim (measured on this machine; no
  error status comes back), so the engine table lists libcosim with the FMI 2.0 archives only.
"""

from pathlib import Path

from ecospy import EcosSimulation, EcosSimulationStructure

REPO_ROOT = Path(__file__).resolve().parents[2]
KINEMATIC = 1


def ecos_run(path):
    ss = EcosSimulationStructure()
    ss.add_model("a", str(path))
    sim = EcosSimulation(structure=ss, step_size=0.1)
    sim.set_integer("a::uav_model", KINEMATIC)
    sim.set_integer("a::lost_uav", 3)
    sim.set_real("a::loss_time", 2.0)
    sim.init()
    sim.step_until(10.0)
    names = ["formation_speed", "uav[1].airspeed", "uav[2].north", "uav[4].desired_next"]
    values = [sim.get_real(f"a::{n}") for n in names] + [sim.get_integer("a::alive_count")]
    sim.terminate()
    sim.free()
    return values


def test_ecos_runs_the_fmi3_archive_as_the_fmi2_one():
    fmi3 = ecos_run(REPO_ROOT / "target" / "fmu" / "fmi3" / "UavFormation.fmu")
    fmi2 = ecos_run(REPO_ROOT / "target" / "fmu" / "UavFormation.fmu")
    assert fmi3 == fmi2
    assert fmi3[-1] == 3, "the loss at 2 s happened"
