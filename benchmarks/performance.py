"""Where UavFormation stands: ns per UAV and RK4 step against N, next to vectorized NumPy.

One run of this script measures, side by side on the same machine:

- the FMU's doStep loop through fmpy's FMU2Slave (0.1 s communication steps, 10 internal RK4
  steps each) for the kinematic and the 6-DOF aircraft at N = 4, 64, 1024 and 10,000;
- `numpy_formation.py`, the same kinematic equations as whole-array NumPy, the same RK4 steps;
  the ratio NumPy / FMU twice: of the two medians, and as the median of the ratios of rounds
  that run each once, one after the other (`speedup_alternated`: a drift of the machine's
  speed between the FMU's five runs and NumPy's does not enter it);
- the per-call floors: MovingTarget standing still (the same FMI layer with a model that does
  nothing per step) and `floor_fmu.c`, a C library whose doStep only advances its time (fmpy's
  own cost per call), and from it the cost inside fmi2DoStep per UAV-step at every N (the loop's
  time less the floor's per call) with its largest over smallest (the flatness goal), and the
  same from rounds that run every size's kinematic loop once, one after the other (the sizes'
  own rows are minutes apart, and this machine's speed moves between them); and the same
  alternated rounds from the C loop `step_loop.c -r` (a call and a status test per doStep:
  nothing to subtract, and no interpreter between the calls to evict the FMU's data from the
  caches), the direct measurement of the time inside fmi2DoStep;
- the kinematic loop at the largest N with `threads` = 1 and 0 (one per core), and whether both
  end with the same bits;
- a 900 s kinematic 4-UAV run three ways: the bare doStep loop, one point of examples/sweep.py
  (the Dask sweep's task) and fmpy's simulate_fmu;
- with --callgrind, valgrind's instruction counts per UAV-step at every N (the C loop
  `step_loop.c` with STEPS doSteps minus the same with 0: instantiation and initialization
  cancel, and so does the loop's own per-call cost, which is a few instructions: what is left
  is the cost inside fmi2DoStep), which are repeatable where wall times on a shared machine are
  not; N = 64 is the per-UAV figure of the goals (the per-call overhead amortized), and the
  largest over the smallest count across the sizes is the per-UAV cost's flatness;
- with --baseline DIR, the same loops for FMUs of another build (DIR/UavFormation_<N>.fmu), e.g.
  of an older commit, in the same run.

Times are medians of --repeat runs (default 5); the alternated figures are medians of
ALTERNATED_SPLIT (3) times as many rounds of runs as many times shorter. It prints a table and writes
target/bench/performance.png (ns per UAV-step against N) and target/bench/performance.csv.

    .venv/bin/python benchmarks/performance.py [--sizes 4 64 1024 10000] [--repeat 5]
        [--callgrind] [--baseline DIR] [--check]

The FMUs are built with build_fmu into target/bench/ unless they are there already (--rebuild
builds them anew). --check first runs NumPy and the FMU from the same start for 60 s at N = 4
and prints how far apart they end (the NumPy implementation must be the same model).
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import fmpy
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
from choices import choice_codes  # noqa: E402
from numpy_formation import NumpyFormation  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "target" / "bench"
STEP = 0.1  # communication step (s)
INTERNAL = 10  # RK4 steps per doStep (step_size 0.01 s)
# Internal RK4 steps per timed run and size: long enough to time, short enough for N = 10,000.
TARGET_UAV_STEPS = {"kinematic": 4_000_000, "six_dof": 600_000}
NUMPY_UAV_STEPS = 20_000  # NumPy: at least 10 RK4 steps
# The alternated measurements (the sizes' flatness, NumPy against the FMU) take this many times
# --repeat rounds of runs this many times shorter (the same time in all): this machine's speed
# moves within seconds (the quartiles of one size's runs 20-30 % apart within a minute), and
# the median of more, shorter runs lands nearer its typical speed.
ALTERNATED_SPLIT = 3
# doSteps under callgrind at N = 64 per aircraft model (other sizes: as many UAV-steps).
CALLGRIND_STEPS_AT_64 = {"kinematic": 100, "six_dof": 20}


def build(n: int, rebuild: bool) -> Path:
    out = BENCH / f"UavFormation_{n}.fmu"
    if rebuild or not out.is_file():
        subprocess.run(["cargo", "run", "--release", "--quiet", "--bin", "build_fmu", "--", "--model",
                        "uav_formation", "--uavs", str(n), "--out", str(out), "--native"], cwd=ROOT, check=True)
    return out


def floor_fmu() -> Path:
    """The C floor FMU as an unzipped directory (fmpy loads binaries/linux64/Floor.so)."""
    d = BENCH / "floor"
    lib = d / "binaries" / "linux64" / "Floor.so"
    lib.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-o", str(lib), str(ROOT / "benchmarks" / "floor_fmu.c")],
                   check=True)
    return d


class Loop:
    """An instantiated, initialized FMU2Slave and its doStep loop."""

    def __init__(self, unzipdir, guid, identifier, integers=None):
        self.s = FMU2Slave(guid=guid, unzipDirectory=str(unzipdir), modelIdentifier=identifier, instanceName="bench")
        self.s.instantiate()
        for vr, value in (integers or {}).items():
            self.s.setInteger([vr], [value])
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        self.s.exitInitializationMode()
        self.t = 0.0

    def run(self, steps):
        s, t = self.s, self.t
        t0 = time.perf_counter()
        for k in range(steps):
            s.doStep(t + k * STEP, STEP)
        elapsed = time.perf_counter() - t0
        self.t = t + steps * STEP
        return elapsed

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


def fmu_loop(fmu: Path, model: str, threads: int | None = None):
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    codes = choice_codes(fmu)
    settings = {vr["uav_model"]: codes["uav_model"][model]}
    if threads is not None:
        settings[vr["threads"]] = threads
    return Loop(fmpy.extract(str(fmu)), md.guid, md.coSimulation.modelIdentifier, settings)


def sizes_alternated(fmus: dict[int, Path], floor_ns: float, repeat: int):
    """The kinematic doStep loop of every size in alternation (one run of each size per round,
    ALTERNATED_SPLIT x `repeat` rounds, all instances alive), so that the machine's drift over the minutes between
    the sizes' own rows hits every size alike: per size, the median over the rounds of the time
    inside fmi2DoStep per UAV-step (the loop less the C floor's per-call time `floor_ns`)."""
    loops = {}
    for n, fmu in fmus.items():
        steps = max(1, TARGET_UAV_STEPS["kinematic"] // (INTERNAL * n * ALTERNATED_SPLIT))
        loops[n] = (fmu_loop(fmu, "kinematic"), steps)
    for loop, steps in loops.values():
        loop.run(max(1, steps // 3))  # warm up
    inside = {n: [] for n in loops}
    for _ in range(ALTERNATED_SPLIT * repeat):
        for n, (loop, steps) in loops.items():
            per_call = loop.run(steps) / steps * 1e9
            inside[n].append((per_call - floor_ns) / (INTERNAL * n))
    for loop, _ in loops.values():
        loop.close()
    return {n: statistics.median(v) for n, v in inside.items()}


def threads_speedup(fmu: Path, repeat: int):
    """Kinematic doStep loop of `fmu` with threads = 1 and threads = 0 (one per core), measured in
    alternation (one run of each per round, `repeat` rounds, both instances alive), so that this
    machine's slow drifts hit both alike: the ns per UAV-step of each (medians), the median of
    the rounds' ratios, and whether both runs end with the same bits."""
    md = read_model_description(str(fmu))
    n = sum(1 for v in md.modelVariables if v.name.endswith(".north0"))
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    steps = max(1, TARGET_UAV_STEPS["kinematic"] // (INTERNAL * n))
    loops = {threads: fmu_loop(fmu, "kinematic", threads) for threads in (1, 0)}
    for loop in loops.values():
        loop.run(max(1, steps // 10))  # warm up (caches, first-step allocations, the pool)
    runs = {1: [], 0: []}
    for _ in range(repeat):
        for threads, loop in loops.items():
            runs[threads].append(loop.run(steps) / (steps * INTERNAL * n) * 1e9)
    finals = {threads: loop.s.getReal(outputs) for threads, loop in loops.items()}
    for loop in loops.values():
        loop.close()
    same = all(a == b or (a != a and b != b) for a, b in zip(finals[1], finals[0]))
    ratio = statistics.median(a / b for a, b in zip(runs[1], runs[0]))
    return statistics.median(runs[1]), statistics.median(runs[0]), ratio, same


def median_ns_per_uav_step(loop, n, steps, repeat):
    loop.run(max(1, steps // 10))  # warm up (caches, first-step allocations)
    runs = [loop.run(steps) / (steps * INTERNAL * n) * 1e9 for _ in range(repeat)]
    return statistics.median(runs), runs


def numpy_ns_per_uav_step(fmu, n, rk4_steps, repeat):
    f = NumpyFormation(str(fmu))
    f.advance(max(1, rk4_steps // 10))
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f.advance(rk4_steps)
        runs.append((time.perf_counter() - t0) / (rk4_steps * n) * 1e9)
    return statistics.median(runs), runs


def numpy_against_fmu(fmu, n, repeat):
    """The kinematic FMU's doStep loop and NumPy at N = n, one timed run of each per round,
    ALTERNATED_SPLIT x `repeat` rounds (after a warm-up of each), so that a drift of this machine's speed hits both
    alike: the median of the rounds' ratios NumPy / FMU (ns per UAV-step)."""
    loop = fmu_loop(fmu, "kinematic")
    steps = max(1, TARGET_UAV_STEPS["kinematic"] // (INTERNAL * n * ALTERNATED_SPLIT))
    rk4_steps = max(10, NUMPY_UAV_STEPS // (n * ALTERNATED_SPLIT))
    f = NumpyFormation(str(fmu))
    loop.run(max(1, steps // 3))
    f.advance(max(1, rk4_steps // 3))
    ratios = []
    for _ in range(ALTERNATED_SPLIT * repeat):
        fmu_ns = loop.run(steps) / (steps * INTERNAL * n) * 1e9
        t0 = time.perf_counter()
        f.advance(rk4_steps)
        ratios.append((time.perf_counter() - t0) / (rk4_steps * n) * 1e9 / fmu_ns)
    loop.close()
    return statistics.median(ratios)


def per_call_ns(loop, steps, repeat):
    loop.run(steps // 10)
    return statistics.median(loop.run(steps) / steps * 1e9 for _ in range(repeat))


def check_numpy(fmu4: Path):
    """NumPy and the FMU from the same start, 60 s at N = 4: the largest differences."""
    f = NumpyFormation(str(fmu4))
    f.advance(int(round(60.0 / f.h)))
    md = read_model_description(str(fmu4))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    loop = fmu_loop(fmu4, "kinematic")
    loop.run(600)
    names = ["north", "east", "altitude", "airspeed"]
    worst = {}
    for k, q in enumerate(names):
        got = loop.s.getReal([vr[f"uav[{i}].{q}"] for i in range(1, f.n + 1)])
        worst[q] = max(abs(a - b) for a, b in zip(got, f.x[k]))
    loop.close()
    print("NumPy vs FMU after 60 s, N = 4: " + ", ".join(f"max |d {q}| {d:.2e}" for q, d in worst.items()))
    return worst


def step_loop_c() -> Path:
    """benchmarks/step_loop.c, compiled."""
    loop_c = BENCH / "step_loop"
    subprocess.run(["cc", "-O2", "-o", str(loop_c), str(ROOT / "benchmarks" / "step_loop.c"), "-ldl"], check=True)
    return loop_c


def c_loop_args(fmu: Path, model: str):
    """The FMU's library extracted for the C loop: (library, GUID, N, its VR=VALUE setting)."""
    d = BENCH / f"cg-{fmu.stem}"
    d.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(fmu) as z:
        z.extractall(d)
    md = read_model_description(str(fmu))
    n = sum(1 for v in md.modelVariables if v.name.endswith(".north0"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    setting = f"{vr['uav_model']}={choice_codes(fmu)['uav_model'][model]}"
    lib = d / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
    return lib, md.guid, n, setting


def sizes_alternated_c(fmus: dict[int, Path], repeat: int):
    """The kinematic doStep loop of every size from the C loop (`step_loop.c -r`: a call and a
    status test per doStep, no importer to subtract), the sizes side by side in one process,
    alternated round by round (ALTERNATED_SPLIT x `repeat` rounds): per size, the median over
    the rounds of the time inside fmi2DoStep per UAV-step."""
    cmd = [str(step_loop_c()), "-r", str(ALTERNATED_SPLIT * repeat), str(STEP)]
    sizes = []
    for k, fmu in enumerate(fmus.values()):
        lib, guid, n, setting = c_loop_args(fmu, "kinematic")
        steps = max(1, TARGET_UAV_STEPS["kinematic"] // (INTERNAL * n * ALTERNATED_SPLIT))
        cmd += (["--"] if k else []) + [str(lib), guid, str(steps), setting]
        sizes.append(n)
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.split("\n")
    rounds = [[float(v) for v in line.split()] for line in out if line.strip()]
    return {n: statistics.median(r[k] for r in rounds) / (INTERNAL * n) for k, n in enumerate(sizes)}


def callgrind(fmu: Path, model: str, steps: int) -> float:
    """Instructions per UAV-step: callgrind's total of `steps` doSteps minus that of 0."""
    loop_c = step_loop_c()
    lib, guid, n, setting = c_loop_args(fmu, model)
    d = lib.parent.parent.parent
    totals = []
    for s in (steps, 0):
        out = d / f"callgrind.{model}.{s}.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(loop_c), str(lib),
                        guid, str(s), str(STEP), setting], check=True, capture_output=True,
                       env={**os.environ, "LC_ALL": "C"})
        totals.append(next(int(line.split()[1]) for line in out.read_text().splitlines()
                           if line.startswith("summary:") or line.startswith("totals:")))
    return (totals[0] - totals[1]) / (steps * INTERNAL * n)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="*", default=[4, 64, 1024, 10000])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--rebuild", action="store_true")
    ap.add_argument("--callgrind", action="store_true")
    ap.add_argument("--baseline", type=Path)
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    BENCH.mkdir(parents=True, exist_ok=True)
    fmus = {n: build(n, args.rebuild) for n in args.sizes}
    if args.check:
        check_numpy(fmus.get(4) or build(4, args.rebuild))
    rows = []
    for n in args.sizes:
        row = {"N": n}
        for model in ("kinematic", "six_dof"):
            steps = max(1, TARGET_UAV_STEPS[model] // (INTERNAL * n))
            loop = fmu_loop(fmus[n], model)
            row[f"fmu_{model}"], _ = median_ns_per_uav_step(loop, n, steps, args.repeat)
            loop.close()
            if args.baseline:
                loop = fmu_loop(args.baseline / f"UavFormation_{n}.fmu", model)
                row[f"baseline_{model}"], _ = median_ns_per_uav_step(loop, n, steps, args.repeat)
                loop.close()
        row["numpy_kinematic"], _ = numpy_ns_per_uav_step(fmus[n], n, max(10, NUMPY_UAV_STEPS // n), args.repeat)
        row["speedup_vs_numpy"] = row["numpy_kinematic"] / row["fmu_kinematic"]
        row["speedup_alternated"] = numpy_against_fmu(fmus[n], n, args.repeat)
        rows.append(row)
        print(f"N = {n}: " + ", ".join(f"{k} {v:.1f}" for k, v in row.items() if k != "N"), flush=True)
    mt = ROOT / "target" / "fmu" / "MovingTarget.fmu"
    md = read_model_description(str(mt))
    layer = Loop(fmpy.extract(str(mt)), md.guid, "MovingTarget")
    layer_ns = per_call_ns(layer, 50_000, args.repeat)
    layer.close()
    floor = Loop(floor_fmu(), "{floor}", "Floor")
    floor_ns = per_call_ns(floor, 50_000, args.repeat)
    floor.close()
    sweep_times = sweep_overhead(ROOT / "target" / "fmu" / "UavFormation.fmu", args.repeat)
    threads = threads_speedup(fmus[max(args.sizes)], args.repeat)
    instructions = {}
    per_size = {}  # (model, N): instructions per UAV-step
    if args.callgrind:
        fmu64 = fmus.get(64) or build(64, args.rebuild)
        for model, steps in CALLGRIND_STEPS_AT_64.items():
            instructions[model] = callgrind(fmu64, model, steps)
            if args.baseline:
                instructions[f"baseline_{model}"] = callgrind(args.baseline / "UavFormation_64.fmu", model, steps)
            for n in args.sizes:
                # The same UAV-steps as at N = 64 (at least one doStep).
                per_size[model, n] = instructions[model] if n == 64 else callgrind(
                    fmus[n], model, max(1, steps * 64 // n))
    print()
    print(f"machine: {os.uname().machine}, {os.cpu_count()} cores, {platform_cpu()}")
    print("ns per UAV and internal RK4 step (median of %d), fmpy FMU2Slave doStep loop:" % args.repeat)
    keys = [k for k in rows[0] if k != "N"]
    print(f"{'N':>6} " + " ".join(f"{k:>18}" for k in keys))
    for row in rows:
        print(f"{row['N']:>6} " + " ".join(f"{row[k]:>18.1f}" for k in keys))
    print(f"per doStep call: MovingTarget (standing; the FMI layer) {layer_ns:.0f} ns, C floor FMU {floor_ns:.0f} ns")
    # Inside fmi2DoStep: the loop's time less fmpy's own cost per call (the C floor's), spread
    # over the call's UAV-steps.
    for model in ("kinematic", "six_dof"):
        inside = [row[f"fmu_{model}"] - floor_ns / (INTERNAL * row["N"]) for row in rows]
        print(f"{model}, inside fmi2DoStep (the loop less the C floor's call) per UAV-step at N = "
              + " / ".join(str(row["N"]) for row in rows) + ": " + " / ".join(f"{v:.1f}" for v in inside)
              + f" ns (largest / smallest {max(inside) / min(inside):.2f}x)")
    alternated = sizes_alternated(fmus, floor_ns, args.repeat)
    print("kinematic, inside fmi2DoStep per UAV-step, the sizes alternated round by round, at N = "
          + " / ".join(str(n) for n in alternated) + ": " + " / ".join(f"{v:.1f}" for v in alternated.values())
          + f" ns (largest / smallest {max(alternated.values()) / min(alternated.values()):.2f}x)")
    in_c = sizes_alternated_c(fmus, args.repeat)
    print("kinematic, inside fmi2DoStep per UAV-step from the C loop (step_loop.c, no importer), the sizes "
          "alternated round by round, at N = " + " / ".join(str(n) for n in in_c) + ": "
          + " / ".join(f"{v:.1f}" for v in in_c.values())
          + f" ns (largest / smallest {max(in_c.values()) / min(in_c.values()):.2f}x)")
    one, all_cores, ratio, same = threads
    print(f"N = {max(args.sizes)}, kinematic: threads = 1 {one:.1f} ns, threads = 0 ({os.cpu_count()} cores) "
          f"{all_cores:.1f} ns per UAV-step (medians): {one / all_cores:.2f}x, median of the rounds' ratios "
          f"{ratio:.2f}x; final outputs "
          f"{'bit-identical' if same else 'DIFFER'}")
    bare, point, full = sweep_times
    print(f"a 900 s kinematic 4-UAV run: bare doStep loop {bare:.3f} s, sweep point {point:.3f} s "
          f"({point / bare:.2f}x), fmpy simulate_fmu {full:.3f} s ({full / bare:.2f}x)")
    for k, v in instructions.items():
        print(f"callgrind, N = 64, {k}: {v:.0f} instructions per UAV-step")
    for model in CALLGRIND_STEPS_AT_64:
        counts = [per_size[model, n] for n in args.sizes if (model, n) in per_size]
        if counts:
            print(f"callgrind, {model}, inside fmi2DoStep per UAV-step at N = "
                  + " / ".join(str(n) for n in args.sizes) + ": " + " / ".join(f"{c:.0f}" for c in counts)
                  + f" (largest / smallest {max(counts) / min(counts):.2f}x)")
    with open(BENCH / "performance.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["N", *keys])
        w.writeheader()
        w.writerows(rows)
    plot(rows, layer_ns, floor_ns)


def sweep_overhead(fmu: Path, repeat: int):
    """Medians of a 900 s kinematic run of the 4-UAV FMU: the bare doStep loop, one point of
    examples/sweep.py (the same run, final values only) and fmpy's simulate_fmu (every step
    recorded)."""
    import sweep
    from fmpy import simulate_fmu

    kinematic = choice_codes(fmu)["uav_model"]["kinematic"]
    fmu_bytes = fmu.read_bytes()
    unzipdir = sweep._unpacked_fmu(fmu_bytes)

    def bare():
        loop = fmu_loop(fmu, "kinematic")
        elapsed = loop.run(9000)
        loop.close()
        return elapsed

    def timed(f):
        t0 = time.perf_counter()
        f()
        return time.perf_counter() - t0

    def point():
        return sweep.simulate_point(fmu_bytes, {"uav_model": kinematic}, 900.0, 0.1)

    def full():
        return simulate_fmu(unzipdir, stop_time=900.0, output_interval=0.1, start_values={"uav_model": kinematic})

    return (statistics.median(bare() for _ in range(repeat)), statistics.median(timed(point) for _ in range(repeat)),
            statistics.median(timed(full) for _ in range(repeat)))


def platform_cpu():
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def plot(rows, layer_ns, floor_ns):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ns = [r["N"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for key, label, style in [("fmu_kinematic", "FMU, kinematic", "o-"), ("fmu_six_dof", "FMU, 6-DOF", "s-"),
                              ("numpy_kinematic", "NumPy, kinematic", "^--"),
                              ("baseline_kinematic", "baseline FMU, kinematic", "o:"),
                              ("baseline_six_dof", "baseline FMU, 6-DOF", "s:")]:
        if key in rows[0]:
            ax.loglog(ns, [r[key] for r in rows], style, label=label)
    ax.loglog(ns, [layer_ns / (INTERNAL * n) for n in ns], "k-.", lw=0.8, label="FMI layer per call / (10 N)")
    ax.loglog(ns, [floor_ns / (INTERNAL * n) for n in ns], "k:", lw=0.8, label="fmpy + C floor per call / (10 N)")
    ax.set_xlabel("UAVs N")
    ax.set_ylabel("ns per UAV and RK4 step")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(BENCH / "performance.png", dpi=120)
    print(f"wrote {BENCH / 'performance.png'} and {BENCH / 'performance.csv'}")


if __name__ == "__main__":
    main()
