//! Kinematic guidance model (Beard & McLain, Small Unmanned Aircraft, ch. 9; model.md 5.1).
//!
//! States: north, east, altitude, airspeed V and course chi. The airspeed and altitude follow
//! their commands as first-order systems (eq. 9.19-9.20 form); the course follows a first-order
//! law plus the orbit's turn-rate feed-forward, limited by the bank angle (coordinated turn,
//! chi_dot = g tan(phi) / V, eq. 9.14).

use super::{Aircraft, AircraftReport, Commands, GustNoise, Kinematics, Wind};
use crate::model::angles::wrap;
use crate::model::integrator::StateVector;
use crate::model::params::InitialCondition;
use serde::{Deserialize, Serialize};

/// Standard gravity (m/s^2).
pub const GRAVITY: f64 = 9.80665;

/// Response constants of the kinematic model (our choices; model.md leaves them open).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KinematicAircraft {
    /// Airspeed response b_Va (1/s): V' = b_Va (V_c - V).
    pub b_airspeed: f64,
    /// Course response b_chi (1/s): chi' = b_chi wrap(chi_c - chi) + feed-forward.
    pub b_course: f64,
    /// Altitude response b_h (1/s): h' = b_h (h_c - h), limited to +-`max_climb_rate`.
    pub b_altitude: f64,
    pub max_climb_rate: f64,
    /// Bank-angle limit (rad) that bounds the turn rate.
    pub max_roll: f64,
}

impl Default for KinematicAircraft {
    fn default() -> Self {
        KinematicAircraft {
            b_airspeed: 1.0,
            b_course: 1.0,
            b_altitude: 0.5,
            max_climb_rate: 2.5,
            max_roll: 45f64.to_radians(),
        }
    }
}

/// The kinematic model's state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KinematicState {
    pub north: f64,
    pub east: f64,
    pub altitude: f64,
    /// Airspeed V (m/s).
    pub airspeed: f64,
    /// Direction of the air-relative velocity chi (rad); the course when there is no wind.
    pub chi: f64,
}

impl StateVector for KinematicState {
    fn add_scaled(&self, h: f64, r: &Self) -> Self {
        KinematicState {
            north: self.north + h * r.north,
            east: self.east + h * r.east,
            altitude: self.altitude + h * r.altitude,
            airspeed: self.airspeed + h * r.airspeed,
            chi: self.chi + h * r.chi,
        }
    }
}

impl KinematicAircraft {
    /// Ground velocity (north, east) = V (cos chi, sin chi) + wind (model.md 5.1).
    fn ground_velocity(x: &KinematicState, wind: &Wind) -> (f64, f64) {
        (x.airspeed * x.chi.cos() + wind.north, x.airspeed * x.chi.sin() + wind.east)
    }

    /// Commanded course rate: first-order tracking plus feed-forward, bank-angle limited.
    fn course_rate(&self, x: &KinematicState, cmd: &Commands, wind: &Wind) -> f64 {
        let (vn, ve) = Self::ground_velocity(x, wind);
        let groundspeed = vn.hypot(ve);
        let limit = GRAVITY * self.max_roll.tan() / x.airspeed.max(1.0); // chi_dot = g tan(phi)/V
        (self.b_course * wrap(cmd.course - x.chi) + cmd.curvature * groundspeed).clamp(-limit, limit)
    }

    fn climb_rate(&self, x: &KinematicState, cmd: &Commands) -> f64 {
        (self.b_altitude * (cmd.altitude - x.altitude)).clamp(-self.max_climb_rate, self.max_climb_rate)
    }
}

impl Aircraft for KinematicAircraft {
    type State = KinematicState;

    fn initial_state(&self, init: &InitialCondition, airspeed: f64, _wind: &Wind) -> KinematicState {
        KinematicState { north: init.north, east: init.east, altitude: init.altitude, airspeed, chi: init.course }
    }

    fn derivative(&self, x: &KinematicState, cmd: &Commands, wind: &Wind, _noise: &GustNoise) -> KinematicState {
        let (vn, ve) = Self::ground_velocity(x, wind);
        KinematicState {
            north: vn,                                               // n' = V cos chi + w_n
            east: ve,                                                // e' = V sin chi + w_e
            altitude: self.climb_rate(x, cmd) - wind.down,           // h' = -p_d'
            airspeed: self.b_airspeed * (cmd.airspeed - x.airspeed), // V' = b_Va (V_c - V)
            chi: self.course_rate(x, cmd, wind),
        }
    }

    fn kinematics(&self, x: &KinematicState, wind: &Wind) -> Kinematics {
        let (vn, ve) = Self::ground_velocity(x, wind);
        Kinematics {
            north: x.north,
            east: x.east,
            altitude: x.altitude,
            course: ve.atan2(vn),
            airspeed: x.airspeed,
            groundspeed: vn.hypot(ve),
        }
    }

    /// Roll is the coordinated-turn bank angle atan(V chi'/g); pitch the flight-path angle;
    /// heading is chi; the kinematic model has no actuators, so throttle, elevator and aileron are 0.
    fn report(&self, x: &KinematicState, cmd: &Commands, wind: &Wind) -> AircraftReport {
        let k = self.kinematics(x, wind);
        let chi_dot = self.course_rate(x, cmd, wind);
        let climb = self.climb_rate(x, cmd);
        AircraftReport {
            motion: k,
            roll: (x.airspeed * chi_dot / GRAVITY).atan(),
            pitch: (climb / x.airspeed.max(1.0)).clamp(-1.0, 1.0).asin(),
            heading: wrap(x.chi),
            throttle: 0.0,
            elevator: 0.0,
            aileron: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::integrator::rk4_step;

    /// Steady orbit of one aircraft under the vector field: with the curvature feed-forward the
    /// equilibrium radius is exactly rho (V/d - V/rho = b_chi atan(k (d - rho)/rho) has d = rho).
    #[test]
    fn steady_orbit_radius_is_rho() {
        let ac = KinematicAircraft::default();
        let (rho, k_orbit, v) = (100.0, 4.0, 12.0);
        let mut x = ac.initial_state(
            &InitialCondition { north: -250.0, east: 0.0, altitude: 100.0, course: 0.0 },
            v,
            &Wind::default(),
        );
        let wind = Wind::default();
        let mut max_dev: f64 = 0.0;
        // The commands are evaluated inside every RK4 stage, as the formation does: holding them
        // over a step would add a lag of V h / (2 rho) to the course error and move the radius.
        let commands = |s: &KinematicState| {
            let (d, phi) = (s.north.hypot(s.east), s.east.atan2(s.north));
            let chi_c = crate::model::angles::unwrap_near(
                phi + std::f64::consts::FRAC_PI_2 + (k_orbit * (d - rho) / rho).atan(),
                s.chi,
            );
            Commands { airspeed: v, course: chi_c, altitude: 100.0, curvature: 1.0 / rho }
        };
        for step in 0..60_000 {
            x = rk4_step(&x, 0.01, |s| ac.derivative(s, &commands(s), &wind, &GustNoise::ZERO));
            if step > 30_000 {
                max_dev = max_dev.max((x.north.hypot(x.east) - rho).abs() / rho);
            }
        }
        assert!(max_dev < 1e-6, "relative radius deviation {max_dev}");
    }
}
