//! Orbit guidance (model.md section 4; docs/guidance.md): Beard & McLain's orbit-following vector
//! field (ch. 10, eq. 10.13) flown in the frame of a possibly moving target, with the wind
//! triangle that turns the field's relative direction into a ground course and an air-relative
//! heading, and the exact rate feed-forwards of both.

use super::aircraft::{Commands, Kinematics, Wind};
use super::angles::unwrap_near;
use super::lanes::Real;
use super::params::FormationParams;
use super::phase::OrbitPosition;
use super::vector_math;
use std::f64::consts::FRAC_PI_2;

/// Which commanded direction an aircraft flies (`Aircraft::STEERING`). The guidance computes
/// the commands of both for the outputs; in the RK4 stages only the one flown, so that an
/// aircraft does not pay for the other's transcendental functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Steering {
    /// The air-relative heading psi_c (the kinematic model): `Commands::air_velocity` and the
    /// heading rates. The course fields are NaN.
    AirHeading,
    /// The ground course chi_c (the 6-DOF autopilot): every command.
    Course,
}

/// The largest |a| = |v_t - wind| the guidance compensates, as a fraction of the aircraft's
/// horizontal airspeed V. At |a| >= V the target cannot be orbited (some direction of the orbit
/// needs a relative speed s <= 0); near it the slowest side of the orbit is passed at
/// s = V - |a|. Above this fraction `a` is scaled down to it (`WindTriangle::solve`): the
/// aircraft then still flies the field at its airspeed, heads for the target from afar and drifts
/// back at no more than |a| - V relative to it, and the formation reports the target unorbitable.
pub const ORBITABLE_FRACTION: f64 = 0.99;

/// The wind triangle of the orbit for one relative direction chi_rel: with u = (cos, sin) chi_rel
/// and a = v_t - wind, the relative speed s >= 0 that makes |a + s u| = V, and the directions and
/// rates that follow from it (docs/guidance.md section 2). One triangle, or one per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindTriangle<T: Real = f64> {
    /// Relative speed s along u (m/s): the ground velocity is v + s u.
    pub s: T,
    /// Course over ground minus chi_rel: the direction of v + s u relative to u (rad).
    pub course_offset: T,
    /// R = sqrt(V^2 - b'^2) and b' = cross(u, a): the air-relative velocity a + s u has the
    /// components (R, b') along and across u (its direction is `heading_offset`).
    pub r: T,
    pub b_perp: T,
    /// The air-relative velocity a + s u (north, east; m/s, magnitude V): the commanded heading
    /// psi_c as a vector, R u + b' u_perp.
    pub air_velocity: (T, T),
    /// d chi_c / d chi_rel.
    pub course_gain: T,
    /// d psi_c / d chi_rel = s / R.
    pub heading_gain: T,
    /// d psi_c / dV at fixed chi_rel = -b' / (R V) (rad per m/s); 0 when saturated, where a scales
    /// with V and the heading offset does not depend on it.
    pub heading_per_airspeed: T,
    /// |a| exceeded ORBITABLE_FRACTION V and was scaled down to it.
    pub saturated: T::Mask,
}

impl WindTriangle {
    /// Air-relative heading minus chi_rel: the direction of a + s u relative to u (rad), computed
    /// on demand (no aircraft needs the angle: the kinematic one takes `air_velocity`).
    pub fn heading_offset(&self) -> f64 {
        vector_math::atan2(self.b_perp, self.r)
    }
}

impl<T: Real> WindTriangle<T> {
    /// Solves the triangle for relative direction `chi_rel`, target velocity `target_velocity`
    /// and horizontal wind `wind` (north, east), at horizontal airspeed `airspeed`.
    ///
    /// In the frame of u (b = a.u, b' = cross(u, a), so b^2 + b'^2 = |a|^2):
    /// R = sqrt(V^2 - b'^2), s = R - b; the air-relative velocity a + s u has the components
    /// (R, b') along and across u, the ground velocity v + s u the components (v.u + s, cross(u, v)).
    /// Computed this way, a = v = 0 gives s = V and offsets of exactly zero: the still-air law.
    #[inline(always)]
    pub fn solve(chi_rel: T, target_velocity: (f64, f64), wind: (f64, f64), airspeed: T) -> Self {
        let (sin, cos) = vector_math::sin_cos(chi_rel);
        Self::solve_along((cos, sin), target_velocity, wind, airspeed, true)
    }

    /// [`Self::solve`] for the unit vector u = `(cos, sin)` of chi_rel. Without `offsets` the
    /// two angles (one atan2 each) and the course gain are not computed and left NaN: what an
    /// aircraft steering by air-relative heading needs is `air_velocity` and the heading's gains.
    /// a = v_t - wind is the same for every aircraft: its length is taken once per call.
    #[inline(always)]
    pub fn solve_along(
        (cos, sin): (T, T),
        target_velocity: (f64, f64),
        wind: (f64, f64),
        airspeed: T,
        offsets: bool,
    ) -> Self {
        let c = T::splat;
        let zero = c(0.0);
        let raw = (target_velocity.0 - wind.0, target_velocity.1 - wind.1);
        let norm = (raw.0 * raw.0 + raw.1 * raw.1).sqrt(); // |a| of m/s: neither overflows nor underflows
        let limit = c(ORBITABLE_FRACTION) * airspeed;
        let saturated = c(norm).gt(limit);
        // a, and the target velocity v = wind + a that goes with it (v_t itself when unsaturated).
        // limit / norm, with the division once per call (norm is every lane's): not read
        // unless saturated (norm > 0).
        let k = airspeed * c(ORBITABLE_FRACTION / norm);
        let scaled = (k * c(raw.0), k * c(raw.1));
        let a = (T::select(saturated, scaled.0, c(raw.0)), T::select(saturated, scaled.1, c(raw.1)));
        let v = (
            T::select(saturated, c(wind.0) + scaled.0, c(target_velocity.0)),
            T::select(saturated, c(wind.1) + scaled.1, c(target_velocity.1)),
        );
        let b = a.0 * cos + a.1 * sin;
        let b_perp = cos * a.1 - sin * a.0;
        // R^2 = b^2 - |a|^2 + V^2 = V^2 - b'^2 >= V^2 (1 - fraction^2) > 0; factored for accuracy.
        let r = ((airspeed - b_perp) * (airspeed + b_perp)).max(zero).sqrt();
        let s = r - b;
        // s / R and -b' / (R V) with one division (the stage's slowest instruction): 1 / (R V).
        let rv = r * airspeed;
        let per_rv = c(1.0) / rv;
        let heading_gain = T::select(r.gt(zero), (s * airspeed) * per_rv, c(1.0));
        let heading_per_airspeed = T::select(saturated | rv.le(zero), zero, -b_perp * per_rv);
        let air_velocity = (r * cos - b_perp * sin, r * sin + b_perp * cos);
        if !offsets {
            let nan = c(f64::NAN);
            return WindTriangle {
                s,
                course_offset: nan,
                r,
                b_perp,
                air_velocity,
                course_gain: nan,
                heading_gain,
                heading_per_airspeed,
                saturated,
            };
        }
        // ds/dchi_rel = -b' s / R.
        let s_prime = -b_perp * heading_gain;
        let (along, across) = (v.0 * cos + v.1 * sin + s, cos * v.1 - sin * v.0);
        let g2 = along * along + across * across;
        // cross(g, dg/dchi) / |g|^2 with dg/dchi = s' u + s u_perp:
        // s' cross(v, u) + s (v.u) + s^2, and cross(v, u) = -across.
        let v_dot_u = v.0 * cos + v.1 * sin;
        let numerator = s_prime * -across + s * v_dot_u + s * s;
        let course_gain = T::select(g2.gt(zero), numerator / g2, zero);
        WindTriangle {
            s,
            course_offset: vector_math::atan2(across, along),
            r,
            b_perp,
            air_velocity,
            course_gain,
            heading_gain,
            heading_per_airspeed,
            saturated,
        }
    }
}

/// The commands of one aircraft and whether its target could be orbited.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCommand {
    pub commands: Commands,
    /// The wind triangle saturated (|v_t - wind| > ORBITABLE_FRACTION V): the target cannot be
    /// orbited at this airspeed.
    pub unorbitable: bool,
}

/// The vector field in the target's frame: from the aircraft's position `orbit` around the
/// (extrapolated) target, chi_rel = phi + lambda (pi/2 + atan(k_orbit (d - rho) / rho)) is the
/// desired direction of the velocity relative to the target; the wind triangle gives the course
/// (unwrapped to within pi of the current course) and the air-relative velocity (the heading),
/// and the relative speed s, whose curvature feed-forward lambda s / rho, times the triangle's
/// gains, is the rate feed-forward of each (plus, for the heading, its sensitivity to the
/// airspeed, which an aircraft that knows its airspeed rate adds). With v_t = 0 and no wind:
/// course = heading = chi_rel, both rates lambda V / rho and no airspeed sensitivity: the
/// still-air law.
///
/// `steering` selects what is computed (`Steering`): for `AirHeading` the direction u of chi_rel
/// comes from the radial unit vector by a rotation, without an angle (below), and the course
/// fields are NaN; for `Course` everything, from the angle chi_rel.
pub fn orbit_commands(
    p: &FormationParams,
    orbit: &OrbitPosition,
    kin: &Kinematics,
    speed_cmd: f64,
    target_velocity: (f64, f64),
    wind: &Wind,
    steering: Steering,
) -> OrbitCommand {
    let aircraft = Flight { horizontal_airspeed: kin.horizontal_airspeed, course: kin.course };
    let (commands, unorbitable) = orbit_commands_in(p, orbit, aircraft, speed_cmd, target_velocity, wind, steering);
    OrbitCommand { commands, unorbitable }
}

/// What the guidance reads from an aircraft (one, or one per lane): `Kinematics`'
/// `horizontal_airspeed` and `course`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Flight<T> {
    pub horizontal_airspeed: T,
    pub course: T,
}

/// [`orbit_commands`] in lanes: the commands and the lanes whose target cannot be orbited.
#[inline(always)]
pub fn orbit_commands_in<T: Real>(
    p: &FormationParams,
    orbit: &OrbitPosition<T>,
    aircraft: Flight<T>,
    speed_cmd: T,
    target_velocity: (f64, f64),
    wind: &Wind,
    steering: Steering,
) -> (Commands<T>, T::Mask) {
    let c = T::splat;
    let lambda = p.lambda();
    let z = (orbit.distance - c(p.rho)) * c(p.k_orbit / p.rho);
    let wind_h = (wind.north, wind.east);
    let v = aircraft.horizontal_airspeed;
    let (tri, course) = match steering {
        Steering::Course => {
            let chi_rel = orbit.phi + c(lambda) * (c(FRAC_PI_2) + vector_math::atan(z));
            let tri = WindTriangle::solve(chi_rel, target_velocity, wind_h, v);
            (tri, unwrap_near(chi_rel + tri.course_offset, aircraft.course))
        }
        Steering::AirHeading => {
            // u = (cos, sin)(phi + theta), theta = lambda (pi/2 + atan z): with
            // k = 1 / sqrt(1 + z^2), cos(atan z) = k and sin(atan z) = z k, so cos theta = -z k and
            // sin theta = lambda k (either lambda), and u is the radial unit vector rotated by theta.
            let k = c(1.0) / (c(1.0) + z * z).sqrt();
            let (cos_t, sin_t) = (-z * k, c(lambda) * k);
            let (rc, rs) = orbit.radial;
            let u = (rc * cos_t - rs * sin_t, rs * cos_t + rc * sin_t);
            (WindTriangle::solve_along(u, target_velocity, wind_h, v, false), c(f64::NAN))
        }
    };
    let chi_rel_rate = c(lambda / p.rho) * tri.s;
    let commands = Commands {
        airspeed: speed_cmd,
        course,
        air_velocity: tri.air_velocity,
        altitude: c(p.altitude_cmd),
        course_rate: chi_rel_rate * tri.course_gain,
        heading_rate: chi_rel_rate * tri.heading_gain,
        heading_per_airspeed: tri.heading_per_airspeed,
    };
    (commands, tri.saturated)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::angles::wrap;
    use std::f64::consts::TAU;

    /// (target velocity, wind, airspeed).
    type Case = ((f64, f64), (f64, f64), f64);

    /// A few target velocities, winds and airspeeds, feasible ones and two beyond the limit.
    fn cases() -> Vec<Case> {
        vec![
            ((0.0, 0.0), (0.0, 0.0), 12.0),
            ((3.0, 0.0), (0.0, 0.0), 12.0),
            ((0.0, 0.0), (0.0, 3.0), 11.0),
            ((2.0, -4.0), (-1.5, 2.5), 13.0),
            ((-5.0, 1.0), (3.0, 3.0), 10.0),
            ((0.0, 0.0), (-11.0, 0.0), 11.5),
            ((20.0, 0.0), (0.0, 0.0), 12.0),  // beyond the limit: saturated
            ((12.0, 9.0), (-2.0, 1.5), 12.0), // saturated, with both components of v_t and wind
        ]
    }

    /// a = v_t - wind, scaled down to ORBITABLE_FRACTION V when longer.
    fn effective_a(vt: (f64, f64), w: (f64, f64), v: f64) -> (f64, f64) {
        let raw = (vt.0 - w.0, vt.1 - w.1);
        let scale = (ORBITABLE_FRACTION * v / raw.0.hypot(raw.1)).min(1.0);
        (scale * raw.0, scale * raw.1)
    }

    /// The triangle closes: the air-relative velocity a + s u has magnitude V and the heading's
    /// direction, the ground velocity v + s u = (a + s u) + wind the course's direction, s > 0.
    /// 1e-12: a handful of roundings on numbers of size 10.
    #[test]
    fn the_triangle_closes() {
        for (vt, w, v) in cases() {
            for k in 0..72 {
                let chi = f64::from(k) * TAU / 72.0 - 3.0;
                let t = WindTriangle::solve(chi, vt, w, v);
                let u = (chi.cos(), chi.sin());
                let raw = (vt.0 - w.0, vt.1 - w.1);
                let a = effective_a(vt, w, v);
                let air = (a.0 + t.s * u.0, a.1 + t.s * u.1);
                let ground = (air.0 + w.0, air.1 + w.1);
                assert!(t.s > 0.0, "s {} for {vt:?} {w:?} {v}", t.s);
                assert!((air.0.hypot(air.1) - v).abs() < 1e-12);
                assert!(wrap(air.1.atan2(air.0) - chi - t.heading_offset()).abs() < 1e-12);
                assert!(wrap(ground.1.atan2(ground.0) - chi - t.course_offset).abs() < 1e-12);
                assert_eq!(t.saturated, raw.0.hypot(raw.1) > ORBITABLE_FRACTION * v);
            }
        }
    }

    /// The gains are the derivatives of the offsets' directions with respect to chi_rel: central
    /// differences with step 1e-5 have a truncation error ~1e-10 and a rounding error ~1e-11
    /// (1e-16 / 1e-5): 1e-8 is far above both and far below any wrong formula.
    #[test]
    fn the_gains_are_the_derivatives() {
        let h = 1e-5;
        for (vt, w, v) in cases() {
            for k in 0..72 {
                let chi = f64::from(k) * TAU / 72.0 - 3.0;
                let t = WindTriangle::solve(chi, vt, w, v);
                let (p, m) = (WindTriangle::solve(chi + h, vt, w, v), WindTriangle::solve(chi - h, vt, w, v));
                let course = (2.0 * h + wrap(p.course_offset - m.course_offset)) / (2.0 * h);
                let heading = (2.0 * h + wrap(p.heading_offset() - m.heading_offset())) / (2.0 * h);
                assert!((course - t.course_gain).abs() < 1e-8, "course {course} vs {} at {chi}", t.course_gain);
                assert!((heading - t.heading_gain).abs() < 1e-8, "heading {heading} vs {}", t.heading_gain);
                // ds/dchi_rel = -b' s / R = -b' heading_gain, b' = cross(u, a).
                let a = effective_a(vt, w, v);
                let b_perp = chi.cos() * a.1 - chi.sin() * a.0;
                let ds = (p.s - m.s) / (2.0 * h);
                assert!((ds + b_perp * t.heading_gain).abs() < 1e-8, "ds {ds}");
            }
        }
    }

    /// The airspeed sensitivity is the derivative of the heading offset with respect to V (central
    /// differences with step 1e-5 m/s; 1e-8 as above).
    #[test]
    fn the_airspeed_sensitivity_is_the_derivative() {
        let h = 1e-5;
        for (vt, w, v) in cases() {
            for k in 0..72 {
                let chi = f64::from(k) * TAU / 72.0 - 3.0;
                let t = WindTriangle::solve(chi, vt, w, v);
                let (p, m) = (WindTriangle::solve(chi, vt, w, v + h), WindTriangle::solve(chi, vt, w, v - h));
                let d = wrap(p.heading_offset() - m.heading_offset()) / (2.0 * h);
                assert!((d - t.heading_per_airspeed).abs() < 1e-8, "{d} vs {}", t.heading_per_airspeed);
            }
        }
    }

    /// Still air and a standing target: exactly the vector field of before, s = V, course =
    /// heading = chi_rel, gains exactly 1 (bit for bit, which keeps runs without v_t and wind
    /// identical to those of the still-air law).
    #[test]
    fn still_air_is_the_plain_vector_field() {
        for k in 0..72 {
            let chi = f64::from(k) * TAU / 72.0 - 3.0;
            let t = WindTriangle::solve(chi, (0.0, 0.0), (0.0, 0.0), 12.3);
            assert_eq!((t.s, t.course_gain, t.heading_gain, t.heading_per_airspeed), (12.3, 1.0, 1.0, 0.0));
            assert_eq!((t.course_offset, t.heading_offset()), (0.0, 0.0));
            assert!(!t.saturated);
        }
    }

    /// The limit is exclusive: |a| exactly ORBITABLE_FRACTION V is still orbitable ("exceeded",
    /// `saturated`), nothing is scaled, and the heading keeps its airspeed sensitivity. With the
    /// wind zero and v_t = (limit, 0), |a| = hypot(limit, 0) = limit exactly (hypot is exact for a
    /// zero component), so the comparison sees the boundary itself. On the side where u is along
    /// a (chi_rel = 0) b = |a|, b' = 0 and R = V exactly: s = V - |a| = (1 - fraction) V, the
    /// slowest relative speed of the orbit, one rounding of a difference of numbers below V.
    #[test]
    fn exactly_at_the_limit_the_target_is_orbitable() {
        for v in [10.0, 12.0, 13.7] {
            let limit = ORBITABLE_FRACTION * v;
            for vt in [(limit, 0.0), (0.0, -limit)] {
                let chi = vt.1.atan2(vt.0);
                let t = WindTriangle::solve(chi, vt, (0.0, 0.0), v);
                assert!(!t.saturated, "|a| = {limit} = fraction V is not beyond the limit");
                // 1e-12: the differences of numbers below 14 above, plus sin/cos of chi.
                assert!((t.s - (v - limit)).abs() < 1e-12, "s {} vs V - |a| {}", t.s, v - limit);
                // Unsaturated: d psi_c / dV = -b' / (R V), and b' = 0 along a; across a
                // (chi_rel = chi + pi/2) b' = -|a| and R = sqrt(V^2 - |a|^2): |a| / (R V) > 0.
                let across = WindTriangle::solve(chi + FRAC_PI_2, vt, (0.0, 0.0), v);
                // R^2 = V^2 - |a|^2 = 0.0199 V^2 cancels 6 bits: a relative 1e-12 covers it.
                let expected = limit / (((v - limit) * (v + limit)).sqrt() * v);
                assert!(!across.saturated);
                assert!((across.heading_per_airspeed - expected).abs() < 1e-12 * expected, "{across:?}");
            }
        }
    }

    /// No horizontal airspeed (V = 0, e.g. a 6-DOF aircraft in a vertical dive): the triangle
    /// degenerates to s = R = 0 and the guards keep every output finite and exact: the heading gain
    /// s / R is taken as 1 (its value for b' = 0, where s / R = 1 - b / R is undefined only because
    /// R = 0), no airspeed sensitivity, no course rate. Both branches: a target moving against the
    /// wind (|a| > 0 = fraction V: saturated, a scaled to 0) and a target drifting with the wind
    /// (a = 0: |a| = 0 is not above the limit 0).
    #[test]
    fn zero_airspeed_gives_finite_commands() {
        for (vt, w, saturated) in [((2.0, -1.0), (0.0, 3.0), true), ((1.5, -2.0), (1.5, -2.0), false)] {
            for k in 0..8 {
                let chi = f64::from(k) * TAU / 8.0 - 3.0;
                let t = WindTriangle::solve(chi, vt, w, 0.0);
                assert_eq!(t.saturated, saturated);
                assert_eq!((t.s, t.heading_gain, t.heading_per_airspeed, t.course_gain), (0.0, 1.0, 0.0, 0.0), "{t:?}");
                assert!(t.course_offset.is_finite() && t.heading_offset().is_finite(), "{t:?}");
            }
        }
    }

    /// Zero ground velocity: a headwind of exactly the airspeed (wind (-V, 0), the aircraft heading
    /// north) holds the aircraft still over the ground while a target moving south at V/2 recedes
    /// at s = V/2 along u = north. Exactly: a = v_t - wind = (V/2, 0), at chi_rel = 0 b = V/2,
    /// b' = 0, R = V, s = V/2, and the ground velocity v + s u = (-V/2 + V/2, 0) = 0 with no
    /// rounding (halves and sums of small integers). The course of a zero ground velocity is
    /// undefined; its rate is taken as 0 (no feed-forward) rather than 0/0.
    #[test]
    fn zero_ground_velocity_has_no_course_rate() {
        for v in [10.0, 12.0] {
            let t = WindTriangle::solve(0.0, (-0.5 * v, 0.0), (-v, 0.0), v);
            assert!(!t.saturated);
            assert_eq!((t.s, t.heading_offset(), t.heading_gain), (0.5 * v, 0.0, 0.5));
            assert_eq!(t.course_gain, 0.0, "{t:?}");
            assert!(t.course_offset.is_finite());
        }
    }

    /// On the desired orbit (distance rho) the field's direction chi_rel = phi + lambda pi/2 is
    /// tangent, so the aircraft moves around the target at phi' = lambda s / rho, and the
    /// commanded course and heading, functions of phi alone there, change at
    /// d chi_c / dt = (d chi_c / d phi) lambda s / rho, and likewise psi_c: the rate feed-forwards.
    /// d/dphi by central differences with step 1e-5 rad (truncation ~1e-10, rounding ~1e-11
    /// relative, times s / rho < 0.2 1/s): 1e-8 rad/s, far below the 0.01-0.1 rad/s by which the
    /// rates move with the triangle's gains in these winds. Both orbit directions.
    #[test]
    fn the_rate_feed_forwards_are_the_time_derivatives_along_the_orbit() {
        let h = 1e-5;
        let heading = |c: &Commands| c.air_velocity.1.atan2(c.air_velocity.0);
        for lambda in [1, -1] {
            let p = FormationParams { orbit_direction: lambda, ..FormationParams::defaults(4) };
            let lambda = p.lambda();
            for (vt, w, v) in cases() {
                let wind = Wind { north: w.0, east: w.1, down: 0.0 };
                for k in 0..36 {
                    let phi = f64::from(k) * TAU / 36.0 - 3.0;
                    let chi_rel = phi + lambda * FRAC_PI_2;
                    let tri = WindTriangle::solve(chi_rel, vt, w, v);
                    let kin = Kinematics {
                        course: chi_rel + tri.course_offset,
                        horizontal_airspeed: v,
                        ..Kinematics::default()
                    };
                    let at = |phi: f64| {
                        let orbit = OrbitPosition { phi, distance: p.rho, radial: (phi.cos(), phi.sin()) };
                        orbit_commands(&p, &orbit, &kin, 12.5, vt, &wind, Steering::Course).commands
                    };
                    let (c, plus, minus) = (at(phi), at(phi + h), at(phi - h));
                    let phi_rate = lambda * tri.s / p.rho;
                    let course_rate = (plus.course - minus.course) / (2.0 * h) * phi_rate;
                    let heading_rate = wrap(heading(&plus) - heading(&minus)) / (2.0 * h) * phi_rate;
                    assert!(
                        (c.course_rate - course_rate).abs() < 1e-8,
                        "course rate {} vs {course_rate}",
                        c.course_rate
                    );
                    assert!(
                        (c.heading_rate - heading_rate).abs() < 1e-8,
                        "heading rate {} vs {heading_rate}",
                        c.heading_rate
                    );
                    assert_eq!(c.heading_per_airspeed, tri.heading_per_airspeed);
                    assert_eq!((c.airspeed, c.altitude), (12.5, p.altitude_cmd));
                    // The commands themselves: the triangle's directions about chi_rel, and the
                    // air velocity of magnitude V.
                    assert!(wrap(c.course - chi_rel - tri.course_offset).abs() < 1e-12);
                    assert!(wrap(heading(&c) - chi_rel - tri.heading_offset()).abs() < 1e-12);
                    assert!((c.air_velocity.0.hypot(c.air_velocity.1) - v).abs() < 1e-12);
                }
            }
        }
    }

    /// Steering by heading computes the same heading commands from the radial unit vector
    /// (rotated by lambda (pi/2 + atan z), no angle) as steering by course does from chi_rel,
    /// on and off the orbit (z from -2.5 to 2.5), both directions, all cases: to rounding (a few
    /// products and a square root of numbers of size 10: 1e-12), and leaves the course NaN.
    #[test]
    fn steering_by_heading_gives_the_heading_commands_of_the_angles() {
        for lambda in [1, -1] {
            let p = FormationParams { orbit_direction: lambda, ..FormationParams::defaults(4) };
            for (vt, w, v) in cases() {
                let wind = Wind { north: w.0, east: w.1, down: 0.0 };
                let kin = Kinematics { horizontal_airspeed: v, ..Kinematics::default() };
                for k in 0..36 {
                    let phi = f64::from(k) * TAU / 36.0 - 3.0;
                    for distance in [0.5 * p.rho, p.rho, 1.7 * p.rho, 6.0 * p.rho] {
                        let orbit = OrbitPosition { phi, distance, radial: (phi.cos(), phi.sin()) };
                        let full = orbit_commands(&p, &orbit, &kin, 12.5, vt, &wind, Steering::Course);
                        let lean = orbit_commands(&p, &orbit, &kin, 12.5, vt, &wind, Steering::AirHeading);
                        let (f, l) = (full.commands, lean.commands);
                        let close = |a: f64, b: f64| (a - b).abs() < 1e-12 * a.abs().max(1.0);
                        assert!(close(f.air_velocity.0, l.air_velocity.0) && close(f.air_velocity.1, l.air_velocity.1));
                        assert!(close(f.heading_rate, l.heading_rate), "{f:?} {l:?}");
                        assert!(close(f.heading_per_airspeed, l.heading_per_airspeed));
                        assert_eq!(
                            (f.airspeed, f.altitude, full.unorbitable),
                            (l.airspeed, l.altitude, lean.unorbitable)
                        );
                        assert!(l.course.is_nan() && l.course_rate.is_nan(), "{l:?}");
                    }
                }
            }
        }
    }
}
