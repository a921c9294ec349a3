//! Value-reference arithmetic over the table: scalars take 0..S in table order, then every
//! indexed row takes N consecutive references (row j, UAV i: S + j N + i). O(1) both ways.

use super::settings::{Settings, View};
use super::table::{Access, Causality, INDEXED, Indexing, SCALARS, VarSpec};
use crate::model::outputs::FormationOutputs;

/// A resolved value reference: its table row and its UAV (or link) index, 0-based.
#[derive(Clone, Copy)]
pub struct VarRef {
    pub vr: u32,
    pub spec: &'static VarSpec,
    pub index: usize,
}

impl VarRef {
    pub fn name(&self) -> String {
        self.spec.name_of(self.index)
    }
    pub fn description(&self) -> String {
        self.spec.description_of(self.index)
    }
}

/// The variables of an FMU built for `uavs` UAVs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub uavs: usize,
}

impl Layout {
    pub fn new(uavs: usize) -> Self {
        Layout { uavs }
    }

    pub fn count(&self) -> usize {
        SCALARS.len() + INDEXED.len() * self.uavs
    }

    /// The variable with value reference `vr`, if there is one.
    pub fn resolve(&self, vr: u32) -> Option<VarRef> {
        let k = vr as usize;
        if k < SCALARS.len() {
            return Some(VarRef { vr, spec: &SCALARS[k], index: 0 });
        }
        let k = k - SCALARS.len();
        let (row, index) = (k / self.uavs.max(1), k % self.uavs.max(1));
        INDEXED.get(row).map(|spec| VarRef { vr, spec, index })
    }

    /// Every variable in value-reference order (the order of modelDescription.xml).
    pub fn iter(&self) -> impl Iterator<Item = VarRef> + '_ {
        let scalars = SCALARS.iter().enumerate().map(|(k, spec)| VarRef { vr: k as u32, spec, index: 0 });
        let indexed = INDEXED.iter().enumerate().flat_map(move |(row, spec)| {
            (0..self.uavs).map(move |index| VarRef {
                vr: (SCALARS.len() + row * self.uavs + index) as u32,
                spec,
                index,
            })
        });
        scalars.chain(indexed)
    }

    /// The value reference of the variable called `name`, by search (for tools and tests).
    pub fn find(&self, name: &str) -> Option<VarRef> {
        self.iter().find(|v| v.name() == name)
    }
}

/// A start value as it appears in the XML.
#[derive(Clone, Debug, PartialEq)]
pub enum StartValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl StartValue {
    pub fn to_xml(&self) -> String {
        match self {
            StartValue::Real(x) => format!("{x:?}"),
            StartValue::Integer(x) => x.to_string(),
            StartValue::Boolean(x) => x.to_string(),
        }
    }
}

/// The start value of a parameter or input: its getter applied to the default settings.
/// Outputs are calculated and have none.
pub fn start_value(v: &VarRef, defaults: &Settings) -> Option<StartValue> {
    if v.spec.causality == Causality::Output {
        return None;
    }
    let outputs = FormationOutputs::default();
    let view = View { settings: defaults, outputs: &outputs };
    let i = match v.spec.indexing {
        Indexing::Scalar => 0,
        Indexing::PerUav => v.index,
    };
    Some(match v.spec.access {
        Access::Real(get, _) => StartValue::Real(get(&view, i)),
        Access::Integer(get, _, _) => StartValue::Integer(get(&view, i)),
        Access::Boolean(get, _) => StartValue::Boolean(get(&view, i)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn resolve_inverts_iter_and_names_are_unique() {
        for n in [2, 4, 7] {
            let layout = Layout::new(n);
            let mut names = HashSet::new();
            let mut count = 0;
            for v in layout.iter() {
                let r = layout.resolve(v.vr).expect("every listed vr resolves");
                assert_eq!(r.name(), v.name());
                assert!(names.insert(v.name()), "duplicate name {}", v.name());
                count += 1;
            }
            assert_eq!(count, layout.count());
            assert!(layout.resolve(layout.count() as u32).is_none());
        }
    }
}
