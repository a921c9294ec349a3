//! What the FMU libraries export: exactly the functions of the FMI standards they serve (one
//! library serves the FMI 2.0 and the FMI 3.0 archive), nothing else (fmi-sys compiles an
//! importer-side logger, `callback_log`, that must not leak out).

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
    let mut names: BTreeSet<String> = fmi_export::fmi2::Call::ALL.iter().map(|c| c.name().to_string()).collect();
    names.extend(["fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate"].map(String::from));
    names
}

/// The 75 functions of FMI 3.0: the 71 that take an instance and the four that do not.
fn fmi3_functions() -> BTreeSet<String> {
    let mut names: BTreeSet<String> = fmi_export::fmi3::Call::ALL.iter().map(|c| c.name().to_string()).collect();
    let creation = ["fmi3GetVersion", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation"];
    names.extend(creation.into_iter().chain(["fmi3InstantiateScheduledExecution"]).map(String::from));
    names
}

#[test]
fn each_library_exports_the_fmi2_and_fmi3_functions_and_nothing_else() {
    let (fmi2, fmi3) = (fmi2_functions(), fmi3_functions());
    assert_eq!((fmi2.len(), fmi3.len()), (44, 75));
    let expected: BTreeSet<String> = fmi2.union(&fmi3).cloned().collect();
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

/// The glibc symbol versions a library needs, from the version-needed names in its dynamic
/// string table ("GLIBC_2.14", ...), as (major, minor).
fn glibc_versions(elf: &object::File<'_>) -> Vec<(u32, u32)> {
    use object::ObjectSection;
    let dynstr = elf.section_by_name(".dynstr").expect("a dynamic string table");
    let data = dynstr.data().expect("its bytes");
    data.split(|&b| b == 0)
        .filter_map(|s| std::str::from_utf8(s).ok()?.strip_prefix("GLIBC_").map(String::from))
        .filter_map(|v| {
            let mut parts = v.split('.').map(|p| p.parse::<u32>().ok());
            Some((parts.next()??, parts.next().flatten().unwrap_or(0)))
        })
        .collect()
}

/// Both libraries load on glibc 2.17 or newer (manylinux2014: RHEL 7, Ubuntu 14.04, Debian 8):
/// no symbol version above GLIBC_2.17. (A native build on this machine needs GLIBC_2.35, for
/// `hypot`; build_fmu links with zig against glibc 2.17 unless --native is given.)
#[test]
fn each_library_loads_on_glibc_2_17() {
    for name in ["UavFormation", "MovingTarget"] {
        let bytes = library(name);
        let elf = object::File::parse(&*bytes).expect("an ELF shared object");
        let versions = glibc_versions(&elf);
        assert!(!versions.is_empty(), "{name}: no GLIBC versions found: the check would be vacuous");
        let newest = versions.iter().max().copied().unwrap_or_default();
        assert!(newest <= (2, 17), "{name} needs GLIBC_{}.{}", newest.0, newest.1);
    }
}

/// The libraries are never unloaded while instances live (`-z nodelete`): the registry of live
/// instances is in their static memory, and Ecos closes and reopens a library between two
/// instantiations.
#[test]
fn each_library_is_marked_nodelete() {
    use object::read::elf::{Dyn, FileHeader};
    for name in ["UavFormation", "MovingTarget"] {
        let bytes = library(name);
        let elf = object::read::elf::ElfFile64::<object::Endianness>::parse(&*bytes).expect("ELF64");
        let endian = elf.endian();
        let header = elf.elf_header();
        let sections = header.sections(endian, &*bytes).expect("sections");
        let (dynamic, _) = sections.dynamic(endian, &*bytes).expect("dynamic section").expect("a dynamic section");
        let flags_1 = dynamic
            .iter()
            .find(|d| d.d_tag(endian) == u64::from(object::elf::DT_FLAGS_1))
            .map(|d| d.d_val(endian))
            .unwrap_or(0);
        assert_ne!(flags_1 & u64::from(object::elf::DF_1_NODELETE), 0, "{name}: DF_1_NODELETE not set");
    }
}
