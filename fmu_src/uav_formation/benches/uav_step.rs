//! UAV-steps per aircraft model and size through the model's own API (no FMI layer): each
//! iteration advances the formation by one communication step of 0.1 s, ten internal RK4 steps
//! and one update of the outputs, as the FMU's doStep does; criterion's throughput in elements
//! per second is UAV-RK4-steps per second (docs/performance.md).
//!
//!     cargo bench -p uav_formation --bench uav_step

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use uav_formation::model::environment::Environment;
use uav_formation::model::params::{FormationParams, UavModelKind};
use uav_formation::model::simulation::Simulation;

fn uav_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("uav_step");
    for (name, model) in [("kinematic", UavModelKind::Kinematic), ("six_dof", UavModelKind::SixDof)] {
        for n in [4usize, 64, 1024] {
            let params = FormationParams { uav_model: model, ..FormationParams::defaults(n) };
            const RK4_STEPS: u64 = 10;
            let step = RK4_STEPS as f64 * params.step_size;
            let env = Environment::default();
            let Ok(mut sim) = Simulation::new(params, env, 0.0) else {
                panic!("the default {name} formation of {n} UAVs cannot be built");
            };
            sim.advance(1.0, env); // past the first steps (buffers sized, transients under way)
            group.throughput(Throughput::Elements(RK4_STEPS * n as u64));
            group.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter(|| {
                    let end = sim.time() + step;
                    black_box(sim.advance(end, env))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, uav_step);
criterion_main!(benches);
