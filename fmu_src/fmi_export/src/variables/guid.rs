//! The GUID: a name-based (v5) UUID of the interface itself. Any change of a name, value
//! reference, type, causality, variability, unit, rule, choice or start value gives a new GUID, so
//! an importer holding an older modelDescription.xml is refused at instantiation.

use super::table::Table;
use crate::model::Model;
use std::fmt::Write;
use uuid::Uuid;

/// The canonical text of the interface that the GUID hashes: one line per row (its value
/// references are implied by the order), then the start values of its elements. Linear in the
/// number of variables, with no per-variable name formatting.
pub fn interface_text<M: Model>(
    table: &Table<M>,
    defaults: &M::Settings,
    structure: M::Structure,
    fmi: &str,
) -> String {
    let mut text = format!("{} {fmi} structure={structure}\n", M::INFO.name);
    for row in table.rows() {
        let _ = writeln!(
            text,
            "{}|{}|{:?}|{:?}|{:?}|{}|{:?}",
            row.name,
            row.count,
            row.access.var_type(),
            row.causality,
            row.variability,
            row.unit.map_or("", |u| u.name),
            row.rule,
        );
        for i in 0..row.count {
            if let Some(start) = row.access.start(defaults, i) {
                let _ = write!(text, "{} ", start.to_xml());
            }
        }
        text.push('\n');
    }
    text
}

/// The GUID written into modelDescription.xml and checked when an instance is created.
pub fn guid<M: Model>(table: &Table<M>, defaults: &M::Settings, structure: M::Structure, fmi: &str) -> String {
    let namespace = Uuid::new_v5(&Uuid::NAMESPACE_URL, format!("urn:fmi-export:{}", M::INFO.name).as_bytes());
    let text = interface_text(table, defaults, structure, fmi);
    format!("{{{}}}", Uuid::new_v5(&namespace, text.as_bytes()))
}
