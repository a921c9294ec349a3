"""UavFormation inside two real co-simulation engines, next to other FMU instances.

- libcosim (libcosimpy; integer-nanosecond times): one instance loses UAV 3 by parameter, a second
  one by an override of its latched input `uav[3].failed` set by the master at t = 300 s. They
  must be bit-identical after the loss (the input acts from the step that starts at 300 s, the
  parameter exactly at 300 s), and with the default adaptation the survivors return to V0.
- The choices (`uav_model`, `topology`, `adaptation`) are Integer variables, so both engines can
  set them: each test below sets them to non-default values and checks their effect.
- Ecos (ecospy): a "crash-site" scenario. Formation A loses UAV 3 at t = 0, whose outputs then
  freeze at its initial position; formation B's target inputs are connected to A's `uav[3].north`
  and `uav[3].east`, so B orbits the lost aircraft's last known position.
"""

import math

from ecospy import EcosSimulation, EcosSimulationStructure
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from conftest import ADAPT_OFF, KINEMATIC, RING, post_loss_speed_chain_lose_3

def successor_shift(phase_head, phase_tail):
    """p = wrap2pi(lambda (phi_head - phi_tail)) with lambda = 1 (docs/model.md)."""
    return (phase_head - phase_tail) % (2 * math.pi)


STEP = 0.1
STOP = 900.0
NS = 1_000_000_000  # libcosim counts time in integer nanoseconds


def test_libcosim_parameter_and_input_losses_agree(fmu_path, variables, params):
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_size=int(STEP * NS))
    by_param = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="by_parameter"))
    by_input = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="by_input"))
    vr = {name: v.valueReference for name, v in variables.items()}
    for slave in (by_param, by_input):
        assert ex.integer_initial_value(slave, vr["uav_model"], KINEMATIC)
    assert ex.integer_initial_value(by_param, vr["lost_uav"], 3)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    override = CosimManipulator.create_override()
    ex.add_manipulator(override)

    assert ex.simulate_until(300 * NS)
    assert override.slave_boolean_values(by_input, [vr["uav[3].failed"]], [True])
    assert ex.simulate_until(int(STOP * NS))

    speeds = [vr[f"uav[{i}].airspeed"] for i in (1, 2, 4)]
    a = observer.last_real_values(by_param, speeds)
    b = observer.last_real_values(by_input, speeds)
    assert a == b, "bit-identical after the loss"
    # Adaptation after the loss brings every survivor back to V0; at 900 s the transient is down to
    # ~1e-12 m/s (measured decay 0.059 1/s after the saturated phase, docs/derivation.md section 3).
    assert all(abs(v - params["V0"]) < 1e-9 for v in a), a
    assert observer.last_boolean_values(by_input, [vr["uav[3].alive"]]) == [False]


def test_libcosim_sets_the_choices(fmu_path, variables, params):
    """uav_model, topology and adaptation set through libcosim change what the FMU does."""
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_size=int(STEP * NS))
    vr = {name: v.valueReference for name, v in variables.items()}
    names = ["six_dof_chain", "kinematic_off", "kinematic_ring"]
    s = {n: ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name=n)) for n in names}
    for n in ("kinematic_off", "kinematic_ring"):
        assert ex.integer_initial_value(s[n], vr["uav_model"], KINEMATIC)
    assert ex.integer_initial_value(s["kinematic_off"], vr["adaptation"], ADAPT_OFF)
    assert ex.integer_initial_value(s["kinematic_off"], vr["lost_uav"], 3)
    assert ex.integer_initial_value(s["kinematic_ring"], vr["topology"], RING)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    assert ex.simulate_until(int(STOP * NS))
    # uav_model: the kinematic aircraft has no throttle (0 by definition), the 6-DOF Zagi needs
    # a positive trim throttle to hold 12 m/s.
    assert observer.last_real_values(s["kinematic_off"], [vr["uav[1].throttle"]]) == [0.0]
    assert observer.last_real_values(s["six_dof_chain"], [vr["uav[1].throttle"]])[0] > 0.05
    # adaptation = off with the paper's loss: the survivors settle at the analytic post-loss speed
    # V* (1e-9: the transient decays at >= 0.059 1/s, ~1e-13 left at 900 s).
    v_star = post_loss_speed_chain_lose_3(params)
    speeds = observer.last_real_values(s["kinematic_off"], [vr[f"uav[{i}].airspeed"] for i in (1, 2, 4)])
    assert all(abs(v - v_star) < 1e-9 for v in speeds), (speeds, v_star)
    # topology = ring: UAV 4's successor is UAV 1, so its shift_next is the measured phase shift
    # 4 -> 1; in the chain it has no successor and shift_next is 0.
    ring = observer.last_real_values(s["kinematic_ring"], [vr[n] for n in ("uav[4].shift_next", "uav[1].phase", "uav[4].phase")])
    assert abs(ring[0] - successor_shift(ring[1], ring[2])) < 1e-12, ring
    assert observer.last_real_values(s["six_dof_chain"], [vr["uav[4].shift_next"]]) == [0.0]


def test_ecos_formation_orbits_the_crash_site_of_another(fmu_path, params):
    ss = EcosSimulationStructure()
    ss.add_model("a", str(fmu_path))
    ss.add_model("b", str(fmu_path))
    ss.make_real_connection("a::uav[3].north", "b::target_north")
    ss.make_real_connection("a::uav[3].east", "b::target_east")
    sim = EcosSimulation(structure=ss, step_size=STEP)
    sim.set_integer("a::lost_uav", 3)
    sim.set_real("a::loss_time", 0.0)
    # The choices through Ecos: A flies kinematic aircraft without adaptation, B a ring.
    sim.set_integer("a::uav_model", KINEMATIC)
    sim.set_integer("a::adaptation", ADAPT_OFF)
    sim.set_integer("b::uav_model", KINEMATIC)
    sim.set_integer("b::topology", RING)
    sim.init()
    sim.step_until(STOP)
    site = (sim.get_real("a::uav[3].north"), sim.get_real("a::uav[3].east"))
    assert site == (-250.0, 50.0), "UAV 3 froze where it started"
    assert (sim.get_real("b::target_north"), sim.get_real("b::target_east")) == site
    for i in range(1, 5):
        n, e = sim.get_real(f"b::uav[{i}].north"), sim.get_real(f"b::uav[{i}].east")
        d = math.hypot(n - site[0], e - site[1])
        # The kinematic aircraft's steady orbit radius is exactly rho with the curvature
        # feed-forward (aircraft/kinematic.rs test: 1e-6 relative); 1e-3 m is that bound at 100 m.
        assert abs(d - params["rho"]) < 1e-3, f"b.uav[{i}] at {d:.6f} m from the crash site"
        assert abs(sim.get_real(f"b::uav[{i}].radius") - d) < 1e-9
    # adaptation = off in A: losing UAV 3 at t = 0 leaves its survivors at V* (chain, as in the
    # paper); with the default after_loss they would return to V0.
    v_star = post_loss_speed_chain_lose_3(params)
    assert all(abs(sim.get_real(f"a::uav[{i}].airspeed") - v_star) < 1e-9 for i in (1, 2, 4))
    # topology = ring in B: UAV 4's successor is UAV 1 (in A's chain UAV 4 has none).
    shift = sim.get_real("b::uav[4].shift_next")
    assert abs(shift - successor_shift(sim.get_real("b::uav[1].phase"), sim.get_real("b::uav[4].phase"))) < 1e-12
    assert sim.get_real("a::uav[4].shift_next") == 0.0
    sim.terminate()
    sim.free()
