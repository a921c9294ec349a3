//! The one table of FMU variables: value-reference dispatch, start values, validation rules and
//! the generated modelDescription.xml all come from it, and the GUID is derived from it.
//! Pure Rust: no FFI types here.

pub mod guid;
pub mod layout;
pub mod rules;
pub mod settings;
pub mod table;

pub use layout::{Layout, VarRef};
pub use rules::Rule;
pub use settings::{Settings, View};
pub use table::{Access, Causality, EnumType, Indexing, VarSpec, VarType, Variability};
