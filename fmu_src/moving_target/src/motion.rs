//! The target's motion (docs/moving_target.md): position, ground velocity and course as
//! closed-form functions of tau, the time since the start of the run.
//!
//! Frame: North-East, x = north, y = east. A course chi is measured from north towards east
//! (clockwise seen from above), so ground speed V on course chi is the velocity V (cos chi, sin chi).
//! Every reported course is wrapped into (-pi, pi]. With p0 = (north0, east0), chi0 = course0,
//! V = speed and R = radius:
//!
//! - stationary: p(tau) = p0, v = 0, chi = chi0.
//! - constant_velocity: p(tau) = p0 + V tau (cos chi0, sin chi0), chi = chi0.
//! - circle: starts at p0 on course chi0 and turns right (clockwise seen from above, the course
//!   increases) at the angular rate omega = V / R. The centre lies R to the right of the start,
//!   c = p0 + R (cos(chi0 + pi/2), sin(chi0 + pi/2)) = p0 + R (-sin chi0, cos chi0), and
//!   chi(tau) = chi0 + omega tau, p(tau) = c + R (sin chi, -cos chi), v = V (cos chi, sin chi).
//!   The code evaluates p = p0 + R (sin chi - sin chi0, cos chi0 - cos chi), the same point, so that
//!   p(0) = p0 exactly.
//! - waypoints: the loop w_1 -> w_2 -> ... -> w_n -> w_1 over the n = `waypoints` points, flown at
//!   V from w_1 (north0/east0 are not used). Leg k runs from w_k to w_(k+1) (w_(n+1) = w_1) with
//!   length L_k; legs of zero length are dropped. With the cumulative lengths
//!   S_k = L_1 + ... + L_(k-1) and the perimeter P = sum of L_k, the travelled distance
//!   s = (V tau) rem_euclid P in [0, P) lies on the leg with S_k <= s < S_(k+1), where
//!   p = w_k + ((s - S_k) / L_k) (w_(k+1) - w_k), v = V (w_(k+1) - w_k) / L_k and chi is the
//!   direction of the leg. Exactly at a corner (s = S_k) the leg that starts there is reported.
//!   A loop with P = 0, or V = 0, stays at w_1 with v = 0 and the course of its first leg of
//!   non-zero length (chi0 if there is none).
//!
//! Nothing is integrated: the state at any tau costs the same and carries only the rounding of
//! these few operations. [`Trajectory::new`] validates the parameters once and precomputes the
//! velocity, the circle's sines and the loop's legs; [`Trajectory::at`] then costs O(legs) and
//! allocates nothing.

use fmi_export::variables::Choices;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};
use thiserror::Error;

/// Most waypoints the loop can use (`waypoint[1]` .. `waypoint[8]`).
pub const MAX_WAYPOINTS: usize = 8;

/// Which path the target follows (the `motion` parameter).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Motion {
    /// Stays at (north0, east0).
    #[default]
    Stationary,
    /// Straight line from (north0, east0) on course0 at speed.
    ConstantVelocity,
    /// Clockwise circle of radius R through (north0, east0), starting on course0.
    Circle,
    /// The loop `waypoint[1] -> ... -> waypoint[waypoints] -> waypoint[1]`, from `waypoint[1]`.
    Waypoints,
}

impl Motion {
    /// The FMU's Integer type of the motions: its codes and names (the codes never change).
    pub const CHOICES: Choices = Choices {
        type_name: "Motion",
        items: &[(0, "stationary"), (1, "constant_velocity"), (2, "circle"), (3, "waypoints")],
    };
    /// The motions in the order of `CHOICES.items`.
    pub const VARIANTS: &'static [Motion] =
        &[Motion::Stationary, Motion::ConstantVelocity, Motion::Circle, Motion::Waypoints];

    fn index(self) -> usize {
        Self::VARIANTS.iter().position(|m| *m == self).unwrap_or(0)
    }

    /// The Integer code of this motion.
    pub fn code(self) -> i32 {
        Self::CHOICES.items.get(self.index()).map_or(0, |(c, _)| *c)
    }

    /// The motion with Integer code `code`, if any.
    pub fn from_code(code: i32) -> Option<Motion> {
        let k = Self::CHOICES.items.iter().position(|(c, _)| *c == code)?;
        Self::VARIANTS.get(k).copied()
    }

    /// The name of this motion (e.g. "constant_velocity").
    pub fn name(self) -> &'static str {
        Self::CHOICES.items.get(self.index()).map_or("", |(_, n)| *n)
    }
}

impl TryFrom<i32> for Motion {
    type Error = MotionError;

    /// [`Motion::from_code`] with an error naming the variable.
    fn try_from(code: i32) -> Result<Self, MotionError> {
        Motion::from_code(code).ok_or(MotionError::UnknownMotion(code))
    }
}

/// One point of the loop (`waypoint[k].north`, `waypoint[k].east`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Waypoint {
    /// North position (m).
    pub north: f64,
    /// East position (m).
    pub east: f64,
}

/// Every parameter of the target (names of the FMU variables in backquotes).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionParams {
    /// `motion`: the path followed.
    pub motion: Motion,
    /// `north0` (m): start position, north (not used by `waypoints`).
    pub north0: f64,
    /// `east0` (m): start position, east (not used by `waypoints`).
    pub east0: f64,
    /// `speed` (m/s): ground speed V >= 0.
    pub speed: f64,
    /// `course0` (rad): initial course (constant_velocity, circle; stationary reports it).
    pub course0: f64,
    /// `radius` (m): radius R > 0 of the circle.
    pub radius: f64,
    /// `waypoints`: how many entries of `waypoint` the loop uses (0..=8, >= 2 for `waypoints`).
    pub waypoints: usize,
    /// `waypoint[k]` (m) for k = 1..=8, stored at index k - 1.
    pub waypoint: [Waypoint; MAX_WAYPOINTS],
}

impl Default for MotionParams {
    /// The interface's defaults: stationary at the origin, 3 m/s, course 0, radius 200 m, no waypoints.
    fn default() -> Self {
        MotionParams {
            motion: Motion::Stationary,
            north0: 0.0,
            east0: 0.0,
            speed: 3.0,
            course0: 0.0,
            radius: 200.0,
            waypoints: 0,
            waypoint: [Waypoint::default(); MAX_WAYPOINTS],
        }
    }
}

/// Why a set of parameters is rejected; the messages use the FMU's variable names.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MotionError {
    /// A Real parameter is NaN or infinite.
    #[error("{name} = {value} must be finite")]
    NotFinite {
        /// The variable's name, e.g. `"waypoint[3].east"`.
        name: String,
        /// Its value.
        value: f64,
    },
    /// `speed` < 0.
    #[error("speed = {0} must be >= 0")]
    NegativeSpeed(f64),
    /// `radius` <= 0.
    #[error("radius = {0} must be > 0")]
    NonPositiveRadius(f64),
    /// `waypoints` outside 0..=8 (i64 so that a negative FMU Integer can be reported).
    #[error("waypoints = {0} must lie in 0..={max}", max = MAX_WAYPOINTS)]
    WaypointCount(i64),
    /// `motion` = waypoints with `waypoints` < 2.
    #[error("waypoints = {0}: motion = waypoints needs waypoints >= 2")]
    TooFewWaypoints(usize),
    /// A restored FMU state that does not fit its parameters.
    #[error("the restored state disagrees with its parameters: {0}")]
    Restored(String),
    /// `motion` is not one of [`Motion::CHOICES`].
    #[error("motion = {0} is not a motion code (0 stationary, 1 constant_velocity, 2 circle, 3 waypoints)")]
    UnknownMotion(i32),
}

/// The FMU's Integer `waypoints` as a count, rejected outside 0..=[`MAX_WAYPOINTS`].
pub fn waypoint_count(value: i32) -> Result<usize, MotionError> {
    usize::try_from(value).ok().filter(|&n| n <= MAX_WAYPOINTS).ok_or(MotionError::WaypointCount(value.into()))
}

impl MotionParams {
    /// The waypoints the loop uses, `waypoint[1..=waypoints]` (at most all eight).
    pub fn used_waypoints(&self) -> &[Waypoint] {
        &self.waypoint[..self.waypoints.min(MAX_WAYPOINTS)]
    }

    /// Checks the interface's rules: every Real finite (all eight waypoints included), speed >= 0,
    /// radius > 0 (whatever the motion), waypoints <= 8, and waypoints >= 2 for motion = waypoints.
    pub fn check(&self) -> Result<(), MotionError> {
        let scalars = [
            ("north0", self.north0),
            ("east0", self.east0),
            ("speed", self.speed),
            ("course0", self.course0),
            ("radius", self.radius),
        ];
        for (name, value) in scalars {
            if !value.is_finite() {
                return Err(MotionError::NotFinite { name: name.to_owned(), value });
            }
        }
        for (i, w) in self.waypoint.iter().enumerate() {
            for (field, value) in [("north", w.north), ("east", w.east)] {
                if !value.is_finite() {
                    return Err(MotionError::NotFinite { name: format!("waypoint[{}].{field}", i + 1), value });
                }
            }
        }
        if self.speed < 0.0 {
            return Err(MotionError::NegativeSpeed(self.speed));
        }
        if self.radius <= 0.0 {
            return Err(MotionError::NonPositiveRadius(self.radius));
        }
        if self.waypoints > MAX_WAYPOINTS {
            return Err(MotionError::WaypointCount(i64::try_from(self.waypoints).unwrap_or(i64::MAX)));
        }
        if self.motion == Motion::Waypoints && self.waypoints < 2 {
            return Err(MotionError::TooFewWaypoints(self.waypoints));
        }
        Ok(())
    }
}

/// The outputs of the target at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TargetState {
    /// `north` (m): position, north.
    pub north: f64,
    /// `east` (m): position, east.
    pub east: f64,
    /// `velocity_north` (m/s): ground velocity, north.
    pub velocity_north: f64,
    /// `velocity_east` (m/s): ground velocity, east.
    pub velocity_east: f64,
    /// `course` (rad): direction of motion from north towards east, in (-pi, pi].
    pub course: f64,
}

/// Maps an angle into (-pi, pi].
fn wrap(a: f64) -> f64 {
    let r = a.rem_euclid(TAU); // [0, 2 pi]: it rounds up to 2 pi for tiny negative a
    if r > PI { r - TAU } else { r }
}

/// The target's path, built once from valid parameters; [`Trajectory::at`] evaluates it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    path: Path,
    /// The loop's legs of non-zero length in flying order, `legs[..count]` of [`Path::Loop`]
    /// (unused by the other paths; kept here so that the enum stays small).
    legs: [Leg; MAX_WAYPOINTS],
}

/// What [`Trajectory::at`] needs for each motion.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
enum Path {
    /// Nothing moves (stationary, speed 0 on a loop, a loop of zero perimeter).
    Fixed(TargetState),
    /// p0 + v tau (constant_velocity; v = 0 at speed 0).
    Line(TargetState),
    Circle(Circle),
    Loop(Loop),
}

/// The circle motion.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Circle {
    /// p0, north (m).
    north0: f64,
    /// p0, east (m).
    east0: f64,
    /// chi0 (rad), unwrapped.
    course0: f64,
    /// sin chi0.
    sin0: f64,
    /// cos chi0.
    cos0: f64,
    /// R (m).
    radius: f64,
    /// V (m/s).
    speed: f64,
    /// omega = V / R (rad/s).
    rate: f64,
}

/// One leg of non-zero length of the loop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Leg {
    /// w_k, north (m).
    north: f64,
    /// w_k, east (m).
    east: f64,
    /// w_(k+1) - w_k, north (m).
    delta_north: f64,
    /// w_(k+1) - w_k, east (m).
    delta_east: f64,
    /// L_k (m), > 0.
    length: f64,
    /// S_k (m): distance along the loop where the leg starts.
    start: f64,
    /// V (w_(k+1) - w_k) / L_k, north (m/s).
    velocity_north: f64,
    /// V (w_(k+1) - w_k) / L_k, east (m/s).
    velocity_east: f64,
    /// Direction of the leg (rad), in (-pi, pi].
    course: f64,
}

/// A loop that moves: at least one leg of non-zero length and V > 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Loop {
    /// Number of legs in [`Trajectory::legs`], 1..=8.
    count: usize,
    /// P (m), > 0.
    perimeter: f64,
    /// V (m/s), > 0.
    speed: f64,
}

impl Trajectory {
    /// Validates `p` ([`MotionParams::check`]) and precomputes its path.
    pub fn new(p: &MotionParams) -> Result<Self, MotionError> {
        p.check()?;
        Ok(Self::build(p))
    }

    /// The path of `p` without validation: never panics, but parameters that fail the check give
    /// unspecified (possibly non-finite) states. A waypoint count above 8 is read as 8.
    fn build(p: &MotionParams) -> Self {
        let (sin0, cos0) = p.course0.sin_cos();
        let mut legs = [Leg::default(); MAX_WAYPOINTS];
        let path = match p.motion {
            Motion::Stationary => Path::Fixed(TargetState {
                north: p.north0,
                east: p.east0,
                course: wrap(p.course0),
                ..TargetState::default()
            }),
            Motion::ConstantVelocity => Path::Line(TargetState {
                north: p.north0,
                east: p.east0,
                velocity_north: p.speed * cos0,
                velocity_east: p.speed * sin0,
                course: wrap(p.course0),
            }),
            Motion::Circle => Path::Circle(Circle {
                north0: p.north0,
                east0: p.east0,
                course0: p.course0,
                sin0,
                cos0,
                radius: p.radius,
                speed: p.speed,
                rate: p.speed / p.radius,
            }),
            Motion::Waypoints => Self::build_loop(p, &mut legs),
        };
        Trajectory { path, legs }
    }

    /// Fills `legs` with the legs of non-zero length and their cumulative lengths; returns the loop
    /// (or where it rests).
    fn build_loop(p: &MotionParams, legs: &mut [Leg; MAX_WAYPOINTS]) -> Path {
        let points = p.used_waypoints();
        let home = points.first().copied().unwrap_or(p.waypoint[0]);
        let mut count = 0;
        let mut perimeter = 0.0;
        for (k, from) in points.iter().enumerate() {
            let to = points[(k + 1) % points.len()];
            let (delta_north, delta_east) = (to.north - from.north, to.east - from.east);
            let length = delta_north.hypot(delta_east);
            if length == 0.0 {
                continue;
            }
            legs[count] = Leg {
                north: from.north,
                east: from.east,
                delta_north,
                delta_east,
                length,
                start: perimeter,
                velocity_north: p.speed * (delta_north / length),
                velocity_east: p.speed * (delta_east / length),
                // atan2 gives -pi for (-0, negative): wrap makes it pi.
                course: wrap(delta_east.atan2(delta_north)),
            };
            count += 1;
            perimeter += length;
        }
        if count == 0 || p.speed == 0.0 {
            let course = if count == 0 { wrap(p.course0) } else { legs[0].course };
            return Path::Fixed(TargetState { north: home.north, east: home.east, course, ..TargetState::default() });
        }
        Path::Loop(Loop { count, perimeter, speed: p.speed })
    }

    /// The state at tau (s) since the start of the run.
    pub fn at(&self, tau: f64) -> TargetState {
        match &self.path {
            Path::Fixed(s) => *s,
            Path::Line(s) => {
                TargetState { north: s.north + s.velocity_north * tau, east: s.east + s.velocity_east * tau, ..*s }
            }
            Path::Circle(c) => c.at(tau),
            Path::Loop(l) => l.at(&self.legs[..l.count], tau),
        }
    }
}

impl Circle {
    /// The state at tau: chi = chi0 + omega tau, p = p0 + R (sin chi - sin chi0, cos chi0 - cos chi).
    fn at(&self, tau: f64) -> TargetState {
        let chi = self.course0 + self.rate * tau;
        let (sin, cos) = chi.sin_cos();
        TargetState {
            north: self.north0 + self.radius * (sin - self.sin0),
            east: self.east0 + self.radius * (self.cos0 - cos),
            velocity_north: self.speed * cos,
            velocity_east: self.speed * sin,
            course: wrap(chi),
        }
    }
}

impl Loop {
    /// The state at tau on `legs` (non-empty).
    fn at(&self, legs: &[Leg], tau: f64) -> TargetState {
        let mut s = (self.speed * tau).rem_euclid(self.perimeter);
        if s >= self.perimeter {
            s = 0.0; // rem_euclid rounds up to P for tiny negative distances
        }
        let leg = legs.iter().rev().find(|l| l.start <= s).unwrap_or(&legs[0]);
        let f = (s - leg.start) / leg.length;
        TargetState {
            north: leg.north + f * leg.delta_north,
            east: leg.east + f * leg.delta_east,
            velocity_north: leg.velocity_north,
            velocity_east: leg.velocity_east,
            course: leg.course,
        }
    }
}

/// The state of the target of `p` at tau (s). Builds the path each call and does not validate:
/// call [`MotionParams::check`] first, or keep a [`Trajectory`] for repeated use.
pub fn state_at(p: &MotionParams, tau: f64) -> TargetState {
    Trajectory::build(p).at(tau)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, SQRT_2};

    /// Outputs are closed-form, so they differ from the exact values only by the rounding of a
    /// handful of operations on numbers of magnitude `scale`: a few ulps, ~1e-15 * scale. 1e-12 *
    /// scale leaves a margin of ~1e3 over that, while a wrong formula is off by O(scale).
    const REL: f64 = 1e-12;

    #[track_caller]
    fn assert_close(actual: f64, expected: f64, scale: f64, what: &str) {
        let tol = REL * scale;
        assert!((actual - expected).abs() <= tol, "{what}: {actual} vs {expected} (tolerance {tol:e})");
    }

    #[track_caller]
    fn assert_position(s: &TargetState, north: f64, east: f64, scale: f64, what: &str) {
        assert_close(s.north, north, scale, &format!("{what}: north"));
        assert_close(s.east, east, scale, &format!("{what}: east"));
    }

    fn speed_of(s: &TargetState) -> f64 {
        s.velocity_north.hypot(s.velocity_east)
    }

    fn trajectory(p: &MotionParams) -> Trajectory {
        Trajectory::new(p).expect("valid parameters")
    }

    fn with_waypoints(speed: f64, points: &[(f64, f64)]) -> MotionParams {
        let mut p = MotionParams { motion: Motion::Waypoints, speed, waypoints: points.len(), ..Default::default() };
        for (w, &(north, east)) in p.waypoint.iter_mut().zip(points) {
            *w = Waypoint { north, east };
        }
        p
    }

    /// The square 100 m x 100 m flown north, east, south, west from the origin at 4 m/s:
    /// corners at tau = 0, 25, 50, 75 s, period 100 s.
    fn square() -> MotionParams {
        with_waypoints(4.0, &[(0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 100.0)])
    }

    fn circle(north0: f64, east0: f64, course0: f64, speed: f64, radius: f64) -> MotionParams {
        MotionParams { motion: Motion::Circle, north0, east0, course0, speed, radius, ..Default::default() }
    }

    /// The centre of the circle from the interface's formula.
    fn centre(p: &MotionParams) -> (f64, f64) {
        let a = p.course0 + FRAC_PI_2;
        (p.north0 + p.radius * a.cos(), p.east0 + p.radius * a.sin())
    }

    #[test]
    fn codes_and_names_round_trip() {
        assert_eq!(
            Motion::CHOICES.items,
            [(0, "stationary"), (1, "constant_velocity"), (2, "circle"), (3, "waypoints")]
        );
        assert_eq!(Motion::VARIANTS.len(), Motion::CHOICES.items.len());
        for (&(code, name), &m) in Motion::CHOICES.items.iter().zip(Motion::VARIANTS) {
            assert_eq!(m.code(), code);
            assert_eq!(m.name(), name);
            assert_eq!(Motion::from_code(code), Some(m));
            assert_eq!(Motion::try_from(code), Ok(m));
        }
        assert_eq!(Motion::from_code(4), None);
        assert_eq!(Motion::from_code(-1), None);
        assert_eq!(Motion::default(), Motion::Stationary);
    }

    #[test]
    fn defaults_are_the_interface_table() {
        let p = MotionParams::default();
        assert_eq!(
            (p.motion, p.north0, p.east0, p.speed, p.course0, p.radius),
            (Motion::Stationary, 0.0, 0.0, 3.0, 0.0, 200.0)
        );
        assert_eq!(p.waypoints, 0);
        assert!(p.waypoint.iter().all(|w| *w == Waypoint { north: 0.0, east: 0.0 }));
        assert_eq!(p.check(), Ok(()));
        assert_eq!(state_at(&p, 10.0), TargetState::default());
    }

    #[test]
    fn stationary_stays_at_the_start() {
        let p = MotionParams { north0: 12.5, east0: -40.0, speed: 7.0, course0: 4.0, ..Default::default() };
        let t = trajectory(&p);
        for tau in [0.0, 0.1, 33.0, 1e4, 1e9] {
            let s = t.at(tau);
            // Exactly the parameters: nothing is computed but the wrap of the course.
            assert_eq!((s.north, s.east, s.velocity_north, s.velocity_east), (12.5, -40.0, 0.0, 0.0), "tau = {tau}");
            assert_close(s.course, 4.0 - TAU, PI, "course0 wrapped into (-pi, pi]");
        }
    }

    #[test]
    fn constant_velocity_is_a_straight_line_at_speed() {
        // 5 m/s towards (north 4, east 3): velocity (4, 3), a 3-4-5 triangle.
        let course0 = 3.0_f64.atan2(4.0);
        let p = MotionParams {
            motion: Motion::ConstantVelocity,
            north0: 10.0,
            east0: -20.0,
            speed: 5.0,
            course0,
            ..Default::default()
        };
        let t = trajectory(&p);
        assert_eq!(t.at(0.0).north, 10.0);
        assert_eq!(t.at(0.0).east, -20.0);
        for tau in [0.0, 1.0, 10.0, 123.25, 1e5] {
            let s = t.at(tau);
            assert_position(&s, 10.0 + 4.0 * tau, -20.0 + 3.0 * tau, 5.0 * tau + 20.0, &format!("tau = {tau}"));
            assert_close(s.velocity_north, 4.0, 5.0, "velocity_north");
            assert_close(s.velocity_east, 3.0, 5.0, "velocity_east");
            assert_eq!(s.course, course0);
        }
        // Due north: exact.
        let north = MotionParams { course0: 0.0, ..p };
        assert_eq!(state_at(&north, 8.0).north, 50.0);
        assert_eq!(state_at(&north, 8.0).east, -20.0);
    }

    #[test]
    fn circle_quarter_half_and_full_period() {
        // From (10, 20) heading north, R = 200 m, 4 m/s: the centre is 200 m east, (10, 220).
        let (v, r) = (4.0, 200.0);
        let p = circle(10.0, 20.0, 0.0, v, r);
        let t = trajectory(&p);
        let period = TAU * r / v;
        let scale = 2.0 * r + 20.0;
        let s0 = t.at(0.0);
        assert_eq!((s0.north, s0.east, s0.course), (10.0, 20.0, 0.0), "starts exactly at p0 on course0");
        let q = t.at(0.25 * period);
        assert_position(&q, 10.0 + r, 220.0, scale, "quarter: centre + R (1, 0)");
        assert_close(q.course, FRAC_PI_2, PI, "quarter: course0 + pi/2 (east)");
        assert_close(q.velocity_north, 0.0, v, "quarter: velocity_north");
        assert_close(q.velocity_east, v, v, "quarter: velocity_east");
        let h = t.at(0.5 * period);
        assert_position(&h, 10.0, 20.0 + 2.0 * r, scale, "half: centre + R (0, 1)");
        assert_close(h.course.abs(), PI, PI, "half: heading south");
        let f = t.at(period);
        assert_position(&f, 10.0, 20.0, scale, "full period: back at the start");
        assert_close(f.course, 0.0, PI, "full period: course0 again");
        let f3 = t.at(3.0 * period);
        assert_position(&f3, 10.0, 20.0, scale, "three periods");
    }

    #[test]
    fn circle_geometry_for_any_course() {
        let (v, r) = (7.5, 120.0);
        let p = circle(-30.0, 45.0, 2.5, v, r);
        let (cn, ce) = centre(&p);
        let t = trajectory(&p);
        let scale = r + 50.0;
        let quarter = t.at(FRAC_PI_2 * r / v);
        // After a quarter turn the course is chi0 + pi/2 and the point is c + R (sin chi, -cos chi).
        let chi = 2.5 + FRAC_PI_2;
        assert_position(&quarter, cn + r * chi.sin(), ce - r * chi.cos(), scale, "quarter");
        assert_close(wrap(quarter.course - chi), 0.0, PI, "quarter course");
        let mut previous = t.at(0.0);
        for i in 1..=400 {
            let tau = 0.37 * f64::from(i);
            let s = t.at(tau);
            let (dn, de) = (s.north - cn, s.east - ce);
            assert_close(dn.hypot(de), r, scale, &format!("distance to the centre at tau = {tau}"));
            assert_close(speed_of(&s), v, v, "|v| = speed");
            // Tangent: (p - c) . v = 0, scaled by R V.
            assert_close(dn * s.velocity_north + de * s.velocity_east, 0.0, scale * v, "velocity tangent");
            // Clockwise seen from above: (p - c) x v = +R V in (north, east) coordinates.
            assert_close(dn * s.velocity_east - de * s.velocity_north, r * v, scale * v, "clockwise");
            let direction = s.velocity_east.atan2(s.velocity_north);
            assert_close(wrap(s.course - direction), 0.0, PI, "course = direction of v");
            // The course increases by omega * 0.37 s per sample.
            assert_close(wrap(s.course - previous.course), v / r * 0.37, PI, "course increases at V/R");
            previous = s;
        }
    }

    #[test]
    fn circle_turns_right() {
        // Heading north from the origin, a right turn moves the target east.
        let p = circle(0.0, 0.0, 0.0, 3.0, 200.0);
        assert_close(centre(&p).0, 0.0, 200.0, "centre abeam the start");
        assert_close(centre(&p).1, 200.0, 200.0, "centre due east");
        let s = state_at(&p, 10.0);
        assert!(s.east > 0.0 && s.north > 0.0 && s.course > 0.0, "{s:?}");
    }

    #[test]
    fn circle_at_speed_zero_stays() {
        let p = circle(5.0, 6.0, 1.0, 0.0, 50.0);
        let s = state_at(&p, 1e6);
        assert_eq!((s.north, s.east, s.velocity_north, s.velocity_east, s.course), (5.0, 6.0, 0.0, 0.0, 1.0));
    }

    #[test]
    fn square_loop_corners_mid_legs_speed_and_courses() {
        let t = trajectory(&square());
        let corners = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 100.0)];
        // Courses of the legs north, east, south, west; the leg that starts at a corner is reported there.
        let courses = [0.0, FRAC_PI_2, PI, -FRAC_PI_2];
        let velocities = [(4.0, 0.0), (0.0, 4.0), (-4.0, 0.0), (0.0, -4.0)];
        for k in 0..4 {
            let at_corner = t.at(25.0 * k as f64);
            assert_position(&at_corner, corners[k].0, corners[k].1, 100.0, &format!("corner {}", k + 1));
            let next = corners[(k + 1) % 4];
            let mid = t.at(25.0 * k as f64 + 12.5);
            let (mn, me) = (0.5 * (corners[k].0 + next.0), 0.5 * (corners[k].1 + next.1));
            assert_position(&mid, mn, me, 100.0, &format!("middle of leg {}", k + 1));
            for s in [at_corner, mid, t.at(25.0 * k as f64 + 24.9)] {
                assert_close(s.course, courses[k], PI, &format!("course of leg {}", k + 1));
                assert_close(s.velocity_north, velocities[k].0, 4.0, "velocity_north");
                assert_close(s.velocity_east, velocities[k].1, 4.0, "velocity_east");
                assert_close(speed_of(&s), 4.0, 4.0, "|v| = speed");
            }
        }
        assert_eq!(t.at(50.0).course, PI, "south is pi, not -pi");
        assert_position(&t.at(100.0), 0.0, 0.0, 100.0, "one period: back at waypoint[1]");
        assert_eq!(t.at(100.0).course, 0.0);
        // (-4e-20).rem_euclid(400) rounds to 400 = P itself: still waypoint[1] on the first leg.
        assert_eq!(t.at(-1e-20), t.at(0.0));
        // Negative tau runs the loop backwards in time: 12.5 s before the start is mid leg 4.
        assert_position(&t.at(-12.5), 0.0, 50.0, 100.0, "tau = -12.5");
    }

    #[test]
    fn loop_starts_at_waypoint_one_not_at_the_start_position() {
        let p = MotionParams { north0: 500.0, east0: 500.0, ..with_waypoints(2.0, &[(7.0, 8.0), (7.0, 48.0)]) };
        let t = trajectory(&p);
        assert_eq!((t.at(0.0).north, t.at(0.0).east), (7.0, 8.0));
        // Two waypoints: out and back, 80 m, 40 s.
        assert_position(&t.at(10.0), 7.0, 28.0, 50.0, "out");
        assert_position(&t.at(30.0), 7.0, 28.0, 50.0, "back");
        assert_close(t.at(30.0).course, -FRAC_PI_2, PI, "back: west");
    }

    #[test]
    fn loop_is_periodic() {
        // An irregular loop with a diagonal leg, P = 60 + 80 + 100 = 240 m (3-4-5 triangle), V = 3.
        let p = with_waypoints(3.0, &[(0.0, 0.0), (60.0, 0.0), (60.0, 80.0)]);
        let t = trajectory(&p);
        let period = 240.0 / 3.0;
        for i in 0..200 {
            let tau = 0.413 * f64::from(i);
            let (a, b, c) = (t.at(tau), t.at(tau + period), t.at(tau + 7.0 * period));
            for other in [b, c] {
                assert_position(&other, a.north, a.east, 100.0, &format!("tau = {tau}"));
                assert_close(other.velocity_north, a.velocity_north, 3.0, "velocity_north");
                assert_close(other.velocity_east, a.velocity_east, 3.0, "velocity_east");
            }
            assert_close(speed_of(&a), 3.0, 3.0, &format!("|v| = speed at tau = {tau}"));
        }
        // Diagonal leg back from (60, 80) to the origin: velocity -3 (0.6, 0.8), at tau = 140/3 + 50/3.
        let s = t.at(190.0 / 3.0);
        assert_position(&s, 30.0, 40.0, 100.0, "middle of the diagonal");
        assert_close(s.velocity_north, -1.8, 3.0, "diagonal velocity_north");
        assert_close(s.velocity_east, -2.4, 3.0, "diagonal velocity_east");
        assert_close(s.course, (-0.8_f64).atan2(-0.6), PI, "diagonal course");
    }

    #[test]
    fn zero_length_legs_are_skipped() {
        // A -> A (skipped) -> B -> C -> C (skipped) -> back to A, where A = waypoint[1]:
        // the loop is the triangle A B C with P = 100 + 100 + 100 sqrt 2.
        let p = with_waypoints(5.0, &[(0.0, 0.0), (0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (100.0, 100.0)]);
        let t = trajectory(&p);
        match t.path {
            Path::Loop(l) => {
                assert_eq!(l.count, 3);
                assert_close(l.perimeter, 200.0 + 100.0 * SQRT_2, 400.0, "perimeter");
            }
            other => panic!("expected a loop, got {other:?}"),
        }
        assert_position(&t.at(10.0), 50.0, 0.0, 100.0, "first leg (A -> B)");
        assert_close(t.at(0.0).course, 0.0, PI, "at waypoint[1] the first non-zero leg's course");
        assert_position(&t.at(30.0), 100.0, 50.0, 100.0, "B -> C");
        let diagonal = t.at(40.0 + 10.0 * SQRT_2);
        assert_position(&diagonal, 50.0, 50.0, 100.0, "middle of C -> A");
        assert_close(diagonal.course, -0.75 * PI, PI, "C -> A heads south-west");
        assert_close(speed_of(&diagonal), 5.0, 5.0, "|v| = speed on the diagonal");
        // The closing leg last -> first has zero length when they coincide.
        let closed = with_waypoints(2.0, &[(0.0, 0.0), (100.0, 0.0), (0.0, -0.0), (0.0, 0.0)]);
        let c = trajectory(&closed);
        assert_position(&c.at(75.0), 50.0, 0.0, 100.0, "coming back");
        // delta_east = -0 - 0 = -0 on the way back: atan2 would say -pi.
        assert_eq!(c.at(75.0).course, PI);
        assert_position(&c.at(100.0), 0.0, 0.0, 100.0, "period 200 m / 2 m/s");
    }

    #[test]
    fn loop_that_cannot_move_stays_at_waypoint_one() {
        // Zero perimeter: all points equal; course0 (wrapped) since no leg has a direction.
        let still = MotionParams { course0: -4.0, ..with_waypoints(3.0, &[(5.0, 5.0), (5.0, 5.0), (5.0, 5.0)]) };
        let s = trajectory(&still).at(77.0);
        assert_eq!((s.north, s.east, s.velocity_north, s.velocity_east), (5.0, 5.0, 0.0, 0.0));
        assert_close(s.course, TAU - 4.0, PI, "course0 wrapped");
        // Speed 0: the course of the first non-zero leg (waypoint[2] -> waypoint[3], east).
        let parked = with_waypoints(0.0, &[(5.0, 5.0), (5.0, 5.0), (5.0, 10.0)]);
        let s = trajectory(&parked).at(77.0);
        assert_eq!((s.north, s.east, s.velocity_north, s.velocity_east), (5.0, 5.0, 0.0, 0.0));
        assert_close(s.course, FRAC_PI_2, PI, "first non-zero leg heads east");
    }

    #[test]
    fn large_tau_stays_on_the_circle_without_drift() {
        let (v, r) = (4.0, 200.0);
        let p = circle(10.0, 20.0, 0.3, v, r);
        let (cn, ce) = centre(&p);
        let t = trajectory(&p);
        let period = TAU * r / v;
        for tau in [1e9, 1e9 + 0.123, 3.3e9] {
            let s = t.at(tau);
            let (dn, de) = (s.north - cn, s.east - ce);
            assert!((dn.hypot(de) - r).abs() <= 1e-9 * r, "tau = {tau}: distance {}", dn.hypot(de));
            assert!((speed_of(&s) - v).abs() <= 1e-9 * v, "tau = {tau}: |v|");
            assert!((dn * s.velocity_north + de * s.velocity_east).abs() <= 1e-9 * r * v, "tau = {tau}: tangent");
            // No drift: the same point as tau reduced by whole periods. tau itself is known only to
            // ulp(tau) ~ tau eps (V tau eps along the circle), omega tau to ~ omega tau eps
            // (R omega tau eps = V tau eps); 4x the sum covers both and the reduction's rounding.
            let reduced = tau - (tau / period).floor() * period;
            let tol = 4.0 * 2.0 * v * tau * f64::EPSILON;
            let e = t.at(reduced);
            assert!((s.north - e.north).abs() <= tol && (s.east - e.east).abs() <= tol, "tau = {tau}: {s:?} vs {e:?}");
        }
    }

    #[test]
    fn large_tau_stays_on_the_loop() {
        let t = trajectory(&square());
        // 4 (1e9 + 12.5) = 4e9 + 50 and 4e9 + 150 are exact; 4e9 is 1e7 whole loops.
        assert_position(&t.at(1e9 + 12.5), 50.0, 0.0, 100.0, "middle of leg 1");
        assert_position(&t.at(1e9 + 37.5), 100.0, 50.0, 100.0, "middle of leg 2");
        for tau in [1e9 + 0.3, 1e9 + 31.7, 1e9 + 66.6, 1e9 + 88.8] {
            let s = t.at(tau);
            // On the square: one coordinate is 0 or 100 (to rounding) and the other within [0, 100].
            let on_side =
                |x: f64, y: f64| (x.abs() <= 1e-9 || (x - 100.0).abs() <= 1e-9) && (-1e-9..=100.0 + 1e-9).contains(&y);
            assert!(on_side(s.north, s.east) || on_side(s.east, s.north), "tau = {tau}: {s:?}");
            assert_close(speed_of(&s), 4.0, 4.0, "|v| = speed");
            // Same point as 1e7 periods earlier, to the ulp of tau (~1.2e-7 s, 4.8e-7 m along the loop).
            let e = t.at(tau - 1e9);
            let tol = 4.0 * 4.0 * tau * f64::EPSILON;
            assert!((s.north - e.north).abs() <= tol && (s.east - e.east).abs() <= tol, "tau = {tau}: {s:?} vs {e:?}");
        }
    }

    /// Central difference (p(tau + d) - p(tau - d)) / 2d against the reported velocity.
    ///
    /// Truncation: p(tau +- d) = p +- d v + d^2/2 a +- d^3/6 p''' + ..., so the difference is
    /// v + d^2/6 p''' + O(d^4). On lines and legs p''' = 0. On the circle it is exact in closed form:
    /// R (sin(chi + omega d) - sin(chi - omega d)) / 2d = v sin(omega d) / (omega d), so the error is
    /// V (1 - sin(x)/x) <= V x^2 / 6 with x = omega d, i.e. d^2 (V^2 / R) (V / R) / 6
    /// (|p'''| = V omega^2 = acceleration V^2/R times omega).
    /// Rounding: each position carries ~4 eps M for a magnitude M, the difference ~8 eps M, divided by
    /// 2d gives 4 eps M / d; and the step actually taken, (tau + d) - (tau - d), differs from 2d by
    /// ~2 ulp(tau), a relative error 2 eps tau / 2d, i.e. eps V tau / d. We allow 4x the rounding sum.
    fn derivative_tolerance(v: f64, rate: f64, d: f64, magnitude: f64, tau: f64) -> f64 {
        let x = rate * d;
        v * x * x / 6.0 + 4.0 * (4.0 * magnitude + v * tau) * f64::EPSILON / d
    }

    #[track_caller]
    fn check_derivative(t: &Trajectory, tau: f64, d: f64, tol: f64, what: &str) {
        let (a, b, s) = (t.at(tau - d), t.at(tau + d), t.at(tau));
        let fd = ((b.north - a.north) / (2.0 * d), (b.east - a.east) / (2.0 * d));
        assert!(
            (fd.0 - s.velocity_north).abs() <= tol && (fd.1 - s.velocity_east).abs() <= tol,
            "{what} at tau = {tau}: difference quotient {fd:?} vs velocity ({}, {}), tolerance {tol:e}",
            s.velocity_north,
            s.velocity_east
        );
    }

    #[test]
    fn central_difference_matches_the_velocity() {
        let d = 1e-2;
        // Stationary: both are exactly zero.
        let still = trajectory(&MotionParams { north0: 3.0, ..Default::default() });
        check_derivative(&still, 5.0, d, 0.0, "stationary");
        // Straight line: only rounding.
        let line = trajectory(&MotionParams {
            motion: Motion::ConstantVelocity,
            speed: 6.0,
            course0: 1.1,
            ..Default::default()
        });
        for tau in [0.5, 10.0, 500.0] {
            check_derivative(&line, tau, d, derivative_tolerance(6.0, 0.0, d, 6.0 * tau, tau), "line");
        }
        // A tight, fast circle so that the truncation error is visible: omega = 0.5 rad/s,
        // V x^2 / 6 = 10 * (5e-3)^2 / 6 = 4.2e-5 m/s, far above the rounding (~1e-11 m/s).
        let (v, r) = (10.0, 20.0);
        let c = trajectory(&circle(40.0, -30.0, -2.0, v, r));
        for i in 0..50 {
            let tau = 0.77 * f64::from(i) + 0.1;
            let tol = derivative_tolerance(v, v / r, d, 100.0, tau);
            check_derivative(&c, tau, d, tol, "circle");
            // The error is the predicted one, not just below it: |fd| = V sin(x)/x.
            let (a, b) = (c.at(tau - d), c.at(tau + d));
            let fd = (b.north - a.north).hypot(b.east - a.east) / (2.0 * d);
            let x: f64 = v / r * d;
            assert!((fd - v * x.sin() / x).abs() <= 1e-3 * v * x * x / 6.0, "circle |fd| = {fd}");
        }
        // Loop: only rounding, at times at least V d away from the corners (every 25 s).
        let sq = trajectory(&square());
        for i in 0..40 {
            let tau = 2.5 * f64::from(i) + 1.3;
            check_derivative(&sq, tau, d, derivative_tolerance(4.0, 0.0, d, 100.0, tau), "square");
        }
    }

    #[test]
    fn courses_are_wrapped() {
        let cases = [
            circle(0.0, 0.0, 100.0, 9.0, 30.0),
            MotionParams { motion: Motion::ConstantVelocity, course0: -7.0, ..Default::default() },
            MotionParams { course0: PI, ..Default::default() },
            MotionParams { course0: -PI, ..Default::default() },
            square(),
        ];
        for p in &cases {
            let t = trajectory(p);
            for i in 0..300 {
                let c = t.at(0.731 * f64::from(i)).course;
                assert!(c > -PI && c <= PI, "{:?}: course {c}", p.motion);
            }
        }
        assert_eq!(wrap(-PI), PI);
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-1e-20), 0.0);
    }

    #[test]
    fn state_at_agrees_with_the_trajectory() {
        for p in [circle(1.0, 2.0, 0.5, 3.0, 40.0), square(), MotionParams::default()] {
            let t = trajectory(&p);
            for tau in [0.0, 1.5, 99.0] {
                assert_eq!(state_at(&p, tau), t.at(tau));
            }
        }
    }

    #[test]
    fn validation_names_the_variable_and_the_rule() {
        let d = MotionParams::default;
        let message = |p: MotionParams| p.check().expect_err("must be rejected").to_string();
        assert_eq!(message(MotionParams { speed: -1.0, ..d() }), "speed = -1 must be >= 0");
        assert_eq!(message(MotionParams { speed: f64::NAN, ..d() }), "speed = NaN must be finite");
        assert_eq!(message(MotionParams { speed: f64::INFINITY, ..d() }), "speed = inf must be finite");
        assert_eq!(message(MotionParams { radius: -3.0, ..d() }), "radius = -3 must be > 0");
        assert_eq!(message(MotionParams { radius: 0.0, ..d() }), "radius = 0 must be > 0");
        assert_eq!(message(MotionParams { radius: f64::INFINITY, ..d() }), "radius = inf must be finite");
        assert_eq!(message(MotionParams { north0: f64::NAN, ..d() }), "north0 = NaN must be finite");
        assert_eq!(message(MotionParams { east0: f64::NEG_INFINITY, ..d() }), "east0 = -inf must be finite");
        assert_eq!(message(MotionParams { course0: f64::INFINITY, ..d() }), "course0 = inf must be finite");
        let mut p = d();
        p.waypoint[7].east = f64::NAN;
        assert_eq!(message(p), "waypoint[8].east = NaN must be finite", "unused waypoints are checked too");
        let mut p = d();
        p.waypoint[0].north = f64::INFINITY;
        assert_eq!(message(p), "waypoint[1].north = inf must be finite");
        assert_eq!(message(MotionParams { waypoints: 9, ..d() }), "waypoints = 9 must lie in 0..=8");
        assert_eq!(
            message(MotionParams { motion: Motion::Waypoints, waypoints: 1, ..d() }),
            "waypoints = 1: motion = waypoints needs waypoints >= 2"
        );
        assert_eq!(
            message(MotionParams { motion: Motion::Waypoints, waypoints: 0, ..d() }),
            "waypoints = 0: motion = waypoints needs waypoints >= 2"
        );
        // Accepted: the boundaries of each rule.
        for ok in [
            MotionParams { speed: 0.0, ..d() },
            MotionParams { radius: 1e-6, ..d() },
            MotionParams { waypoints: 8, ..d() },
            MotionParams { waypoints: 1, ..d() },
            MotionParams { motion: Motion::Waypoints, waypoints: 2, ..d() },
        ] {
            assert_eq!(ok.check(), Ok(()), "{ok:?}");
        }
        assert_eq!(Trajectory::new(&MotionParams { radius: -3.0, ..d() }), Err(MotionError::NonPositiveRadius(-3.0)));
    }

    #[test]
    fn integer_parameters_from_the_fmu() {
        assert_eq!(waypoint_count(0), Ok(0));
        assert_eq!(waypoint_count(8), Ok(8));
        assert_eq!(waypoint_count(9).unwrap_err().to_string(), "waypoints = 9 must lie in 0..=8");
        assert_eq!(waypoint_count(-1).unwrap_err().to_string(), "waypoints = -1 must lie in 0..=8");
        assert_eq!(
            Motion::try_from(7).unwrap_err().to_string(),
            "motion = 7 is not a motion code (0 stationary, 1 constant_velocity, 2 circle, 3 waypoints)"
        );
    }

    #[test]
    fn unchecked_parameters_never_panic() {
        let mut p = MotionParams { motion: Motion::Waypoints, waypoints: 100, ..square() };
        let _ = state_at(&p, 3.0);
        p.waypoints = 0;
        assert_eq!(state_at(&p, 3.0), TargetState::default());
        let _ = state_at(&circle(0.0, 0.0, 0.0, 3.0, 0.0), 1.0);
    }
}
