"""FMU state: get/set, serialize/deserialize, reset, several instances (FMU2Slave directly).

Every comparison here is exact (==): a restored state must reproduce the same floating-point
operations, so any difference at all means part of the state was not saved or restored.
"""

import threading

from conftest import ADAPT_AFTER_LOSS, ADAPT_ALWAYS, ADAPT_OFF

H = 0.1  # communication step of the DefaultExperiment


def run(inst, n, h=H):
    """Step n times and record every output after each step."""
    out = []
    for _ in range(n):
        inst.step(h)
        out.append(inst.outputs())
    return out


def first_difference(a, b):
    for k, (x, y) in enumerate(zip(a, b)):
        if x != y:
            diff = [j for j, (u, v) in enumerate(zip(x, y)) if u != v]
            return f"step {k}: outputs {diff[:10]} differ"
    return None


def test_get_set_state_reproduces_the_continuation(make_instance):
    inst = make_instance().setup({"adaptation": ADAPT_AFTER_LOSS})
    inst.step(H, 2900)  # t = 290 s: the continuation crosses the parameter-driven loss at 300 s
    t_saved = inst.time
    at_save = inst.outputs()
    state = inst.slave.getFMUstate()
    first = run(inst, 200)
    inst.slave.setFMUstate(state)
    inst.time = t_saved
    assert inst.outputs() == at_save, "outputs right after fmi2SetFMUstate differ from the saved ones"
    second = run(inst, 200)
    assert first == second, first_difference(first, second)
    assert inst.get("alive_count") == 3
    inst.slave.freeFMUstate(state)


def test_state_carries_the_latched_failure_input(make_instance):
    inst = make_instance().setup({"adaptation": ADAPT_OFF, "lost_uav": 0})
    inst.step(H, 1000)
    inst.set("uav[2].failed", True)
    inst.step(H, 10)
    inst.set("uav[2].failed", False)  # latched: stays lost
    t_saved = inst.time
    state = inst.slave.getFMUstate()
    first = run(inst, 300)
    inst.slave.setFMUstate(state)
    inst.time = t_saved
    second = run(inst, 300)
    assert first == second, first_difference(first, second)
    assert not inst.get("uav[2].alive")
    assert inst.get("alive_count") == 3


def test_serialized_state_continues_in_a_second_instance(make_instance):
    a = make_instance().setup({"adaptation": ADAPT_AFTER_LOSS})
    a.step(H, 2900)
    t_saved = a.time
    state = a.slave.getFMUstate()
    blob = a.slave.serializeFMUstate(state)
    assert isinstance(blob, bytes) and len(blob) > 0

    b = make_instance().setup({"adaptation": ADAPT_AFTER_LOSS})
    b_state = b.slave.deSerializeFMUstate(blob)
    b.slave.setFMUstate(b_state)
    b.time = a.time
    assert b.outputs() == a.outputs()
    out_a = run(a, 200)
    out_b = run(b, 200)
    assert out_a == out_b, first_difference(out_a, out_b)
    # The deserialized state also restores the first instance.
    a.slave.setFMUstate(a.slave.deSerializeFMUstate(blob))
    a.time = t_saved
    again = run(a, 200)
    assert again == out_b, first_difference(again, out_b)


def test_serialized_state_carries_the_parameters(make_instance):
    """The FMU state is the whole instance state: a second instance set up with other parameter
    values continues exactly like the first after fmi2SetFMUstate."""
    a = make_instance().setup({"adaptation": ADAPT_AFTER_LOSS})
    a.step(H, 2900)
    blob = a.slave.serializeFMUstate(a.slave.getFMUstate())
    b = make_instance().setup({"adaptation": ADAPT_OFF, "tau_p": 0.5, "lost_uav": 0})
    b.slave.setFMUstate(b.slave.deSerializeFMUstate(blob))
    b.time = a.time
    assert b.get("adaptation") == ADAPT_AFTER_LOSS
    assert b.get("tau_p") == a.get("tau_p")
    assert b.get("lost_uav") == 3
    out_a, out_b = run(a, 200), run(b, 200)
    assert out_a == out_b, first_difference(out_a, out_b)


def test_reset_returns_to_defaults(make_instance):
    """Parameters that change the run from its first step (V0, k_theta, adaptation always with a
    fast tau_p) are all back at their start values after fmi2Reset: the run after the reset equals
    a fresh instance's, while the run before it differs from it."""
    changed = {"V0": 13.0, "k_theta": 3.0, "adaptation": ADAPT_ALWAYS, "tau_p": 0.5}
    fresh = make_instance().setup()
    reference = run(fresh, 100)
    inst = make_instance().setup(changed)
    before = run(inst, 100)
    assert before != reference, "the changed parameters act within the window"
    inst.slave.reset()
    inst.setup()
    for name in changed:
        assert inst.get(name) == fresh.get(name), name
    again = run(inst, 100)
    assert again == reference, first_difference(again, reference)


def test_instances_are_independent_across_threads(make_instance):
    reference = run(make_instance().setup({"adaptation": ADAPT_AFTER_LOSS}), 3100)
    instances = [make_instance().setup({"adaptation": ADAPT_AFTER_LOSS}) for _ in range(3)]
    results = [None] * len(instances)
    errors = []

    def worker(k):
        try:
            results[k] = run(instances[k], 3100)
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(len(instances))]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert not errors, errors
    for k, res in enumerate(results):
        assert res == reference, f"thread {k}: {first_difference(res, reference)}"
