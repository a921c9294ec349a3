//! The system's checks refuse what a tool would fail on; the documents say what the system says;
//! the archive is byte-for-byte reproducible. The engines themselves load the written files in
//! tests/python/test_systems.py.

use super::*;
use crate::archive::{Entry, archive_time, civil_from_days, zip_bytes};
use fmi_export::Model;
use moving_target::MovingTarget;
use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};
use uav_formation::UavFormation;
use zip::DateTime;

fn target() -> Component {
    Component::of::<MovingTarget>(TARGET, MovingTarget::structure())
}

fn formation() -> Component {
    Component::of::<UavFormation>(FORMATION, UavFormation::structure())
}

fn project() -> System {
    uav_formation_system(target(), formation()).expect("the project's system is valid")
}

fn attr(e: &BytesStart<'_>, name: &str) -> String {
    e.try_get_attribute(name)
        .ok()
        .flatten()
        .map(|a| a.normalized_value(quick_xml::XmlVersion::Implicit1_0).expect("escaped").to_string())
        .unwrap_or_default()
}

/// (element name, attributes) of every start or empty element, in document order.
fn elements(xml: &str) -> Vec<(String, BytesStart<'static>)> {
    let mut reader = Reader::from_str(xml);
    let mut out = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => out.push((e.name().as_ref().to_string(), e.into_owned())),
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

fn named<'a>(els: &'a [(String, BytesStart<'static>)], name: &str) -> Vec<&'a BytesStart<'static>> {
    els.iter().filter(|(n, _)| n == name).map(|(_, e)| e).collect()
}

#[test]
fn the_project_system_connects_the_target_and_sets_what_the_paper_needs() {
    let s = project();
    assert_eq!(
        s.parameter_sets.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(),
        ["nominal", "paper_no_adaptation", "paper_adaptation"]
    );
    let value = |set: &str, c: &str, n: &str| {
        s.parameter_set(set).unwrap().of(c).into_iter().find(|(m, _)| *m == n).map(|(_, v)| v).unwrap()
    };
    assert_eq!(value("nominal", FORMATION, "lost_uav"), Value::Integer(0));
    assert_eq!(value("paper_no_adaptation", FORMATION, "lost_uav"), Value::Integer(3));
    assert_eq!(value("paper_no_adaptation", FORMATION, "adaptation"), Value::Integer(0));
    assert_eq!(value("paper_adaptation", FORMATION, "adaptation"), Value::Integer(1));
    for set in ["nominal", "paper_no_adaptation", "paper_adaptation"] {
        assert_eq!(value(set, FORMATION, "loss_time"), Value::Real(300.0));
        assert_eq!(value(set, FORMATION, "uav_model"), Value::Integer(1), "kinematic");
        assert_eq!(value(set, TARGET, "motion"), Value::Integer(1), "constant_velocity");
        assert_eq!(value(set, TARGET, "speed"), Value::Real(3.0));
    }
    let f = s.component(FORMATION).unwrap();
    let connectors: Vec<&str> = s.connectors(f).iter().map(|v| v.name.as_str()).collect();
    assert_eq!(&connectors[..4], ["target_north", "target_east", "target_velocity_north", "target_velocity_east"]);
    assert_eq!(connectors.len(), 4 + 10 * 4 + 3, "ten outputs per UAV (N = 4) and three of the formation");
    assert!(connectors.contains(&"uav[4].airspeed") && connectors.contains(&"E"));
    assert_eq!(s.experiment, Experiment { start_time: 0.0, stop_time: 900.0, step_size: 0.1 });
}

#[test]
fn a_set_that_the_fmu_would_refuse_is_refused_with_the_rule() {
    let base = project().parameter_sets;
    let with = |f: &dyn Fn(&mut ParameterSet)| {
        let mut sets = base.clone();
        f(&mut sets[1]);
        let s = project();
        System::new(&s.name, &s.description, vec![target(), formation()], s.connections, sets, s.experiment)
            .err()
            .expect("refused")
    };
    let set_value = |set: &mut ParameterSet, name: &str, v: Value| {
        set.values.iter_mut().find(|(_, n, _)| n == name).unwrap().2 = v;
    };
    let e = with(&|s| set_value(s, "lost_uav", Value::Integer(5)));
    assert!(e.contains("paper_no_adaptation") && e.contains("0 <= lost_uav <= 4"), "{e}");
    let e = with(&|s| set_value(s, "uav_model", Value::Integer(7)));
    assert!(e.contains("uav_model"), "{e}");
    let e = with(&|s| set_value(s, "speed", Value::Real(-1.0)));
    assert!(e.contains("speed >= 0"), "{e}");
    let e = with(&|s| set_value(s, "lost_uav", Value::Real(3.0)));
    assert!(e.contains("lost_uav is a Integer variable"), "{e}");
    let e = with(&|s| s.values.push((FORMATION.into(), "alive_count".into(), Value::Integer(3))));
    assert!(e.contains("does not give the same variables"), "{e}");
    let e = with(&|s| s.values.retain(|(_, n, _)| n != "speed"));
    assert!(e.contains("does not give the same variables"), "{e}");
    let e = with(&|s| s.name = "nominal".into());
    assert!(e.contains("unique"), "{e}");
    // Every set, changed alike, reaches the model's own checks.
    let f = formation();
    assert!(f.check_values(&[("alive_count", Value::Integer(3))]).unwrap_err().contains("cannot be set"));
    assert!(f.check_values(&[("no_such", Value::Integer(3))]).unwrap_err().contains("no variable no_such"));
    assert!(f.check_values(&[("lost_uav", Value::Integer(4))]).is_ok());
}

#[test]
fn connections_go_from_an_output_to_one_input_of_the_same_type() {
    let s = project();
    let refuse = |from: (&str, &str), to: (&str, &str)| {
        let mut connections = s.connections.clone();
        connections.push(Connection { from: Endpoint::new(from.0, from.1), to: Endpoint::new(to.0, to.1) });
        System::new("x", "", vec![target(), formation()], connections, s.parameter_sets.clone(), s.experiment)
            .err()
            .expect("refused")
    };
    assert!(refuse((TARGET, "north"), (FORMATION, "uav[1].north")).contains("from an output to an input"));
    assert!(refuse((FORMATION, "target_east"), (FORMATION, "target_north")).contains("from an output to an input"));
    assert!(refuse((TARGET, "east"), (FORMATION, "target_north")).contains("connected twice"));
    assert!(refuse((FORMATION, "alive_count"), (FORMATION, "uav[1].failed")).contains("joins a Integer to a Boolean"));
    assert!(refuse((TARGET, "nope"), (FORMATION, "wind_north")).contains("no variable nope"));
    assert!(refuse(("nobody", "north"), (FORMATION, "wind_north")).contains("no component nobody"));
    let two = System::new("x", "", vec![target(), target()], vec![], s.parameter_sets.clone(), s.experiment);
    assert!(two.err().unwrap().contains("two components"));
    let mut e = s.experiment;
    e.step_size = 1e-10 * 1.5;
    let odd = System::new("x", "", vec![target(), formation()], vec![], s.parameter_sets.clone(), e);
    assert!(odd.err().unwrap().contains("whole nanoseconds"));
}

#[test]
fn the_ssd_binds_every_set_with_the_default_first_and_last_and_names_what_the_archive_holds() {
    let s = project();
    let xml = ssp::ssd(&s).unwrap();
    let els = elements(&xml);
    let root = named(&els, "ssd:SystemStructureDescription");
    assert_eq!(attr(root[0], "version"), "1.0");
    let components = named(&els, "ssd:Component");
    assert_eq!(
        components.iter().map(|c| attr(c, "source")).collect::<Vec<_>>(),
        ["resources/MovingTarget.fmu", "resources/UavFormation.fmu"]
    );
    let bindings: Vec<String> = named(&els, "ssd:ParameterBinding").iter().map(|b| attr(b, "source")).collect();
    let per_component = |c: &str| {
        let sets = ["nominal", "paper_no_adaptation", "paper_adaptation", "nominal"];
        sets.iter().map(|set| format!("resources/{c}.{set}.ssv")).collect::<Vec<_>>()
    };
    assert_eq!(bindings, [per_component(TARGET), per_component(FORMATION)].concat());
    let connections: Vec<(String, String)> = named(&els, "ssd:Connection")
        .iter()
        .map(|c| {
            (
                format!("{}.{}", attr(c, "startElement"), attr(c, "startConnector")),
                format!("{}.{}", attr(c, "endElement"), attr(c, "endConnector")),
            )
        })
        .collect();
    assert_eq!(connections.len(), 4);
    assert_eq!(connections[0], ("target.north".into(), "formation.target_north".into()));
    assert_eq!(connections[3], ("target.velocity_east".into(), "formation.target_velocity_east".into()));
    // Each connection names connectors declared with a type (Ecos compares the types).
    let connectors = named(&els, "ssd:Connector");
    assert!(connectors.iter().any(|c| attr(c, "name") == "target_velocity_east" && attr(c, "kind") == "input"));
    assert_eq!(
        named(&els, "ssc:Real").len() + named(&els, "ssc:Integer").len() + named(&els, "ssc:Boolean").len(),
        connectors.len()
    );
    assert_eq!(attr(named(&els, "osp:FixedStepAlgorithm")[0], "baseStepSize"), "0.1");

    let ssv = ssp::ssv(s.parameter_set("paper_adaptation").unwrap(), FORMATION).unwrap();
    let els = elements(&ssv);
    assert_eq!(attr(named(&els, "ssv:ParameterSet")[0], "name"), "paper_adaptation");
    let names: Vec<String> = named(&els, "ssv:Parameter").iter().map(|p| attr(p, "name")).collect();
    assert_eq!(names, ["uav_model", "lost_uav", "loss_time", "adaptation"]);
    assert_eq!(attr(named(&els, "ssv:Real")[0], "value"), "300.0");
    assert_eq!(named(&els, "ssv:Integer").iter().map(|i| attr(i, "value")).collect::<Vec<_>>(), ["1", "3", "1"]);
}

#[test]
fn the_osp_structure_carries_the_set_as_initial_values_and_the_four_connections() {
    let s = project();
    let xml = osp::system_structure(&s, s.parameter_set("paper_no_adaptation").unwrap()).unwrap();
    let els = elements(&xml);
    assert_eq!(attr(named(&els, "OspSystemStructure")[0], "version"), "0.1");
    let simulators: Vec<(String, String)> =
        named(&els, "Simulator").iter().map(|e| (attr(e, "name"), attr(e, "source"))).collect();
    assert_eq!(
        simulators,
        [("target".to_string(), "MovingTarget.fmu".to_string()), ("formation".into(), "UavFormation.fmu".into())]
    );
    let initial: Vec<String> = named(&els, "InitialValue").iter().map(|e| attr(e, "variable")).collect();
    assert_eq!(initial, ["motion", "speed", "uav_model", "lost_uav", "loss_time", "adaptation"]);
    assert_eq!(named(&els, "VariableConnection").len(), 4);
    let ends: Vec<String> =
        named(&els, "Variable").iter().map(|e| format!("{}.{}", attr(e, "simulator"), attr(e, "name"))).collect();
    assert_eq!(&ends[..2], ["target.north", "formation.target_north"]);
    assert!(xml.contains("<BaseStepSize>0.1</BaseStepSize>"), "{xml}");
    assert_eq!(osp::file_for("paper_adaptation"), "OspSystemStructure.paper_adaptation.xml");
}

#[test]
fn archive_times_come_from_source_date_epoch_within_the_zip_range() {
    assert_eq!(civil_from_days(0), (1970, 1, 1));
    assert_eq!(civil_from_days(19_675), (2023, 11, 14));
    assert_eq!(civil_from_days(11_016), (2000, 2, 29));
    assert_eq!(civil_from_days(-1), (1969, 12, 31));
    let t = |s: Option<&str>| archive_time(s).map(|t| t.to_string());
    assert_eq!(t(None).unwrap(), "1980-01-01 00:00:00");
    assert_eq!(t(Some("1700000000")).unwrap(), "2023-11-14 22:13:20");
    assert_eq!(t(Some("1700000001")).unwrap(), "2023-11-14 22:13:20", "zip times have even seconds");
    assert_eq!(t(Some(" 0\n")).unwrap(), "1980-01-01 00:00:00", "before 1980: the first zip time");
    assert_eq!(t(Some("99999999999")).unwrap(), "2107-12-31 23:59:58", "after 2107: the last one");
    assert!(t(Some("yesterday")).unwrap_err().contains("SOURCE_DATE_EPOCH"));
}

#[test]
fn an_archive_is_reproducible_and_reads_back() {
    let entries = || {
        vec![
            Entry::text("SystemStructure.ssd", "<a/>".into()),
            Entry::directory("resources/"),
            Entry::stored("resources/x.fmu", vec![7; 1000]),
        ]
    };
    let t = archive_time(Some("1700000000")).unwrap();
    let a = zip_bytes(&entries(), t).unwrap();
    assert_eq!(a, zip_bytes(&entries(), t).unwrap(), "same inputs, same bytes");
    assert_ne!(a, zip_bytes(&entries(), DateTime::default()).unwrap(), "the time is in the bytes");
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(&a)).unwrap();
    let names: Vec<String> = (0..z.len()).map(|i| z.by_index(i).unwrap().name().unwrap().to_string()).collect();
    assert_eq!(names, ["SystemStructure.ssd", "resources/", "resources/x.fmu"]);
    let fmu = z.by_name("resources/x.fmu").unwrap();
    assert_eq!((fmu.compression(), fmu.size()), (zip::CompressionMethod::Stored, 1000));
    assert_eq!(fmu.last_modified().unwrap().to_string(), "2023-11-14 22:13:20");
}

#[test]
fn an_fmu_of_another_build_is_refused() {
    let fmu = |guid: &str| {
        let md = format!("<fmiModelDescription fmiVersion=\"2.0\" guid=\"{guid}\"/>");
        zip_bytes(&[Entry::text("modelDescription.xml", md)], DateTime::default()).unwrap()
    };
    let f = formation();
    assert!(archive::check_guid(&fmu(&f.guid), &f.guid).is_ok());
    assert!(
        archive::check_guid(&fmu("{00000000-0000-0000-0000-000000000000}"), &f.guid)
            .unwrap_err()
            .contains("another build")
    );
    assert!(archive::check_guid(b"not a zip", &f.guid).is_err());
}

#[test]
fn write_puts_the_osp_files_and_the_archive_next_to_the_fmus() {
    let s = project();
    let dir = std::env::temp_dir().join(format!("systems-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for c in &s.components {
        let md = format!("<fmiModelDescription guid=\"{}\"/>", c.guid);
        let bytes = zip_bytes(&[Entry::text("modelDescription.xml", md)], DateTime::default()).unwrap();
        std::fs::write(dir.join(c.file()), bytes).unwrap();
    }
    let written = write(&s, &dir, DateTime::default()).unwrap();
    let names: Vec<String> = written.iter().map(|p| p.file_name().unwrap().to_string_lossy().into()).collect();
    assert_eq!(
        names,
        [
            "OspSystemStructure.xml",
            "OspSystemStructure.paper_no_adaptation.xml",
            "OspSystemStructure.paper_adaptation.xml",
            "UavFormationSystem.ssp"
        ]
    );
    let first = std::fs::read(dir.join("UavFormationSystem.ssp")).unwrap();
    write(&s, &dir, DateTime::default()).unwrap();
    assert_eq!(first, std::fs::read(dir.join("UavFormationSystem.ssp")).unwrap(), "a rebuild gives the same archive");
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(&first)).unwrap();
    let fmu = dir.join("UavFormation.fmu");
    let mut inside = Vec::new();
    std::io::Read::read_to_end(&mut z.by_name("resources/UavFormation.fmu").unwrap(), &mut inside).unwrap();
    assert_eq!(inside, std::fs::read(&fmu).unwrap(), "the FMU is the built file, byte for byte");
    assert_eq!(z.len(), 1 + 1 + 2 + 3 * 2, "the SSD, resources/, two FMUs, six SSVs");
    // A stale FMU (another GUID) stops the write.
    std::fs::write(
        &fmu,
        zip_bytes(&[Entry::text("modelDescription.xml", "<x guid=\"{1}\"/>".into())], DateTime::default()).unwrap(),
    )
    .unwrap();
    assert!(write(&s, &dir, DateTime::default()).unwrap_err().contains("another build"));
    std::fs::remove_dir_all(&dir).unwrap();
}
