//! The modelDescription.xml writer (FMI 2.0, co-simulation).

use crate::description_of;
use fmi_export::fmi2::LogCategory;
use fmi_export::fmi2::guid_of;
use fmi_export::variables::{Access, Causality, Rule, Table, Unit, VarRef, VarType};
use fmi_export::{CO_SIMULATION, Model};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

type Result<T> = std::io::Result<T>;

struct Xml {
    w: Writer<Vec<u8>>,
}

impl Xml {
    fn open(&mut self, name: &str, attrs: &[(&str, &str)]) -> Result<()> {
        self.w.write_event(Event::Start(BytesStart::new(name).with_attributes(attrs.iter().copied())))
    }
    fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) -> Result<()> {
        self.w.write_event(Event::Empty(BytesStart::new(name).with_attributes(attrs.iter().copied())))
    }
    fn close(&mut self, name: &str) -> Result<()> {
        self.w.write_event(Event::End(BytesEnd::new(name)))
    }
}

/// Every unit the table uses, once, in order of first use.
pub(crate) fn units<M: Model>(table: &Table<M>) -> Vec<&'static Unit> {
    let mut out: Vec<&'static Unit> = Vec::new();
    for row in table.rows() {
        if let Some(u) = row.unit
            && !out.iter().any(|known| known.name == u.name)
        {
            out.push(u);
        }
    }
    out
}

/// Every choice the table uses, once, in order of first use.
pub(crate) fn choices<M: Model>(table: &Table<M>) -> Vec<&'static fmi_export::variables::Choices> {
    let mut out: Vec<&'static fmi_export::variables::Choices> = Vec::new();
    for row in table.rows() {
        if let Rule::Choice(c) = row.rule
            && !out.iter().any(|known| known.type_name == c.type_name)
        {
            out.push(c);
        }
    }
    out
}

/// The complete modelDescription.xml of model `M` for `structure`.
pub fn model_description<M: Model>(structure: M::Structure) -> Result<String> {
    let table = Table::<M>::of(structure);
    let defaults = M::default_settings(structure);
    let info = M::INFO;
    let mut x = Xml { w: Writer::new_with_indent(Vec::new(), b' ', 2) };
    x.w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let guid = guid_of::<M>(structure);
    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("fmi_export build_fmu {version}");
    let description = description_of::<M>(structure);
    x.open(
        "fmiModelDescription",
        &[
            ("fmiVersion", "2.0"),
            ("modelName", info.name),
            ("guid", &guid),
            ("description", &description),
            ("author", info.author),
            ("version", version),
            ("copyright", info.copyright),
            ("license", info.license),
            ("generationTool", &tool),
            ("variableNamingConvention", "structured"),
            ("numberOfEventIndicators", "0"),
        ],
    )?;
    let caps = CO_SIMULATION.attributes();
    let mut cs: Vec<(&str, &str)> = vec![("modelIdentifier", info.name)];
    cs.extend(caps.iter().map(|(k, v)| (*k, v.as_str())));
    x.empty("CoSimulation", &cs)?;
    write_units(&mut x, &table)?;
    write_types(&mut x, &table)?;
    x.open("LogCategories", &[])?;
    for c in LogCategory::ALL {
        x.empty("Category", &[("name", c.name()), ("description", c.description())])?;
    }
    x.close("LogCategories")?;
    let e = info.default_experiment;
    x.empty(
        "DefaultExperiment",
        &[
            ("startTime", &format!("{:?}", e.start_time)),
            ("stopTime", &format!("{:?}", e.stop_time)),
            ("stepSize", &format!("{:?}", e.step_size)),
        ],
    )?;
    x.open("ModelVariables", &[])?;
    for v in table.iter() {
        write_variable(&mut x, &v, &defaults)?;
    }
    x.close("ModelVariables")?;
    write_structure(&mut x, &table)?;
    x.close("fmiModelDescription")?;
    String::from_utf8(x.w.into_inner()).map_err(std::io::Error::other)
}

fn write_units<M: Model>(x: &mut Xml, table: &Table<M>) -> Result<()> {
    x.open("UnitDefinitions", &[])?;
    for u in units(table) {
        x.open("Unit", &[("name", u.name)])?;
        let exponents: Vec<(&str, String)> = u.base.iter().map(|(b, e)| (*b, e.to_string())).collect();
        let attrs: Vec<(&str, &str)> = exponents.iter().map(|(b, e)| (*b, e.as_str())).collect();
        x.empty("BaseUnit", &attrs)?;
        if let Some(d) = u.display {
            x.empty(
                "DisplayUnit",
                &[("name", d.name), ("factor", &format!("{:?}", d.factor)), ("offset", &format!("{:?}", d.offset))],
            )?;
        }
        x.close("Unit")?;
    }
    x.close("UnitDefinitions")
}

/// The choices as declared Integer types: libcosim, Ecos and SSP parameter sets can set an
/// Integer but not an Enumeration, so a choice is an Integer with its range and its codes in
/// the description.
fn write_types<M: Model>(x: &mut Xml, table: &Table<M>) -> Result<()> {
    x.open("TypeDefinitions", &[])?;
    for c in choices(table) {
        x.open("SimpleType", &[("name", c.type_name), ("description", &c.list())])?;
        x.empty("Integer", &[("min", &c.min().to_string()), ("max", &c.max().to_string())])?;
        x.close("SimpleType")?;
    }
    x.close("TypeDefinitions")
}

fn write_variable<M: Model>(x: &mut Xml, v: &VarRef<'_, M>, defaults: &M::Settings) -> Result<()> {
    let s = v.spec;
    let (name, description, vr) = (v.name(), v.description(), v.vr.to_string());
    let mut attrs = vec![
        ("name", name.as_str()),
        ("valueReference", vr.as_str()),
        ("description", description.as_str()),
        ("causality", s.causality.xml()),
        ("variability", s.variability.xml()),
    ];
    match s.causality {
        Causality::Parameter => attrs.push(("initial", "exact")),
        Causality::Output => attrs.push(("initial", "calculated")),
        Causality::Input => {}
    }
    x.open("ScalarVariable", &attrs)?;
    let start = s.access.start(defaults, v.index).map(|s| s.to_xml());
    let var_type = s.access.var_type();
    let (min, max) = if s.causality == Causality::Output { (None, None) } else { s.rule.bounds() };
    let number = |b: f64| if var_type == VarType::Integer { format!("{}", b as i64) } else { format!("{b:?}") };
    let (min, max) = (min.map(number), max.map(number));
    let mut type_attrs: Vec<(&str, &str)> = Vec::new();
    if let Rule::Choice(c) = s.rule {
        type_attrs.push(("declaredType", c.type_name));
    }
    if let Some(unit) = s.unit {
        type_attrs.push(("unit", unit.name));
        if let Some(d) = unit.display {
            type_attrs.push(("displayUnit", d.name));
        }
    }
    if let Some(m) = &min {
        type_attrs.push(("min", m));
    }
    if let Some(m) = &max {
        type_attrs.push(("max", m));
    }
    if let Some(start) = &start {
        type_attrs.push(("start", start));
    }
    let element = match s.access {
        Access::Real(..) => "Real",
        Access::Integer(..) => "Integer",
        Access::Boolean(..) => "Boolean",
    };
    x.empty(element, &type_attrs)?;
    x.close("ScalarVariable")
}

/// Outputs have no direct feedthrough: they are computed at communication points from the
/// internal state (inputs act through the next step), hence `dependencies=""`. Their initial
/// values depend on parameters and inputs, so InitialUnknowns leave `dependencies` out (= all).
fn write_structure<M: Model>(x: &mut Xml, table: &Table<M>) -> Result<()> {
    let outputs: Vec<String> = table
        .iter()
        .enumerate()
        .filter(|(_, v)| v.spec.causality == Causality::Output)
        .map(|(k, _)| (k + 1).to_string())
        .collect();
    x.open("ModelStructure", &[])?;
    x.open("Outputs", &[])?;
    for index in &outputs {
        x.empty("Unknown", &[("index", index), ("dependencies", "")])?;
    }
    x.close("Outputs")?;
    x.open("InitialUnknowns", &[])?;
    for index in &outputs {
        x.empty("Unknown", &[("index", index)])?;
    }
    x.close("InitialUnknowns")?;
    x.close("ModelStructure")
}

#[cfg(test)]
mod tests {
    use super::*;
    use quick_xml::Reader;
    use uav_formation::UavFormation;
    use uav_formation::fmu::Uavs;

    /// The document is well formed with one ScalarVariable per variable, every unit a variable
    /// names is declared, and every choice is a declared Integer type (fmpy's schema validation
    /// runs on the built FMU).
    #[test]
    fn the_document_declares_what_it_uses() {
        let structure = Uavs(3);
        let table = Table::<UavFormation>::of(structure);
        let xml = model_description::<UavFormation>(structure).expect("xml");
        let mut reader = Reader::from_str(&xml);
        let (mut scalars, mut declared_units, mut used_units, mut types, mut declared_types) =
            (0, Vec::new(), Vec::new(), Vec::new(), Vec::new());
        loop {
            match reader.read_event().expect("well-formed XML") {
                Event::Start(e) if e.name().as_ref() == "ScalarVariable" => scalars += 1,
                Event::Start(e) if e.name().as_ref() == "Unit" => declared_units.push(attr(&e, "name")),
                Event::Start(e) if e.name().as_ref() == "SimpleType" => types.push(attr(&e, "name")),
                Event::Empty(e) if e.name().as_ref() == "Real" => used_units.push(attr(&e, "unit")),
                Event::Empty(e)
                    if e.name().as_ref() == "Integer"
                        && e.try_get_attribute("declaredType").ok().flatten().is_some() =>
                {
                    declared_types.push(attr(&e, "declaredType"))
                }
                Event::Eof => break,
                _ => {}
            }
        }
        assert_eq!(scalars, table.count() as usize);
        assert!(used_units.iter().all(|u| declared_units.contains(u)), "{used_units:?} vs {declared_units:?}");
        assert!(!used_units.iter().any(String::is_empty), "every Real has a unit");
        assert_eq!(types, ["Topology", "Adaptation", "Sigmoid", "UavModel", "Gusts"]);
        assert_eq!(declared_types.len(), 5, "each choice variable refers to its type");
        assert!(xml.contains(r#"<Integer declaredType="Topology" start="1"/>"#), "choices are Integers");
        assert!(xml.contains(r#"unit="rad" displayUnit="deg""#), "angles display in degrees");
    }

    /// The `<CoSimulation>` element states the layer's capabilities, each flag as the runtime
    /// obeys it (the same constant).
    #[test]
    fn the_capabilities_are_the_runtimes() {
        let xml = model_description::<UavFormation>(Uavs(2)).expect("xml");
        let mut reader = Reader::from_str(&xml);
        let cs = loop {
            match reader.read_event().expect("well-formed XML") {
                Event::Empty(e) if e.name().as_ref() == "CoSimulation" => break e.into_owned(),
                Event::Eof => panic!("no CoSimulation element"),
                _ => {}
            }
        };
        let expected = [
            ("modelIdentifier", "UavFormation"),
            ("needsExecutionTool", "false"),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canInterpolateInputs", "false"),
            ("maxOutputDerivativeOrder", "0"),
            ("canRunAsynchronuously", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("providesDirectionalDerivative", "false"),
        ];
        let got: Vec<(String, String)> = cs
            .attributes()
            .map(|a| {
                let a = a.expect("attribute");
                (a.key.as_ref().to_string(), a.value.to_string())
            })
            .collect();
        let got: Vec<(&str, &str)> = got.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
        assert_eq!(got, expected);
    }

    fn attr(e: &quick_xml::events::BytesStart<'_>, name: &str) -> String {
        e.try_get_attribute(name).ok().flatten().map(|a| a.value.to_string()).unwrap_or_default()
    }
}
