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
///
/// Both runs were reordered since (issue 11, docs/performance.md): the kinematic model's heading
/// error as the angle between two vectors and the field's direction by a rotation, and for both
/// the orbit angle and the kinematic heading's sine/cosine from `vector_math`'s lane functions
/// instead of libm. The same equations with other roundings, so the runs are held to the
/// reordering's bound, 1e-12 relative, not to the bits.
///
/// The 6-DOF's numbers were printed again in the second session of issue 11, when its
/// directional augmentation's design stopped wandering on finite-difference noise
/// (augmentation.rs: k_r is -0.750 instead of -0.762, a change of the physics on purpose, and
/// there is no gust-free build of that design to print them from): from then on they pin the
/// gusts-off run against any drift. The kinematic numbers are still those of 22cbaa4.
#[test]
fn gusts_off_is_bit_identical_to_the_run_without_gusts() {
    #[rustfmt::skip]
    let expected: [(UavModelKind, [u64; 20]); 2] = [
        (UavModelKind::SixDof, [
            0xc03efe4e8223c01d, 0x4057c428e1227091, 0x4058fff9f5ee044a, 0x40244f5965b6e9e9, 0x3fbb66ac7389005f,
            0xc05163a63483a329, 0x4051fa5e35f89369, 0x405901ee377fb0dd, 0x40274057c145c402, 0x3fc203ddd07d9db0,
            0x404b52ef5af6dbe6, 0xc05506fe6c1e9187, 0x40590289a8ef2c7b, 0x4027dd1e0ccafc2f, 0x3fc2b4433ee2e0a3,
            0xc057ad3c73b051bf, 0x40400b387c328af0, 0x4058fff785667432, 0x402b78f7b0ab5eaa, 0x3fc89bd56b828137,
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
        let run = fingerprint(&run(p, 60.0));
        for (k, (&now, &then)) in run.iter().zip(&bits).enumerate() {
            let (now, then) = (f64::from_bits(now), f64::from_bits(then));
            assert!((now - then).abs() <= 1e-12 * then.abs().max(1.0), "{model:?} value {k}: {now} vs {then}");
        }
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

/// Mean and standard error of the time average of `x` (one sample per second) by batch means:
/// `batches` consecutive batches, each much longer than the correlation time of `x`, are
/// nearly independent, so the spread of their means measures the variance of the average.
fn batch_mean_and_error(x: &[f64], batches: usize) -> (f64, f64) {
    let len = x.len() / batches;
    let means: Vec<f64> = (0..batches).map(|b| x[b * len..(b + 1) * len].iter().sum::<f64>() / len as f64).collect();
    let (m, s) = mean_std(&means);
    // mean_std divides by the count; the unbiased batch variance divides by (batches - 1).
    (m, s * (batches as f64 / (batches as f64 - 1.0)).sqrt() / (batches as f64).sqrt())
}

/// The paper's scenario in light gusts: 4 UAVs, UAV 3 lost at 300 s, no adaptation. The
/// survivors settle at the post-loss equilibrium, not at V0, despite the gusts.
///
/// 1. Exactly: the survivors' mean interaction is x* = (D3 - D2)/3 at every communication point
///    after the re-linking, gusts or not. Summing xt_i over the agents cancels every measured
///    shift (docs/derivation.md section 1), so the sum depends on the copies alone; only rounding
///    is left: four wrapped differences of numbers below 2 pi, each within 2 ulp(2 pi) = 1.8e-15,
///    give < 1e-14 (measured 2.9e-16). A formation that ignored the loss (kept its copies
///    consistent, or never re-linked) would show 0 here instead of x* = -0.075 rad.
///
/// 2. Statistically: the survivors' mean airspeed, averaged over (500 s, 1300 s] (past the
///    transient, 7e-4 m/s at 500 s without gusts), is nearer V* than V0, with the whole 4-standard-
///    error interval on V*'s side of their midpoint: |mean - V*| + 4 SE < |V0 - V*| / 2 = 0.228 m/s.
///    SE is measured by 16 batch means of 50 s: the survivors' mean airspeed decorrelates within
///    ~6 s (measured integrated autocorrelation time 2-6 s: its sum over the agents is pinned by
///    (1), so the slow gust that moves each UAV's phase cancels in it). Measured (seed 1): the
///    mean is V* -0.058 m/s, SE 0.018 m/s, criterion 0.132; seeds 2-6: V* -0.044..-0.078 m/s,
///    SE 0.012..0.028, criterion <= 0.18. A formation that does not re-link after the loss flies
///    at V0 (measured 11.77 m/s, with the same offsets) and fails it, as it fails (1).
///
///    Why not 4 SE about V* itself: two systematic offsets of 0.1-0.25 m/s each, opposite in
///    sign, shift the mean (seeds 1-6, 400 s windows: mean - V* = -0.05..-0.11 m/s). The gusts
///    spread the interactions about x* < 0, where atan is convex, which raises the mean command
///    by +0.08..+0.19 m/s; and the throttle saturates ~20 % of the time (the Zagi trims at 0.93),
///    so the airspeed falls short of the command by 0.13..0.26 m/s. The criterion above allows
///    an offset of up to 0.228 - 4 SE = 0.15 m/s and still rejects V0.
///
///    A single UAV's mean cannot separate V* from V0 in this time: each survivor's airspeed
///    carries the mean of its own gust (the phase layer equalises ground speeds, not airspeeds),
///    whose standard error over T = 800 s is sigma_u sqrt(2 / (a_u T)) = 0.22 m/s.
#[test]
fn formation_in_light_gusts_settles_at_the_post_loss_speed() {
    let p = params(GustIntensity::Light, 1, 3);
    let x_star = (p.pattern[2] - p.pattern[1]) / 3.0;
    let v_star = p.v0 + p.v_f * std::f64::consts::FRAC_2_PI * (p.k_theta * x_star).atan();
    assert!((v_star - 11.5432088567).abs() < 1e-10);
    let (t_loss, t_skip, t_end) = (p.loss_time, 500.0, 1300.0);
    let mut sim = start(p.clone());
    let (mut mean_airspeed, mut worst_identity) = (Vec::new(), 0.0_f64);
    run_to(&mut sim, t_end, |s| {
        let alive: Vec<_> = s.outputs().uavs.iter().filter(|u| u.alive).collect();
        if s.time() > t_loss {
            assert_eq!(alive.len(), 3);
            let mean_xt = alive.iter().map(|u| u.interaction).sum::<f64>() / 3.0;
            worst_identity = worst_identity.max((mean_xt - x_star).abs());
        }
        if s.time() > t_skip {
            mean_airspeed.push(alive.iter().map(|u| u.aircraft.motion.airspeed).sum::<f64>() / 3.0);
        }
    });
    let (mean, se) = batch_mean_and_error(&mean_airspeed, 16);
    let separation = (p.v0 - v_star).abs();
    eprintln!(
        "formation, light gusts, loss of UAV 3: max |mean xt - x*| {worst_identity:.2e}; survivors' mean airspeed \
         over ({t_skip}, {t_end}] s {mean:.4} (V* {v_star:.4}, err {:+.4}; V0 {}), SE {se:.4}; \
         criterion |err| + 4 SE = {:.4} < {:.4}",
        mean - v_star,
        p.v0,
        (mean - v_star).abs() + 4.0 * se,
        separation / 2.0
    );
    assert!(worst_identity < 1e-14, "the survivors' mean interaction left x*: {worst_identity}");
    assert!(
        (mean - v_star).abs() + 4.0 * se < separation / 2.0,
        "survivors' mean airspeed {mean} (SE {se}) is not separated from V0 = {} towards V* = {v_star}",
        p.v0
    );
}

/// Moderate turbulence (table 4.1: sigma_u = sigma_v = 2.12 m/s, sigma_w = 1.4 m/s) as the
/// formation drives it: the gust velocities of four UAVs, from their filter states every second
/// over 3500 s (after 100 s, 6 correlation times of u, for the filters to reach their stationary
/// spread), have the table's standard deviations and zero means.
///
/// Tolerance: the relative standard error of a sample std over a record of length T is
/// sqrt(1 / (2 a T)) (Dryden u: int rho^2 = 1/a; v and w have 5/(8 a), we take the larger), and
/// the four UAVs are independent (each draws its own samples), so pooling them divides it by 2:
/// 2.4 % for u and v, 1.2 % for w. The mean's standard error is sigma sqrt(2 / (a T)) / 2. Four
/// standard errors: 9.8 % on sigma_u, 4.9 % on sigma_w, which tells the moderate row from the
/// light one (half of it) many times over, and catches a noise scaled with the wrong power of dt.
#[test]
fn moderate_gusts_have_the_table_4_1_statistics() {
    let p = FormationParams { lost_uav: 0, ..params(GustIntensity::Moderate, 3, 0) };
    let dryden = Dryden::of(GustIntensity::Moderate, p.v0).expect("on");
    let (t_skip, t_end) = (100.0, 3600.0);
    let mut sim = start(p);
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); 3];
    run_to(&mut sim, t_end, |s| {
        let Simulation::SixDof(f) = s else { panic!("six_dof") };
        if s.time() > t_skip {
            for x in &f.state().aircraft {
                let g = dryden.velocity(&x.gusts);
                for (k, samples) in samples.iter_mut().enumerate() {
                    samples.push(g[k]);
                }
            }
        }
    });
    let t = t_end - t_skip;
    let uavs = 4.0_f64;
    for (k, (name, sigma)) in [("u", 2.12), ("v", 2.12), ("w", 1.4)].into_iter().enumerate() {
        assert_eq!(dryden.sigma[k], sigma, "table 4.1, moderate, {name}");
        let a = dryden.rates()[k];
        let (mean, std) = mean_std(&samples[k]);
        let tol_std = 4.0 * (1.0 / (2.0 * a * t)).sqrt() / uavs.sqrt();
        let tol_mean = 4.0 * sigma * (2.0 / (a * t)).sqrt() / uavs.sqrt();
        eprintln!(
            "moderate gusts, {name}: std {std:.4} m/s vs sigma {sigma} (rel err {:+.4}, tol {tol_std:.4}); \
             mean {mean:+.4} (tol {tol_mean:.4})",
            std / sigma - 1.0
        );
        assert!((std / sigma - 1.0).abs() < tol_std, "{name}: std {std} vs sigma {sigma}");
        assert!(mean.abs() < tol_mean, "{name}: mean {mean}");
    }
}
