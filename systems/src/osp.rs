//! The OSP system structure (libcosim's `OspSystemStructure.xml`, schema version 0.1 of
//! open-simulation-platform/libcosim `data/xsd/OspSystemStructure.xsd`): the simulators with
//! their FMU (a path relative to the file) and initial values, the fixed-step algorithm with the
//! system's communication step, and the variable connections.

use crate::xml::{Result, Xml, value_text};
use crate::{ParameterSet, System};
use fmi_export::variables::Value;

/// The default file: the system with its default parameter set.
pub const FILE: &str = "OspSystemStructure.xml";

/// The file of the system with parameter set `set`.
pub fn file_for(set: &str) -> String {
    format!("OspSystemStructure.{set}.xml")
}

const NAMESPACE: &str = "http://opensimulationplatform.com/MSMI/OSPSystemStructure";

/// The OspSystemStructure document of `system` with the values of `set` as initial values. The
/// FMUs are named by file name: the document lives next to them.
pub fn system_structure(system: &System, set: &ParameterSet) -> Result<String> {
    let mut x = Xml::new()?;
    x.comment(&format!("{}; parameter set {}: {}", system.description, set.name, set.description))?;
    x.open("OspSystemStructure", &[("xmlns", NAMESPACE), ("version", "0.1")])?;
    let e = system.experiment;
    x.text_element("StartTime", &format!("{:?}", e.start_time))?;
    x.text_element("BaseStepSize", &format!("{:?}", e.step_size))?;
    x.text_element("Algorithm", "fixedStep")?;
    x.open("Simulators", &[])?;
    for c in &system.components {
        let values = set.of(&c.name);
        let file = c.file();
        if values.is_empty() {
            x.empty("Simulator", &[("name", &c.name), ("source", &file)])?;
            continue;
        }
        x.open("Simulator", &[("name", &c.name), ("source", &file)])?;
        x.open("InitialValues", &[])?;
        for (name, value) in values {
            x.open("InitialValue", &[("variable", name)])?;
            let element = match value {
                Value::Real(_) => "Real",
                Value::Integer(_) => "Integer",
                Value::Boolean(_) => "Boolean",
            };
            x.empty(element, &[("value", &value_text(&value))])?;
            x.close("InitialValue")?;
        }
        x.close("InitialValues")?;
        x.close("Simulator")?;
    }
    x.close("Simulators")?;
    x.open("Connections", &[])?;
    for c in &system.connections {
        x.open("VariableConnection", &[])?;
        x.empty("Variable", &[("simulator", &c.from.component), ("name", &c.from.variable)])?;
        x.empty("Variable", &[("simulator", &c.to.component), ("name", &c.to.variable)])?;
        x.close("VariableConnection")?;
    }
    x.close("Connections")?;
    x.close("OspSystemStructure")?;
    x.finish()
}
