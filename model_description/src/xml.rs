//! The modelDescription.xml writer: FMI 2.0 and FMI 3.0, Co-Simulation and (when the model
//! offers it) Model Exchange, from the model's one table.

use crate::description_of;
use fmi_export::logger::LogCategory;
use fmi_export::variables::{Access, Causality, Role, Rule, Table, Unit, VarRef, VarType};
use fmi_export::{CO_SIMULATION, Fmi, MODEL_EXCHANGE, Model, guid_of};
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

/// The complete modelDescription.xml of model `M` for `structure`, in FMI version `fmi`.
pub fn model_description<M: Model>(structure: M::Structure, fmi: Fmi) -> Result<String> {
    let table = Table::<M>::of(structure);
    let defaults = M::default_settings(structure);
    let info = M::INFO;
    let mut x = Xml { w: Writer::new_with_indent(Vec::new(), b' ', 2) };
    x.w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let guid = guid_of::<M>(structure, fmi);
    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("fmi_export build_fmu {version}");
    let description = description_of::<M>(structure);
    let mut root = vec![
        ("fmiVersion", if fmi == Fmi::V2 { "2.0" } else { "3.0" }),
        ("modelName", info.name),
        (if fmi == Fmi::V2 { "guid" } else { "instantiationToken" }, &guid),
        ("description", &description),
        ("author", info.author),
        ("version", version),
        ("copyright", info.copyright),
        ("license", info.license),
        ("generationTool", &tool),
        ("variableNamingConvention", "structured"),
    ];
    let indicators = table.indicator_references();
    let indicator_count = indicators.len().to_string();
    if fmi == Fmi::V2 {
        root.push(("numberOfEventIndicators", &indicator_count));
    }
    x.open("fmiModelDescription", &root)?;
    let interface = |x: &mut Xml, element: &str, caps: Vec<(&'static str, String)>| {
        let mut attrs: Vec<(&str, &str)> = vec![("modelIdentifier", info.name)];
        attrs.extend(caps.iter().map(|(k, v)| (*k, v.as_str())));
        x.empty(element, &attrs)
    };
    if M::MODEL_EXCHANGE {
        let caps = if fmi == Fmi::V2 { MODEL_EXCHANGE.attributes() } else { MODEL_EXCHANGE.attributes3() };
        interface(&mut x, "ModelExchange", caps)?;
    }
    let caps = if fmi == Fmi::V2 { CO_SIMULATION.attributes() } else { CO_SIMULATION.attributes3() };
    interface(&mut x, "CoSimulation", caps)?;
    write_units(&mut x, &table)?;
    write_types(&mut x, &table, fmi)?;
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
    let index = Index::new(&table);
    x.open("ModelVariables", &[])?;
    for v in table.iter() {
        write_variable(&mut x, &v, &defaults, fmi, &index)?;
    }
    if fmi == Fmi::V3 {
        let vr = table.count().to_string();
        x.empty(
            "Float64",
            &[
                ("name", "time"),
                ("valueReference", &vr),
                ("description", "Simulation time"),
                ("causality", "independent"),
                ("variability", "continuous"),
            ],
        )?;
    }
    x.close("ModelVariables")?;
    write_structure::<M>(&mut x, &table, fmi, &index, structure)?;
    x.close("fmiModelDescription")?;
    String::from_utf8(x.w.into_inner()).map_err(std::io::Error::other)
}

/// Positions of variables in ModelVariables (FMI 2.0 refers to variables by 1-based index, FMI
/// 3.0 by value reference) and the state each derivative belongs to.
struct Index {
    /// 1-based index of each value reference (the table's order is value-reference order).
    by_vr: Vec<usize>,
    /// Value reference of the state of each derivative row's elements, by derivative VR.
    state_of: std::collections::BTreeMap<u32, u32>,
}

impl Index {
    fn new<M: Model>(table: &Table<M>) -> Self {
        let by_vr = (1..=table.count() as usize).collect();
        let state_of = table.derivative_references().into_iter().zip(table.state_references()).collect();
        Index { by_vr, state_of }
    }

    /// How `vr` is referred to in version `fmi`.
    fn reference(&self, vr: u32, fmi: Fmi) -> String {
        match fmi {
            Fmi::V2 => self.by_vr[vr as usize].to_string(),
            Fmi::V3 => vr.to_string(),
        }
    }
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

/// The choices as declared Integer (FMI 2.0) or Int32 (FMI 3.0) types, not Enumerations:
/// libcosim, Ecos and SSP parameter sets can set an Integer but not an Enumeration, and FMI
/// 3.0's Enumerations are set through fmi3SetInt64, so a script written for one version would
/// not run on the other. The codes are in the type's and the variable's description.
fn write_types<M: Model>(x: &mut Xml, table: &Table<M>, fmi: Fmi) -> Result<()> {
    x.open("TypeDefinitions", &[])?;
    for c in choices(table) {
        let (min, max, list) = (c.min().to_string(), c.max().to_string(), c.list());
        match fmi {
            Fmi::V2 => {
                x.open("SimpleType", &[("name", c.type_name), ("description", &list)])?;
                x.empty("Integer", &[("min", &min), ("max", &max)])?;
                x.close("SimpleType")?;
            }
            Fmi::V3 => {
                x.empty("Int32Type", &[("name", c.type_name), ("description", &list), ("min", &min), ("max", &max)])?
            }
        }
    }
    x.close("TypeDefinitions")
}

fn write_variable<M: Model>(
    x: &mut Xml,
    v: &VarRef<'_, M>,
    defaults: &M::Settings,
    fmi: Fmi,
    index: &Index,
) -> Result<()> {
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
        Causality::Output | Causality::Local => attrs.push(("initial", "calculated")),
        Causality::Input => {}
    }
    let start = s.access.start(defaults, v.index).map(|s| s.to_xml());
    let var_type = s.access.var_type();
    let (min, max) = if s.causality.is_computed() { (None, None) } else { s.rule.bounds() };
    let number = |b: f64| if var_type == VarType::Integer { format!("{}", b as i64) } else { format!("{b:?}") };
    let (min, max) = (min.map(number), max.map(number));
    let derivative = index.state_of.get(&v.vr).map(|&state| index.reference(state, fmi));
    let nominal = match s.role {
        Role::State { nominal, .. } if nominal != 1.0 => Some(format!("{nominal:?}")),
        _ => None,
    };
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
    for (key, value) in
        [("nominal", &nominal), ("min", &min), ("max", &max), ("start", &start), ("derivative", &derivative)]
    {
        if let Some(value) = value {
            type_attrs.push((key, value));
        }
    }
    let element = match (s.access, fmi) {
        (Access::Real(..), Fmi::V2) => "Real",
        (Access::Integer(..), Fmi::V2) => "Integer",
        (Access::Real(..), Fmi::V3) => "Float64",
        (Access::Integer(..), Fmi::V3) => "Int32",
        (Access::Boolean(..), _) => "Boolean",
    };
    match fmi {
        Fmi::V2 => {
            x.open("ScalarVariable", &attrs)?;
            x.empty(element, &type_attrs)?;
            x.close("ScalarVariable")
        }
        Fmi::V3 => {
            attrs.extend(type_attrs);
            x.empty(element, &attrs)
        }
    }
}

/// Co-Simulation only: outputs have no direct feedthrough (they are computed at communication
/// points from the internal state; inputs act through the next step), hence `dependencies=""`.
/// With Model Exchange, outputs are functions of the continuous states and of the inputs at the
/// same instant, and `dependencies` is left out (= all knowns). Each derivative lists what the
/// model states it depends on ([`Model::dependencies`]); initial values of outputs, states and
/// derivatives follow parameters and inputs, so InitialUnknowns leave `dependencies` out.
fn write_structure<M: Model>(
    x: &mut Xml,
    table: &Table<M>,
    fmi: Fmi,
    index: &Index,
    structure: M::Structure,
) -> Result<()> {
    let outputs: Vec<u32> = table.iter().filter(|v| v.spec.causality == Causality::Output).map(|v| v.vr).collect();
    let derivatives = table.derivative_references();
    let states = table.state_references();
    let mut initial: Vec<u32> = outputs.iter().chain(&derivatives).chain(&states).copied().collect();
    initial.sort_unstable();
    initial.dedup();
    let output_dependencies = (!M::MODEL_EXCHANGE).then(String::new);
    let dependencies = |vrs: &[u32]| vrs.iter().map(|&vr| index.reference(vr, fmi)).collect::<Vec<_>>().join(" ");
    x.open("ModelStructure", &[])?;
    let unknown = |x: &mut Xml, element: &str, vr: u32, deps: Option<&str>| {
        let key = if fmi == Fmi::V2 { "index" } else { "valueReference" };
        let reference = index.reference(vr, fmi);
        let mut attrs = vec![(key, reference.as_str())];
        if let Some(d) = deps {
            attrs.push(("dependencies", d));
        }
        x.empty(element, &attrs)
    };
    let (output, derivative, initial_unknown) = match fmi {
        Fmi::V2 => ("Unknown", "Unknown", "Unknown"),
        Fmi::V3 => ("Output", "ContinuousStateDerivative", "InitialUnknown"),
    };
    if fmi == Fmi::V2 {
        x.open("Outputs", &[])?;
    }
    for &vr in &outputs {
        unknown(x, output, vr, output_dependencies.as_deref())?;
    }
    if fmi == Fmi::V2 {
        x.close("Outputs")?;
        if !derivatives.is_empty() {
            x.open("Derivatives", &[])?;
        }
    }
    for (k, &vr) in derivatives.iter().enumerate() {
        let deps = M::dependencies(structure, table, k).map(|d| dependencies(&d));
        unknown(x, derivative, vr, deps.as_deref())?;
    }
    if fmi == Fmi::V2 {
        if !derivatives.is_empty() {
            x.close("Derivatives")?;
        }
        x.open("InitialUnknowns", &[])?;
    }
    for &vr in &initial {
        unknown(x, initial_unknown, vr, None)?;
    }
    if fmi == Fmi::V2 {
        x.close("InitialUnknowns")?;
    } else {
        // FMI 3.0 names the event indicators (FMI 2.0 only counts them).
        for vr in table.indicator_references() {
            unknown(x, "EventIndicator", vr, None)?;
        }
    }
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
        let xml = model_description::<UavFormation>(structure, Fmi::V2).expect("xml");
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
        let xml = model_description::<UavFormation>(Uavs(2), Fmi::V2).expect("xml");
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
