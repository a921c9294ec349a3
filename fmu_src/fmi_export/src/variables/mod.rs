//! The variable table machinery: a model lists its variables once (name, causality,
//! variability, unit, rule, accessors); value references, start values, validation, the GUID,
//! modelDescription.xml and the documentation page all come from that list.

mod guid;
mod rules;
mod spec;
mod table;
pub mod units;

pub use guid::{guid, interface_text};
pub use rules::{Choices, Rule};
pub use spec::{Access, Causality, Getter, Role, Setter, Value, VarSpec, VarType, Variability};
pub use table::{Table, VarRef};
pub use units::{DisplayUnit, Unit};
