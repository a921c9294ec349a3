//! Value-reference arithmetic over a model's rows: row r owns the `count` consecutive value
//! references from `offsets[r]` on, in table order; resolving one is a binary search over the
//! rows, never a scan of the variables.

use super::spec::{Access, Getter, Role, VarSpec, VarType};
use crate::model::Model;
use std::collections::HashSet;

/// A model's variables for one structure.
pub struct Table<M: Model> {
    rows: Vec<VarSpec<M>>,
    /// First value reference of each row.
    offsets: Vec<u32>,
    count: u32,
}

/// A resolved value reference: its row and its element index (0-based).
pub struct VarRef<'a, M: Model> {
    pub vr: u32,
    pub spec: &'a VarSpec<M>,
    pub index: usize,
}

impl<M: Model> Clone for VarRef<'_, M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M: Model> Copy for VarRef<'_, M> {}

impl<M: Model> VarRef<'_, M> {
    pub fn name(&self) -> String {
        self.spec.name_of(self.index)
    }
    pub fn description(&self) -> String {
        self.spec.description_of(self.index)
    }
}

/// A table that breaks the conventions the XML and the importers rely on.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TableError {
    #[error("variable {0} appears twice")]
    Duplicate(String),
    #[error("row {0}: an indexed name needs {{i}}, a scalar must not have it and count 1")]
    Indexing(&'static str),
    #[error("row {0}: every Real needs a unit (\"1\" for dimensionless)")]
    MissingUnit(&'static str),
    #[error("row {0}: only Reals have units")]
    UnitOnNonReal(&'static str),
    #[error("row {0}: an output has no setter, a parameter or input needs one and reads the settings")]
    Accessors(&'static str),
    #[error("more than u32::MAX variables")]
    TooMany,
    #[error("row {0}: a continuous state or derivative is a computed Real")]
    StateAccess(&'static str),
    #[error("row {0}: the derivative of {1}, which is not a state row with as many elements")]
    DerivativeOf(&'static str, &'static str),
    #[error("state row {0} has {1} derivative rows, not one")]
    Derivatives(&'static str, usize),
}

impl<M: Model> Table<M> {
    pub fn new(rows: Vec<VarSpec<M>>) -> Self {
        let mut offsets = Vec::with_capacity(rows.len());
        let mut next: u64 = 0;
        for row in &rows {
            offsets.push(u32::try_from(next).unwrap_or(u32::MAX));
            next += row.count as u64;
        }
        Table { rows, offsets, count: u32::try_from(next).unwrap_or(u32::MAX) }
    }

    /// The table of `M` for its structure `s`.
    pub fn of(s: M::Structure) -> Self {
        Self::new(M::variables(s))
    }

    pub fn rows(&self) -> &[VarSpec<M>] {
        &self.rows
    }

    pub fn count(&self) -> u32 {
        self.count
    }

    /// The variable with value reference `vr`, if there is one.
    pub fn resolve(&self, vr: u32) -> Option<VarRef<'_, M>> {
        if vr >= self.count {
            return None;
        }
        let row = self.offsets.partition_point(|&o| o <= vr).checked_sub(1)?;
        Some(VarRef { vr, spec: &self.rows[row], index: (vr - self.offsets[row]) as usize })
    }

    /// Every variable in value-reference order (the order of modelDescription.xml).
    pub fn iter(&self) -> impl Iterator<Item = VarRef<'_, M>> + '_ {
        self.rows.iter().zip(&self.offsets).flat_map(|(spec, &first)| {
            (0..spec.count).map(move |index| VarRef { vr: first + index as u32, spec, index })
        })
    }

    /// The variable called `name` (a linear search: for tools and tests, not for the FMI path).
    pub fn find(&self, name: &str) -> Option<VarRef<'_, M>> {
        self.iter().find(|v| v.name() == name)
    }

    /// The rows of the continuous states (Model Exchange), in value-reference order: the order
    /// of the state vector.
    pub fn state_rows(&self) -> impl Iterator<Item = (usize, &VarSpec<M>)> + '_ {
        self.rows.iter().enumerate().filter(|(_, r)| matches!(r.role, Role::State { .. }))
    }

    /// The number of continuous states.
    pub fn state_count(&self) -> usize {
        self.state_rows().map(|(_, r)| r.count).sum()
    }

    /// The value references of the continuous states, in state-vector order.
    pub fn state_references(&self) -> Vec<u32> {
        self.state_rows().flat_map(|(row, r)| (0..r.count as u32).map(move |k| self.offsets[row] + k)).collect()
    }

    /// The value references of the event indicators, in value-reference order.
    pub fn indicator_references(&self) -> Vec<u32> {
        self.iter().filter(|v| matches!(v.spec.role, Role::Indicator)).map(|v| v.vr).collect()
    }

    /// The value references of the derivatives, in state-vector order (the derivative of state
    /// k is element k).
    pub fn derivative_references(&self) -> Vec<u32> {
        self.state_rows()
            .flat_map(|(_, state)| {
                let row = self.rows.iter().position(|r| matches!(r.role, Role::Derivative { of } if of == state.name));
                let first = row.map(|row| self.offsets[row]);
                (0..state.count as u32).filter_map(move |k| first.map(|f| f + k))
            })
            .collect()
    }

    /// The conventions every table must keep; checked by the build tool and the tests.
    pub fn check(&self) -> Result<(), TableError> {
        if self.rows.iter().map(|r| r.count as u64).sum::<u64>() > u64::from(u32::MAX) {
            return Err(TableError::TooMany);
        }
        for row in &self.rows {
            if (!row.is_indexed() && row.count != 1) || row.count == 0 {
                return Err(TableError::Indexing(row.name));
            }
            match (row.access.var_type(), row.unit) {
                (VarType::Real, None) => return Err(TableError::MissingUnit(row.name)),
                (VarType::Integer | VarType::Boolean, Some(_)) => return Err(TableError::UnitOnNonReal(row.name)),
                _ => {}
            }
            let (reads_settings, has_setter) = match row.access {
                Access::Real(g, s) => (matches!(g, Getter::Setting(_)), s.is_some()),
                Access::Integer(g, s) => (matches!(g, Getter::Setting(_)), s.is_some()),
                Access::Boolean(g, s) => (matches!(g, Getter::Setting(_)), s.is_some()),
            };
            let computed = row.causality.is_computed();
            if computed == has_setter || computed == reads_settings {
                return Err(TableError::Accessors(row.name));
            }
            let real = row.access.var_type() == VarType::Real;
            match row.role {
                Role::Plain => {}
                Role::State { .. } | Role::Derivative { .. } | Role::Indicator if !(computed && real) => {
                    return Err(TableError::StateAccess(row.name));
                }
                Role::State { .. } => {
                    let n = self
                        .rows
                        .iter()
                        .filter(|r| matches!(r.role, Role::Derivative { of } if of == row.name))
                        .count();
                    if n != 1 {
                        return Err(TableError::Derivatives(row.name, n));
                    }
                }
                Role::Indicator => {}
                Role::Derivative { of } => {
                    let state = self.rows.iter().find(|r| r.name == of && matches!(r.role, Role::State { .. }));
                    if state.is_none_or(|s| s.count != row.count) {
                        return Err(TableError::DerivativeOf(row.name, of));
                    }
                }
            }
        }
        let mut names = HashSet::new();
        for v in self.iter() {
            if !names.insert(v.name()) {
                return Err(TableError::Duplicate(v.name()));
            }
        }
        Ok(())
    }
}
