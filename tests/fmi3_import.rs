//! The FMI 3.0 archives and rust-fmi's importer (`fmi` 0.8, feature `fmi3`).
//!
//! rust-fmi 0.8 cannot load them: its FMI 3.0 schema has no `unit` attribute on `<Float64>`
//! and refuses unknown attributes, although FMI 3.0 (section 2.4.7.5, `unit` of Float64) allows
//! it and `fmpy validate` and `fmutool -check` accept the archives. Dropping the units would
//! break every other importer's unit handling, so the archives keep them; this test pins the
//! importer's behaviour, so that it fails (and the FMI 3.0 runs move into this file) when a
//! rust-fmi release reads them. The FMI 3.0 runs are checked through fmpy meanwhile
//! (tests/python/test_fmi3.py: bit-identical to FMI 2.0).

use fmi::fmi3::import::Fmi3Import;
use std::path::PathBuf;

#[test]
fn rust_fmi_0_8_refuses_the_unit_of_a_float64() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/fmu/fmi3/UavFormation.fmu");
    assert!(path.is_file(), "{} is missing: build it with `cargo run --release --bin build_fmu`", path.display());
    let xml = {
        use std::io::Read;
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).expect("open")).expect("zip");
        let mut s = String::new();
        zip.by_name("modelDescription.xml").expect("modelDescription.xml").read_to_string(&mut s).expect("read");
        s
    };
    assert!(xml.contains(r#"<Float64 name="V0""#) && xml.contains(r#"unit="m/s""#), "the Float64s carry units");
    match fmi::import::from_path::<Fmi3Import>(&path) {
        Ok(_) => panic!("rust-fmi now reads the FMI 3.0 archive: move the FMI 3.0 runs into this test"),
        Err(e) => {
            let text = format!("{e:?}");
            assert!(text.contains("UnknownField") && text.contains("unit"), "a different refusal: {text}");
        }
    }
}
