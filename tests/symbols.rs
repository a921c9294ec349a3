//! What the FMU libraries export: exactly the functions of the FMI standard they serve, nothing
//! else (fmi-sys compiles an importer-side logger, `callback_log`, that must not leak out).

use fmi_export::fmi2::Call;
use object::{Object, ObjectSymbol};
use std::collections::BTreeSet;
use std::io::Read;
use std::path::PathBuf;

fn fmu(name: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target").join("fmu").join(format!("{name}.fmu"));
    assert!(path.is_file(), "{} is missing: build it with `cargo run --release --bin build_fmu`", path.display());
    path
}

/// The linux64 library inside an FMU.
fn library(name: &str) -> Vec<u8> {
    let file = std::fs::File::open(fmu(name)).expect("open the FMU");
    let mut zip = zip::ZipArchive::new(file).expect("an FMU is a zip archive");
    let mut entry = zip.by_name(&format!("binaries/linux64/{name}.so")).expect("the linux64 library");
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).expect("read the library");
    bytes
}

/// The 44 functions of FMI 2.0: the 41 that take an instance (the list `Call` is generated from)
/// and the three that do not.
fn fmi2_functions() -> BTreeSet<String> {
    let mut names: BTreeSet<String> = Call::ALL.iter().map(|c| c.name().to_string()).collect();
    names.extend(["fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate"].map(String::from));
    names
}

#[test]
fn each_library_exports_the_fmi2_functions_and_nothing_else() {
    let expected = fmi2_functions();
    assert_eq!(expected.len(), 44);
    for name in ["UavFormation", "MovingTarget"] {
        let bytes = library(name);
        let elf = object::File::parse(&*bytes).expect("an ELF shared object");
        let exported: BTreeSet<String> = elf
            .dynamic_symbols()
            .filter(|s| s.is_definition() && s.is_global())
            .filter_map(|s| s.name().ok().map(String::from))
            .collect();
        let stray: Vec<_> = exported.difference(&expected).collect();
        let missing: Vec<_> = expected.difference(&exported).collect();
        assert!(stray.is_empty() && missing.is_empty(), "{name}: stray exports {stray:?}, missing {missing:?}");
    }
}
