//! Dryden gusts in the formation (six_dof only): determinism, the gusts-off run unchanged, and
//! the closed loop in light gusts. The filter statistics are tested in
//! `aircraft/six_dof/gusts.rs`.

use super::aircraft::six_dof::gusts::Dryden;
use super::environment::Environment;
use super::params::{AdaptationMode, FormationParams, GustIntensity, UavModelKind};
use super::simulation::Simulation;

fn params(gusts: GustIntensity, seed: i32, lost_uav: i32) -> FormationParams {
    FormationParams {
        adaptation: AdaptationMode::Off,
        lost_uav,
        uav_model: UavModelKind::SixDof,
        gusts,
        gust_seed: seed,
        ..FormationParams::defaults(4)
    }
}

fn start(p: FormationParams) -> Simulation {
    Simulation::new(p, Environment::default(), 0.0).expect("simulation")
}

/// Advances in 1 s communication steps from the current time to `t_end`, calling `each` after
/// every step.
fn run_to(sim: &mut Simulation, t_end: f64, mut each: impl FnMut(&Simulation)) {
    while sim.time() < t_end {
        let t = (sim.time() + 1.0).min(t_end);
        sim.advance(t, Environment::default());
        each(sim);
    }
}

fn run(p: FormationParams, t_end: f64) -> Simulation {
    let mut sim = start(p);
    run_to(&mut sim, t_end, |_| {});
    sim
}

/// Every UAV's (north, east, altitude, airspeed, roll) as bit patterns.
fn fingerprint(sim: &Simulation) -> Vec<u64> {
    sim.outputs()
        .uavs
        .iter()
        .flat_map(|u| {
            [
                u.aircraft.motion.north,
                u.aircraft.motion.east,
                u.aircraft.motion.altitude,
                u.aircraft.motion.airspeed,
                u.aircraft.roll,
            ]
        })
        .map(f64::to_bits)
        .collect()
}

/// With gusts off (the default) nothing changes: these bit patterns were printed by the same
/// run (4 UAVs, adaptation off, UAV 3 lost at 30 s, 60 s in 1 s steps) on main at 22cbaa4, before
/// the gusts existed. If main's physics changes on purpose, re-print them there.
#[test]
fn gusts_off_is_bit_identical_to_the_run_without_gusts() {
    #[rustfmt::skip]
    let expected: [(UavModelKind, [u64; 20]); 2] = [
        (UavModelKind::SixDof, [
            0xc03efc1a2803419a, 0x4057c46f963cd8ca, 0x4058fffc6e62a13d, 0x40244f651d9a3c2e, 0x3fbb671844f1de5f,
            0xc05163b586bc3dc8, 0x4051fa729a8c25f5, 0x405901eef38f36bc, 0x40274066a2e3b19f, 0x3fc20692fac6e6e0,
            0x404b53c9ce140739, 0xc05507749ab5e947, 0x40590297bbb2a327, 0x4027dd772db859d6, 0x3fc2bcabed5705fb,
            0xc057ad6ce97cb15c, 0x404009ab36aaf2bf, 0x4058fff66a5396b6, 0x402b790111214111, 0x3fc89a94ebea7ed5,
        ]),
        (UavModelKind::Kinematic, [
            0xc03c96ddad9c9045, 0x4057f4df9ee42f89, 0x4059000000000000, 0x402450734d821119, 0x3fbad5357bf2c7c1,
            0xc051b8c9625befdc, 0x4051a226deef8840, 0x4059000000000000, 0x4027986f0bfc5aad, 0x3fc20bebcc8ddb1f,
            0x404b50a62cd01606, 0xc054f07797cfe94a, 0x4059000000000000, 0x4028224f15404f45, 0x3fc2de394b8d1239,
            0xc0585494d2dd97dd, 0x4036fd44ddf8f9e4, 0x4059000000000000, 0x402ba4bd654b62ff, 0x3fc8a07e97e0d656,
        ]),
    ];
    for (model, bits) in expected {
        let p = FormationParams { loss_time: 30.0, uav_model: model, ..params(GustIntensity::Off, 1, 3) };
        assert_eq!(p.gusts, FormationParams::defaults(4).gusts, "off is the default");
        assert_eq!(fingerprint(&run(p, 60.0)), bits, "{model:?}");
    }
}

/// Gusts off: the seed is irrelevant (no sample is drawn) and the gust filters stay exactly zero.
/// The kinematic model ignores gusts altogether (they apply to six_dof only).
#[test]
fn gusts_off_ignores_the_seed_and_kinematic_ignores_gusts() {
    let a = run(params(GustIntensity::Off, 1, 3), 40.0);
    let b = run(params(GustIntensity::Off, 99, 3), 40.0);
    assert_eq!(a.outputs(), b.outputs());
    let Simulation::SixDof(f) = &a else { panic!("six_dof") };
    assert!(f.state().aircraft.iter().all(|x| x.gusts == Default::default()));
    let kin = |g| FormationParams { uav_model: UavModelKind::Kinematic, ..params(g, 5, 3) };
    assert_eq!(run(kin(GustIntensity::Off), 40.0).outputs(), run(kin(GustIntensity::Moderate), 40.0).outputs());
}

/// Same seed and parameters: bit-identical runs. A clone taken mid-run (what an FMU snapshot
/// is) and a postcard round trip (fmi2SerializeFMUstate) both continue bit-identically, the
/// generator's position included. A different seed gives a different run.
#[test]
fn gusts_are_deterministic_under_clone_and_serialization() {
    let p = params(GustIntensity::Light, 1, 3);
    let mut a = run(p.clone(), 150.0);
    let b = run(p.clone(), 150.0);
    assert_eq!(a, b, "same seed, same run");
    let mut clone = a.clone();
    let mut restored: Simulation = postcard::from_bytes(&postcard::to_allocvec(&a).expect("serialise")).expect("back");
    assert_eq!(a, restored);
    // Continue across the loss at 300 s, with a communication step that does not divide the RK4
    // step evenly, identically in all three.
    for t in [200.0, 300.05, 360.0] {
        a.advance(t, Environment::default());
        clone.advance(t, Environment::default());
        restored.advance(t, Environment::default());
    }
    assert_eq!(a, clone, "clone continued");
    assert_eq!(a, restored, "serialised and restored, continued");
    let Simulation::SixDof(f) = &a else { panic!("six_dof") };
    assert!(f.state().aircraft.iter().all(|x| x.gusts != Default::default()), "the filters are driven");

    let other = run(params(GustIntensity::Light, 2, 3), 150.0);
    let (fa, fo) = (fingerprint(&b), fingerprint(&other));
    assert!(fa.iter().zip(&fo).all(|(x, y)| x != y), "a different seed changes every output");
}

/// Mean and standard deviation of `x`.
fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (m, (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n).sqrt())
}

/// A single 6-DOF UAV orbiting in light gusts for 3600 s still holds V0 = 12 m/s and
/// h_c = 100 m in the mean (after 100 s for the filters to reach their stationary spread).
///
/// Tolerance. A mean over T of a stationary process with standard deviation s and
/// int rho dtau = tau_c has the standard error s sqrt(tau_c / T). We bound each error by the gust
/// that drives it, taken without the loop that opposes it: the airspeed error by the longitudinal
/// gust (s = sigma_u = 1.06 m/s, tau_c = 2 / a_u = 33 s), the altitude error by the vertical
/// gust's displacement over its correlation time (s = sigma_w / a_w = 2.9 m, tau_c = 2 / a_w =
/// 8.3 s). Four standard errors at T = 3500 s: 0.41 m/s and 0.57 m.
///
/// Measured (seeds 1-4): mean airspeed error -0.157, -0.164, -0.164, -0.156 m/s, mean altitude
/// error -0.09, -0.12, -0.08, -0.11 m. These are systematic, not noise: the underpowered Zagi
/// trims at throttle 0.93 (docs/six_dof.md), so in gusts the throttle sits at 1 about 22 % of the
/// time; while it is saturated the anti-windup stops the airspeed integrator, which therefore no
/// longer forces the mean error to zero. The bound covers this bias 2.6 times over.
#[test]
fn single_uav_in_light_gusts_holds_airspeed_and_altitude_in_the_mean() {
    let p = FormationParams {
        lost_uav: 0,
        uav_model: UavModelKind::SixDof,
        gusts: GustIntensity::Light,
        ..FormationParams::defaults(1)
    };
    let (v0, h_c) = (p.v0, p.altitude_cmd);
    let d = Dryden::of(GustIntensity::Light, v0).expect("on");
    let a = d.rates();
    let t_end = 3600.0;
    let t_skip = 100.0;
    let mut sim = start(p);
    let (mut va, mut h, mut saturated) = (Vec::new(), Vec::new(), 0);
    run_to(&mut sim, t_end, |s| {
        if s.time() > t_skip {
            let a = s.outputs().uavs[0].aircraft;
            va.push(a.motion.airspeed);
            h.push(a.motion.altitude);
            saturated += usize::from(a.throttle >= 1.0);
        }
    });
    let (mv, sv) = mean_std(&va);
    let (mh, sh) = mean_std(&h);
    let t = t_end - t_skip;
    let tol_v = 4.0 * d.sigma.x * (2.0 / (a.x * t)).sqrt();
    let tol_h = 4.0 * d.sigma.z / a.z * (2.0 / (a.z * t)).sqrt();
    eprintln!(
        "single UAV, light gusts: V mean {mv:.4} (err {:+.4}, tol {tol_v:.3}) std {sv:.3} m/s; \
         h mean {mh:.4} (err {:+.4}, tol {tol_h:.3}) std {sh:.3} m; throttle saturated {:.1} % of samples",
        mv - v0,
        mh - h_c,
        100.0 * saturated as f64 / va.len() as f64
    );
    assert!((mv - v0).abs() < tol_v, "mean airspeed {mv}");
    assert!((mh - h_c).abs() < tol_h, "mean altitude {mh}");
    assert!(sv > 0.01 && sh > 0.01, "the gusts do disturb the aircraft");
}

/// The paper's scenario in light gusts: 4 UAVs, UAV 3 lost at 300 s, no adaptation. The
/// survivors' mean airspeed over the last 200 s of 900 s sits at the analytic post-loss speed
/// V* = 11.5432088567 m/s within the tolerance below.
///
/// Tolerance: as for the single UAV, a 200 s mean of an airspeed that follows the longitudinal
/// gust at most has the standard error sigma_u sqrt(2 / (a_u T)) = 0.43 m/s for one UAV, and the
/// three survivors' gusts are independent, so their mean has 1/sqrt(3) of it: 0.25 m/s; 4 of
/// them, 1.0 m/s, is the bound for the survivors' mean, and each survivor must be within 4 of its
/// own (1.7 m/s). This is a bound, not an estimate: the printout shows the loops keep the error
/// far below it.
#[test]
fn formation_in_light_gusts_settles_at_the_post_loss_speed() {
    let p = params(GustIntensity::Light, 1, 3);
    let v_star = 11.5432088567;
    let d = Dryden::of(GustIntensity::Light, p.v0).expect("on");
    let t_avg = 200.0;
    let (t_end, window) = (900.0, 900.0 - t_avg);
    let mut sim = start(p);
    let mut samples: Vec<Vec<f64>> = Vec::new();
    run_to(&mut sim, t_end, |s| {
        if s.time() > window {
            samples.push(s.outputs().uavs.iter().filter(|u| u.alive).map(|u| u.aircraft.motion.airspeed).collect());
        }
    });
    let n_alive = samples[0].len();
    assert_eq!(n_alive, 3);
    let per_uav: Vec<(f64, f64)> =
        (0..n_alive).map(|i| mean_std(&samples.iter().map(|s| s[i]).collect::<Vec<_>>())).collect();
    let overall = per_uav.iter().map(|(m, _)| m).sum::<f64>() / n_alive as f64;
    let se_one = d.sigma.x * (2.0 / (d.rates().x * t_avg)).sqrt();
    let tol_mean = 4.0 * se_one / (n_alive as f64).sqrt();
    eprintln!(
        "formation, light gusts, loss of UAV 3: survivors (mean, std) over the last {t_avg} s {per_uav:.4?}; \
         mean {overall:.4} vs V* {v_star} (err {:+.4}, tol {tol_mean:.3}; each tol {:.3})",
        overall - v_star,
        4.0 * se_one
    );
    assert!((overall - v_star).abs() < tol_mean, "survivors' mean airspeed {overall}");
    assert!(per_uav.iter().all(|(m, _)| (m - v_star).abs() < 4.0 * se_one), "{per_uav:?}");
}
