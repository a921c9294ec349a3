//! The SSP 1.0 documents: `SystemStructure.ssd` and one SSV parameter set per component and set.
//!
//! The element prefixes are the standard's own (`ssd:`, `ssc:`, `ssv:`): Ecos and libcosim match
//! prefixed names literally. Each component carries its sets as component-level
//! ParameterBindings (the only ones Ecos and libcosim read), with bare variable names.
//!
//! How tools choose a set: Ecos and libcosim treat a component's bindings as alternatives named
//! by their ParameterSet's `name` (libcosim's default is the first), while SSP 1.0 applies every
//! binding in order, later ones taking priority. The default set is therefore bound first *and*
//! last: since every set gives the same variables ([`crate::System::new`]), applying all of them
//! in order ends with exactly the default set, and choosing by name finds each set as written.

use crate::xml::{Result, Xml, value_text};
use crate::{Component, ParameterSet, System};
use fmi_export::variables::{Causality, Value, VarType};

pub const SSD: &str = "SystemStructure.ssd";
pub const RESOURCES: &str = "resources/";

const SSD_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSV_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// libcosim reads its fixed-step algorithm from a DefaultExperiment annotation of this type.
const OSP_ANNOTATION: &str = "com.opensimulationplatform";
const OSP_NS: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

/// Where a component's FMU is in the archive.
pub fn fmu_path(c: &Component) -> String {
    format!("{RESOURCES}{}", c.file())
}

/// Where the SSV of `set` for `component` is in the archive.
pub fn ssv_path(set: &ParameterSet, component: &str) -> String {
    format!("{RESOURCES}{component}.{}.ssv", set.name)
}

fn type_element(t: VarType) -> &'static str {
    match t {
        VarType::Real => "ssc:Real",
        VarType::Integer => "ssc:Integer",
        VarType::Boolean => "ssc:Boolean",
        VarType::String => "ssc:String",
    }
}

/// The SystemStructure.ssd of `system`.
pub fn ssd(system: &System) -> Result<String> {
    let mut x = Xml::new()?;
    let default = &system.parameter_sets[0];
    let sets: Vec<&str> = system.parameter_sets.iter().map(|s| s.name.as_str()).collect();
    x.comment(&format!(
        "Parameter sets (component-level bindings, one SSV per component and set): {}. Ecos and libcosim choose \
         a set by name (libcosim's default: the first); the default set {} is bound first and last, so that a \
         tool applying every binding in order (SSP 1.0) ends with it too.",
        sets.join(", "),
        default.name
    ))?;
    x.open(
        "ssd:SystemStructureDescription",
        &[
            ("xmlns:ssd", SSD_NS),
            ("xmlns:ssc", SSC_NS),
            ("xmlns:ssv", SSV_NS),
            ("xmlns:osp", OSP_NS),
            ("name", &system.name),
            ("version", "1.0"),
        ],
    )?;
    x.open("ssd:System", &[("name", &system.name), ("description", &system.description)])?;
    x.open("ssd:Elements", &[])?;
    for c in &system.components {
        x.open(
            "ssd:Component",
            &[("name", &c.name), ("type", "application/x-fmu-sharedlibrary"), ("source", &fmu_path(c))],
        )?;
        x.open("ssd:Connectors", &[])?;
        for v in system.connectors(c) {
            let kind = match v.causality {
                Causality::Input => "input",
                Causality::Output => "output",
                Causality::Parameter => "parameter",
                Causality::Local => continue, // not a connector
            };
            x.open("ssd:Connector", &[("name", &v.name), ("kind", kind)])?;
            x.empty(type_element(v.var_type), &[])?;
            x.close("ssd:Connector")?;
        }
        x.close("ssd:Connectors")?;
        let bound: Vec<&ParameterSet> = system.parameter_sets.iter().filter(|s| !s.of(&c.name).is_empty()).collect();
        if !bound.is_empty() {
            x.open("ssd:ParameterBindings", &[])?;
            let again = bound.first().filter(|s| s.name == default.name && bound.len() > 1);
            for set in bound.iter().chain(again) {
                x.empty(
                    "ssd:ParameterBinding",
                    &[("type", "application/x-ssp-parameter-set"), ("source", &ssv_path(set, &c.name))],
                )?;
            }
            x.close("ssd:ParameterBindings")?;
        }
        x.close("ssd:Component")?;
    }
    x.close("ssd:Elements")?;
    x.open("ssd:Connections", &[])?;
    for c in &system.connections {
        x.empty(
            "ssd:Connection",
            &[
                ("startElement", &c.from.component),
                ("startConnector", &c.from.variable),
                ("endElement", &c.to.component),
                ("endConnector", &c.to.variable),
            ],
        )?;
    }
    x.close("ssd:Connections")?;
    x.close("ssd:System")?;
    let e = system.experiment;
    x.open(
        "ssd:DefaultExperiment",
        &[("startTime", &format!("{:?}", e.start_time)), ("stopTime", &format!("{:?}", e.stop_time))],
    )?;
    x.open("ssd:Annotations", &[])?;
    x.open("ssc:Annotation", &[("type", OSP_ANNOTATION)])?;
    x.open("osp:Algorithm", &[])?;
    x.empty("osp:FixedStepAlgorithm", &[("baseStepSize", &format!("{:?}", e.step_size))])?;
    x.close("osp:Algorithm")?;
    x.close("ssc:Annotation")?;
    x.close("ssd:Annotations")?;
    x.close("ssd:DefaultExperiment")?;
    x.close("ssd:SystemStructureDescription")?;
    x.finish()
}

/// The SSV file of `set` for `component`: its values with bare variable names.
pub fn ssv(set: &ParameterSet, component: &str) -> Result<String> {
    let mut x = Xml::new()?;
    x.open(
        "ssv:ParameterSet",
        &[("xmlns:ssv", SSV_NS), ("version", "1.0"), ("name", &set.name), ("description", &set.description)],
    )?;
    x.open("ssv:Parameters", &[])?;
    for (name, value) in set.of(component) {
        x.open("ssv:Parameter", &[("name", name)])?;
        let element = match value {
            Value::Real(_) => "ssv:Real",
            Value::Integer(_) => "ssv:Integer",
            Value::Boolean(_) => "ssv:Boolean",
        };
        x.empty(element, &[("value", &value_text(&value))])?;
        x.close("ssv:Parameter")?;
    }
    x.close("ssv:Parameters")?;
    x.close("ssv:ParameterSet")?;
    x.finish()
}
