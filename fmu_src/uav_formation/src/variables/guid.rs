//! The GUID: a name-based (v5) UUID of the interface itself, so that any change of a name,
//! value reference, type, causality, variability, unit or start value gives a new GUID, and an
//! importer holding an older modelDescription.xml is refused at fmi2Instantiate.

use super::layout::{Layout, start_value};
use super::settings::Settings;
use super::table::EnumType;
use std::fmt::Write;
use uuid::Uuid;

/// Namespace of UavFormation's interface GUIDs (a v5 UUID of the model's name in the URL space).
fn namespace() -> Uuid {
    Uuid::new_v5(&Uuid::NAMESPACE_URL, b"urn:uav-formation:fmi2:interface")
}

/// The canonical text of the interface that the GUID hashes.
pub fn interface_text(layout: &Layout) -> String {
    let defaults = Settings::defaults(layout.uavs);
    let mut text = format!("UavFormation fmi2 cs uavs={}\n", layout.uavs);
    for v in layout.iter() {
        let s = v.spec;
        let start = start_value(&v, &defaults).map(|x| x.to_xml()).unwrap_or_default();
        let _ = writeln!(
            text,
            "{}|{}|{:?}|{:?}|{:?}|{}|{}",
            v.vr,
            v.name(),
            s.access.var_type(),
            s.causality,
            s.variability,
            s.unit.unwrap_or(""),
            start
        );
        if let super::table::Access::Integer(_, _, Some(EnumType { name, items })) = s.access {
            let _ = writeln!(text, "  enum {name} {:?}", items());
        }
    }
    text
}

/// The GUID written into modelDescription.xml and checked by fmi2Instantiate.
pub fn guid(layout: &Layout) -> String {
    format!("{{{}}}", Uuid::new_v5(&namespace(), interface_text(layout).as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guid_depends_on_the_number_of_uavs_and_is_stable() {
        assert_eq!(guid(&Layout::new(4)), guid(&Layout::new(4)));
        assert_ne!(guid(&Layout::new(4)), guid(&Layout::new(5)));
    }
}
