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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_model::Decay;
    use crate::variables::units::ONE;
    use crate::variables::{Access, Variability};

    type V = VarSpec<Decay>;
    type A = Access<Decay>;

    fn parameter(name: &'static str) -> V {
        V::parameter(name, Variability::Tunable, A::real(|s, _| s.k, |s, _, x| s.k = x)).unit(&ONE)
    }
    fn state(name: &'static str) -> V {
        V::output(name, A::real_output(|m, _| m.x)).unit(&ONE).state(|m, _, x| m.x = x, 1.0)
    }
    fn derivative(name: &'static str, of: &'static str) -> V {
        V::local(name, |m, _| -m.x).unit(&ONE).derivative_of(of)
    }
    fn check(rows: Vec<V>) -> Result<(), TableError> {
        Table::new(rows).check()
    }

    /// k, three states, an indicator and the three derivatives: value references 0, 1-3, 4, 5-7.
    fn three_states() -> Table<Decay> {
        Table::new(vec![
            parameter("k"),
            state("x[{i}]").describe("state {i} of three").per(3),
            V::local("z", |m, _| m.x).unit(&ONE).indicator(),
            derivative("der(x[{i}])", "x[{i}]").per(3),
        ])
    }

    #[test]
    fn value_references_are_consecutive_and_resolve_to_their_element() {
        let table = Table::<Decay>::of(2);
        let vrs: Vec<u32> = table.iter().map(|v| v.vr).collect();
        assert_eq!(vrs, (0..table.count()).collect::<Vec<_>>());
        assert_eq!(table.count(), 9, "k, x0, u, behaviour, gain[1], gain[2], x, elapsed, der(x)");
        for v in table.iter() {
            let r = table.resolve(v.vr).expect("every value reference resolves");
            assert_eq!((r.name(), r.index), (v.name(), v.index), "vr {}", v.vr);
        }
        assert_eq!(table.find("gain[2]").map(|v| (v.vr, v.index)), Some((5, 1)));
        assert!(table.resolve(9).is_none() && table.find("gain[3]").is_none());
    }

    #[test]
    fn states_derivatives_and_indicators_in_state_vector_order() {
        let table = three_states();
        assert_eq!(table.check(), Ok(()));
        assert_eq!(table.state_references(), [1, 2, 3]);
        assert_eq!(table.indicator_references(), [4]);
        assert_eq!(table.derivative_references(), [5, 6, 7]);
        assert_eq!(table.resolve(2).map(|v| v.description()), Some("state 2 of three".to_string()));
        let decay = Table::<Decay>::of(2);
        assert_eq!((decay.state_references(), decay.derivative_references()), (vec![6], vec![8]));
        assert!(decay.indicator_references().is_empty());
    }

    #[test]
    fn the_tables_of_the_layer_keep_the_conventions() {
        assert_eq!(Table::<Decay>::of(2).check(), Ok(()));
        assert_eq!(Table::<Decay>::of(1).check(), Ok(()), "an indexed row of one element");
        assert_eq!(check(vec![parameter("p[{i}]").per(1)]), Ok(()));
    }

    /// Each convention of [`Table::check`], broken once (and nothing else broken).
    #[test]
    fn check_refuses_each_broken_convention() {
        use TableError::*;
        assert_eq!(check(vec![parameter("p").per(2)]), Err(Indexing("p")), "a scalar of two");
        assert_eq!(check(vec![parameter("p[{i}]").per(0)]), Err(Indexing("p[{i}]")), "an empty row");
        let no_unit = V::parameter("p", Variability::Tunable, A::real(|s, _| s.k, |s, _, x| s.k = x));
        assert_eq!(check(vec![no_unit]), Err(MissingUnit("p")));
        let integer =
            V::parameter("n", Variability::Tunable, A::integer(|s, _| s.behaviour, |s, _, x| s.behaviour = x));
        assert_eq!(check(vec![integer.clone().unit(&ONE)]), Err(UnitOnNonReal("n")));
        assert_eq!(check(vec![integer]), Ok(()));
        // Accessors: a computed row reads the run and has no setter, a set row the opposite.
        let output_with_setter = V::output("y", A::real(|s, _| s.k, |s, _, x| s.k = x)).unit(&ONE);
        assert_eq!(check(vec![output_with_setter]), Err(Accessors("y")));
        let output_of_settings =
            V::output("y", A::Real(Getter::Setting(|s: &crate::test_model::Settings, _| s.k), None)).unit(&ONE);
        assert_eq!(check(vec![output_of_settings]), Err(Accessors("y")));
        let parameter_without_setter = V::parameter(
            "p",
            Variability::Fixed,
            A::Real(Getter::Setting(|s: &crate::test_model::Settings, _| s.k), None),
        )
        .unit(&ONE);
        assert_eq!(check(vec![parameter_without_setter]), Err(Accessors("p")));
        let parameter_of_the_run = V::parameter("p", Variability::Fixed, A::real_output(|m, _| m.x)).unit(&ONE);
        assert_eq!(check(vec![parameter_of_the_run]), Err(Accessors("p")));
        // States, derivatives and indicators are computed Reals.
        assert_eq!(
            check(vec![parameter("p").state(|m, _, x| m.x = x, 1.0), derivative("der(p)", "p")]),
            Err(StateAccess("p"))
        );
        let integer_indicator = V::output("i", A::integer_output(|m, _| m.x as i32)).indicator();
        assert_eq!(check(vec![integer_indicator]), Err(StateAccess("i")));
        assert_eq!(check(vec![state("x")]), Err(Derivatives("x", 0)));
        assert_eq!(check(vec![state("x"), derivative("d1", "x"), derivative("d2", "x")]), Err(Derivatives("x", 2)));
        assert_eq!(
            check(vec![parameter("k"), state("x"), derivative("der(x)", "x"), derivative("der(k)", "k")]),
            Err(DerivativeOf("der(k)", "k")),
            "the derivative of a row that is not a state"
        );
        assert_eq!(
            check(vec![state("x[{i}]").per(2), derivative("der(x[{i}])", "x[{i}]")]),
            Err(DerivativeOf("der(x[{i}])", "x[{i}]")),
            "one derivative for two states"
        );
        assert_eq!(check(vec![parameter("k"), parameter("k")]), Err(Duplicate("k".into())));
        assert_eq!(check(vec![parameter("p[{i}]").per(2), parameter("p[2]")]), Err(Duplicate("p[2]".into())));
    }

    /// At most u32::MAX variables (value references are u32). The count is checked before the
    /// rows, so a table of exactly u32::MAX reports its rows' own errors, one more is TooMany.
    #[test]
    fn at_most_u32_max_variables() {
        let many = |n: u32| vec![parameter("p[{i}]").per(n as usize), parameter("q").per(2)];
        assert_eq!(check(many(u32::MAX - 2)), Err(TableError::Indexing("q")));
        assert_eq!(check(many(u32::MAX - 1)), Err(TableError::TooMany));
    }
}
