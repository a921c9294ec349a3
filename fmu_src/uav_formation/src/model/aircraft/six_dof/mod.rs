//! Full nonlinear 6-DOF fixed-wing aircraft (Beard & McLain, Small Unmanned Aircraft, 2012,
//! chs. 3-6; model.md section 5.2): the Zagi flying wing's 12-state rigid body under gravity,
//! aerodynamics and propeller thrust in a steady wind, flown by a successive-loop-closure
//! autopilot whose gains come from the transfer-function coefficients at trim.
//! docs/six_dof.md collects the equations, choices and measured numbers.

pub mod air_data;
pub mod airframe;
pub mod augmentation;
pub mod autopilot;
pub mod forces;
pub mod gains;
pub mod gusts;
pub mod linearization;
pub mod rigid_body;
pub mod transfer_functions;
pub mod trim;

use super::{Aircraft, AircraftReport, Commands, GustNoise, Kinematics, Wind};
use crate::model::angles::wrap;
use crate::model::guidance::Steering;
use crate::model::integrator::StateVector;
use crate::model::params::{GustIntensity, InitialCondition};
use air_data::AirData;
use airframe::Airframe;
use autopilot::{Autopilot, AutopilotOutput, AutopilotState};
use forces::{AeroConstants, ForceSwitches, forces_moments_in};
use gains::{AutopilotDesign, Gains};
use gusts::{Dryden, GustState};
use nalgebra::Vector3;
use rigid_body::{MassProperties, RigidBodyState};
use serde::{Deserialize, Serialize};
use transfer_functions::TransferFunctions;
use trim::{TrimError, heading_for_course, level_state, trim};

/// The 6-DOF aircraft: airframe, mass properties and the autopilot designed at `design_airspeed`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SixDofAircraft {
    pub airframe: Airframe,
    pub mass: MassProperties,
    /// The aerodynamics' constants of `airframe`.
    pub aero: AeroConstants,
    pub forces: ForceSwitches,
    pub transfer_functions: TransferFunctions,
    pub autopilot: Autopilot,
    /// Dryden gusts (section 4.4), None = off.
    pub gusts: Option<Dryden>,
}

/// The 6-DOF aircraft's state: the 12 rigid-body states, the autopilot's integrators and the
/// Dryden gust filters (all zero and constant when gusts are off).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SixDofState {
    pub body: RigidBodyState,
    pub autopilot: AutopilotState,
    pub gusts: GustState,
}

impl StateVector for SixDofState {
    #[inline]
    fn add_scaled(&self, h: f64, r: &Self) -> Self {
        SixDofState {
            body: self.body.add_scaled(h, &r.body),
            autopilot: self.autopilot.add_scaled(h, &r.autopilot),
            gusts: self.gusts.add_scaled(h, &r.gusts),
        }
    }
}

fn wind_vector(w: &Wind) -> Vector3<f64> {
    Vector3::new(w.north, w.east, w.down)
}

impl SixDofAircraft {
    /// Trims `airframe` at `design_airspeed`, takes the transfer functions there and designs the
    /// autopilot gains from them (ch. 5-6).
    pub fn new(airframe: Airframe, design: AutopilotDesign, design_airspeed: f64) -> Result<Self, TrimError> {
        let t = trim(&airframe, design_airspeed)?;
        let tf = TransferFunctions::at_trim(&airframe, &t);
        // Without wind V_g = V_a; the course gains use the design airspeed.
        let gains = Gains::design(&tf, &design, design_airspeed);
        let mut ac = SixDofAircraft {
            airframe,
            mass: MassProperties::of(&airframe),
            aero: AeroConstants::of(&airframe),
            forces: ForceSwitches::default(),
            transfer_functions: tf,
            autopilot: Autopilot { design, gains, trim: t },
            gusts: None,
        };
        let (k_beta, k_r, _) = augmentation::design(&ac);
        ac.autopilot.gains.k_sideslip = k_beta;
        ac.autopilot.gains.k_yaw_rate = k_r;
        Ok(ac)
    }

    /// The Zagi with the default autopilot design, trimmed at `airspeed`.
    pub fn zagi(airspeed: f64) -> Result<Self, TrimError> {
        Self::new(Airframe::zagi(), AutopilotDesign::default(), airspeed)
    }

    /// The same aircraft in Dryden gusts of `intensity` (table 4.1), with V_a in the filters' time
    /// constants = the design (trim) airspeed.
    pub fn with_gusts(mut self, intensity: GustIntensity) -> Self {
        self.gusts = Dryden::of(intensity, self.autopilot.trim.airspeed);
        self
    }

    /// The gust velocity in body axes (exact zeros when gusts are off).
    pub fn gust_velocity(&self, x: &SixDofState) -> Vector3<f64> {
        self.gusts.map_or_else(Vector3::zeros, |d| d.velocity(&x.gusts))
    }

    /// Air data in the steady wind plus the gust; the pitot and the airframe see the same air.
    fn air_data(&self, x: &SixDofState, wind: &Wind) -> AirData {
        AirData::new(&x.body, &wind_vector(wind), &self.gust_velocity(x))
    }

    /// The autopilot's outputs at state `x`.
    pub fn autopilot_output(&self, x: &SixDofState, cmd: &Commands, wind: &Wind) -> AutopilotOutput {
        let air = self.air_data(x, wind);
        let (course, vg) = x.body.course_and_groundspeed();
        self.autopilot.control(&x.body, &air, cmd, course, vg, &x.autopilot)
    }
}

impl Aircraft for SixDofAircraft {
    type State = SixDofState;
    type Frame = rigid_body::Frame;
    const STEERING: Steering = Steering::Course;

    /// Trimmed wings-level flight at `airspeed` (air-relative, level), heading chosen so that the
    /// ground course is `init.course` in the steady horizontal wind; integrators set so that the
    /// closed loop is in equilibrium for commands equal to this flight condition.
    fn initial_state(&self, init: &InitialCondition, airspeed: f64, wind: &Wind) -> SixDofState {
        let t = if airspeed == self.autopilot.trim.airspeed {
            self.autopilot.trim
        } else {
            trim(&self.airframe, airspeed).unwrap_or(self.autopilot.trim)
        };
        let w = wind_vector(wind);
        let va_horizontal = airspeed * t.beta.cos() * (t.theta - t.alpha).cos();
        let psi = heading_for_course(init.course, va_horizontal, t.beta, &w);
        let position = Vector3::new(init.north, init.east, -init.altitude);
        SixDofState {
            body: level_state(airspeed, t.alpha, t.beta, psi, position, &w),
            autopilot: self.autopilot.integrators_for(&t),
            gusts: GustState::default(),
        }
    }

    fn uses_gust_noise(&self) -> bool {
        self.gusts.is_some()
    }

    fn derivative(&self, x: &SixDofState, cmd: &Commands, wind: &Wind, noise: &GustNoise) -> SixDofState {
        self.derivative_in(x, &x.body.frame(), cmd, wind, noise)
    }

    #[inline(always)] // with its parts, into the stage's AVX2 half (formation/isa.rs)
    fn derivative_in(
        &self,
        x: &SixDofState,
        frame: &rigid_body::Frame,
        cmd: &Commands,
        wind: &Wind,
        noise: &GustNoise,
    ) -> SixDofState {
        let air = AirData::in_frame(&x.body, frame, &wind_vector(wind), &self.gust_velocity(x));
        let (course, vg) = frame.course_and_groundspeed();
        let out = self.autopilot.control(&x.body, &air, cmd, course, vg, &x.autopilot);
        let fm = forces_moments_in(&self.airframe, &self.aero, self.forces, &x.body, frame, &air, &out.deflections);
        SixDofState {
            body: x.body.derivative_in(frame, &self.mass, &fm),
            autopilot: out.integrator_rates,
            gusts: self.gusts.map_or_else(GustState::default, |d| d.derivative(&x.gusts, noise)),
        }
    }

    fn kinematics(&self, x: &SixDofState, wind: &Wind) -> Kinematics {
        let frame = x.body.frame();
        let (course, groundspeed) = frame.course_and_groundspeed();
        let v = frame.ned_velocity;
        // Horizontal air-relative velocity in the steady wind, the guidance's wind triangle: the
        // gust is left out, so that it does not enter the commands directly.
        let (an, ae) = (v.x - wind.north, v.y - wind.east);
        Kinematics {
            north: x.body.position.x,
            east: x.body.position.y,
            altitude: x.body.altitude(),
            course,
            // V_a = |V_r^b| (AirData's airspeed, without its angles of attack and sideslip).
            airspeed: AirData::relative_velocity(&x.body, &frame, &wind_vector(wind), &self.gust_velocity(x)).norm(),
            groundspeed,
            horizontal_airspeed: (an * an + ae * ae).sqrt(),
        }
    }

    /// What a stage reads (`Kinematics`' position, course and horizontal airspeed; the airspeed
    /// and groundspeed are left out as NaN, as with the kinematic model) and the attitude frame,
    /// which the stage hands to `derivative_in`: one frame per evaluation.
    #[inline(always)] // into the stage's AVX2 half (formation/isa.rs), the frame's lanes in one register
    fn stage_kinematics(&self, x: &SixDofState, wind: &Wind) -> (Kinematics, rigid_body::Frame) {
        let frame = x.body.frame();
        let v = frame.ned_velocity;
        let (an, ae) = (v.x - wind.north, v.y - wind.east);
        let k = Kinematics {
            north: x.body.position.x,
            east: x.body.position.y,
            altitude: x.body.altitude(),
            course: frame.course,
            airspeed: f64::NAN,
            groundspeed: f64::NAN,
            horizontal_airspeed: (an * an + ae * ae).sqrt(),
        };
        (k, frame)
    }

    fn report(&self, x: &SixDofState, k: Kinematics, cmd: &Commands, wind: &Wind) -> AircraftReport {
        let d = self.autopilot_output(x, cmd, wind).deflections;
        AircraftReport {
            motion: k,
            roll: x.body.attitude.phi,
            pitch: x.body.attitude.theta,
            heading: wrap(x.body.attitude.psi),
            throttle: d.throttle,
            elevator: d.elevator,
            aileron: d.aileron,
        }
    }
}
