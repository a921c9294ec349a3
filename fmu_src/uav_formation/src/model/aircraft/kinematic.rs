//! Kinematic guidance model (Beard & McLain, Small Unmanned Aircraft, ch. 9; model.md 5.1).
//!
//! States: north, east, altitude, airspeed V and heading chi (the direction of the air-relative
//! velocity). The airspeed and altitude follow their commands as first-order systems (eq.
//! 9.19-9.20 form); the heading follows the commanded air-relative heading psi_c as a first-order
//! law plus the guidance's heading-rate feed-forward, limited by the bank angle (coordinated turn,
//! chi_dot = g tan(phi) / V, eq. 9.14). Tracking the heading, not the ground course, is what the
//! state can do exactly in wind: chi is air-relative (docs/guidance.md).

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
    /// Heading response b_chi (1/s): chi' = b_chi wrap(psi_c - chi) + feed-forward.
    pub b_heading: f64,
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
            b_heading: 1.0,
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
    /// Heading chi (rad): the direction of the air-relative velocity; the course when there is
    /// no wind.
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

    /// Heading rate: first-order tracking of the commanded air-relative heading plus its rate
    /// feed-forward (along the orbit, and from this model's own airspeed rate), bank-angle limited.
    fn heading_rate(&self, x: &KinematicState, cmd: &Commands) -> f64 {
        let limit = GRAVITY * self.max_roll.tan() / x.airspeed.max(1.0); // chi_dot = g tan(phi)/V
        let feed_forward = cmd.heading_per_airspeed * self.airspeed_rate(x, cmd);
        (self.b_heading * wrap(cmd.heading - x.chi) + cmd.heading_rate + feed_forward).clamp(-limit, limit)
    }

    /// V' = b_Va (V_c - V).
    fn airspeed_rate(&self, x: &KinematicState, cmd: &Commands) -> f64 {
        self.b_airspeed * (cmd.airspeed - x.airspeed)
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
            north: vn,                                     // n' = V cos chi + w_n
            east: ve,                                      // e' = V sin chi + w_e
            altitude: self.climb_rate(x, cmd) - wind.down, // h' = -p_d'
            airspeed: self.airspeed_rate(x, cmd),          // V' = b_Va (V_c - V)
            chi: self.heading_rate(x, cmd),
        }
    }

    fn kinematics(&self, x: &KinematicState, wind: &Wind) -> Kinematics {
        let (vn, ve) = Self::ground_velocity(x, wind);
        let (an, ae) = (x.airspeed * x.chi.cos(), x.airspeed * x.chi.sin());
        Kinematics {
            north: x.north,
            east: x.east,
            altitude: x.altitude,
            course: ve.atan2(vn),
            airspeed: x.airspeed,
            groundspeed: vn.hypot(ve),
            // From the components, as the course is: without wind both pairs are the same numbers.
            air_heading: ae.atan2(an),
            horizontal_airspeed: an.hypot(ae),
        }
    }

    /// Roll is the coordinated-turn bank angle atan(V chi'/g); pitch the flight-path angle;
    /// heading is chi; the kinematic model has no actuators, so throttle, elevator and aileron are 0.
    fn report(&self, x: &KinematicState, cmd: &Commands, wind: &Wind) -> AircraftReport {
        let k = self.kinematics(x, wind);
        let chi_dot = self.heading_rate(x, cmd);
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

    /// Steady orbit of one aircraft under the vector field: with the turn-rate feed-forward the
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
            // Still air: heading = course, both rates lambda V / rho.
            let rate = s.airspeed / rho;
            Commands { heading_rate: rate, course_rate: rate, ..Commands::level(v, chi_c, 100.0) }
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
