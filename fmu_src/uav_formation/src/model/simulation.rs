//! A formation flown by whichever aircraft model `uav_model` selects.

use super::aircraft::kinematic::KinematicAircraft;
use super::aircraft::six_dof::SixDofAircraft;
use super::environment::Environment;
use super::error::FormationError;
use super::formation::{Formation, FormationEvent, UavStatus};
use super::outputs::FormationOutputs;
use super::params::{FormationParams, UavModelKind};
use serde::{Deserialize, Serialize};

/// One run of the formation. Each variant is a monomorphic `Formation`, so the aircraft
/// equations are inlined into the integrator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Simulation {
    // Boxed: the formations differ in size by a factor of three (clippy::large_enum_variant).
    Kinematic(Box<Formation<KinematicAircraft>>),
    SixDof(Box<Formation<SixDofAircraft>>),
}

macro_rules! each {
    ($self:expr, $f:ident => $body:expr) => {
        match $self {
            Simulation::Kinematic($f) => $body,
            Simulation::SixDof($f) => $body,
        }
    };
}

impl Simulation {
    /// Fails (with the reason) when the aircraft cannot fly the parameters, e.g. a V0 at which
    /// the 6-DOF airframe has no trim.
    pub fn new(params: FormationParams, environment: Environment, start_time: f64) -> Result<Self, FormationError> {
        Ok(match params.uav_model {
            UavModelKind::Kinematic => Simulation::Kinematic(Box::new(Formation::new(
                params,
                KinematicAircraft::default(),
                environment,
                start_time,
            ))),
            UavModelKind::SixDof => {
                // Trimmed and tuned at V0 (ch. 5-6): each UAV starts in trimmed flight at V0.
                let aircraft = SixDofAircraft::zagi(params.v0)
                    .map_err(|reason| FormationError::Untrimmable { v0: params.v0, reason })?
                    .with_gusts(params.gusts);
                Simulation::SixDof(Box::new(Formation::new(params, aircraft, environment, start_time)))
            }
        })
    }

    /// [`Self::new`] where `previous` was built from earlier parameters: a 6-DOF design (trim
    /// and gain search, milliseconds) made for the same V0 is kept; gusts are re-derived (they
    /// depend on the intensity and the design airspeed only). The result equals `new`'s.
    pub fn rebuilt(
        previous: Simulation,
        params: FormationParams,
        environment: Environment,
        start_time: f64,
    ) -> Result<Self, FormationError> {
        if let (UavModelKind::SixDof, Simulation::SixDof(f)) = (params.uav_model, &previous)
            && f.aircraft().autopilot.trim.airspeed == params.v0
        {
            let aircraft = f.aircraft().clone().with_gusts(params.gusts);
            return Ok(Simulation::SixDof(Box::new(Formation::new(params, aircraft, environment, start_time))));
        }
        Self::new(params, environment, start_time)
    }

    pub fn time(&self) -> f64 {
        each!(self, f => f.time())
    }
    pub fn params(&self) -> &FormationParams {
        each!(self, f => f.params())
    }
    pub fn outputs(&self) -> &FormationOutputs {
        each!(self, f => f.outputs())
    }
    pub fn status(&self) -> &[UavStatus] {
        each!(self, f => f.status())
    }
    /// Per UAV, the first communication point at which its target could not be orbited
    /// (`Formation::unorbitable`).
    pub fn unorbitable(&self) -> &[Option<f64>] {
        each!(self, f => f.unorbitable())
    }
    pub fn retune(&mut self, params: FormationParams) {
        each!(self, f => f.retune(params))
    }
    pub fn start_time(&self) -> f64 {
        each!(self, f => f.start_time())
    }
    /// The consistency of a restored run with `params`: lengths, indices, parameters, and an
    /// aircraft that is the one these parameters build (the kinematic constants; the 6-DOF
    /// designed anew at its own design airspeed, which a tunable V0 may have left behind), so
    /// that a corrupted limit or gain cannot fly.
    pub fn check(&self, params: &FormationParams) -> Result<(), FormationError> {
        each!(self, f => f.check(params))?;
        let expected_aircraft = match self {
            Simulation::Kinematic(f) => f.aircraft() == &KinematicAircraft::default(),
            Simulation::SixDof(f) => {
                let design = f.aircraft().autopilot.trim.airspeed;
                let rebuilt = SixDofAircraft::zagi(design)
                    .map_err(|reason| FormationError::Untrimmable { v0: design, reason })?
                    .with_gusts(params.gusts);
                f.aircraft() == &rebuilt
            }
        };
        if expected_aircraft {
            Ok(())
        } else {
            Err(FormationError::Inconsistent("its aircraft is not the one its parameters build".into()))
        }
    }
    pub fn lose_now(&mut self, uav: usize, events: &mut Vec<FormationEvent>) {
        each!(self, f => f.lose_now(uav, events))
    }
    pub fn advance(&mut self, t_end: f64, environment: Environment) -> Vec<FormationEvent> {
        each!(self, f => f.advance(t_end, environment))
    }

    /// The kinematic formation (the one Model Exchange runs), if the kinematic aircraft flies.
    pub fn kinematic(&self) -> Option<&Formation<KinematicAircraft>> {
        match self {
            Simulation::Kinematic(f) => Some(f),
            Simulation::SixDof(_) => None,
        }
    }

    pub fn kinematic_mut(&mut self) -> Option<&mut Formation<KinematicAircraft>> {
        match self {
            Simulation::Kinematic(f) => Some(f),
            Simulation::SixDof(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::GustIntensity;

    /// A rebuilt simulation is the one `new` builds, whether the 6-DOF design is kept (V0
    /// unchanged, other parameters and the gusts changed) or redone (V0 changed), and for the
    /// kinematic model; and the design is kept only when it was made for the new V0.
    #[test]
    fn rebuilt_is_new() {
        let env = Environment::default();
        let six_dof = FormationParams { uav_model: UavModelKind::SixDof, ..FormationParams::defaults(4) };
        let first = Simulation::new(six_dof.clone(), env, 0.0).expect("the defaults trim");
        let mut changed = six_dof.clone();
        changed.initial[0].north += 7.0;
        changed.gusts = GustIntensity::Moderate;
        changed.k_theta = 3.0;
        let faster = FormationParams { v0: 12.5, ..six_dof.clone() };
        let kinematic = FormationParams { uav_model: UavModelKind::Kinematic, ..six_dof };
        for params in [changed, faster, kinematic] {
            let rebuilt = Simulation::rebuilt(first.clone(), params.clone(), env, 3.0).expect("rebuilt");
            let new = Simulation::new(params.clone(), env, 3.0).expect("new");
            assert!(rebuilt == new, "{:?} {}", params.uav_model, params.v0);
            if let Simulation::SixDof(f) = &rebuilt {
                assert_eq!(f.aircraft().autopilot.trim.airspeed, params.v0);
            }
        }
    }
}
