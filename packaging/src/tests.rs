use super::*;
use fmi_export::Model;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace root").to_path_buf()
}

fn crates(package: &str) -> Vec<licenses::CrateLicense> {
    let platform = licenses::host_triple().expect("host triple");
    licenses::crates_of(&root().join("Cargo.toml"), package, "fmu", &platform).expect("crates")
}

/// `cargo tree -e normal -p PACKAGE --features fmu`, as a user types it (the host's platform,
/// the default tree format): (name, version) of every crate it lists.
fn cargo_tree(package: &str) -> BTreeSet<(String, String)> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(root())
        .args(["tree", "-q", "-e", "normal", "-p", package, "--features", "fmu"])
        .output()
        .expect("cargo tree");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout)
        .expect("utf-8")
        .lines()
        .filter_map(|l| {
            // "│   ├── serde v1.0.230 (*)": the tree's drawing, then name and version.
            let mut words = l.split_whitespace().skip_while(|w| !w.starts_with(|c: char| c.is_ascii_alphanumeric()));
            Some((words.next()?.to_string(), words.next()?.strip_prefix('v')?.to_string()))
        })
        .collect()
}

#[test]
fn licence_file_names() {
    for name in ["LICENSE", "LICENSE-MIT", "license.md", "LICENCE.txt", "COPYING", "UNLICENSE", "NOTICE"] {
        assert!(licenses::is_license_file(name), "{name}");
    }
    for name in ["README.md", "Cargo.toml", "src", "MIT-LICENSE"] {
        assert!(!licenses::is_license_file(name), "{name}");
    }
}

/// The crates are exactly those of `cargo tree -e normal -p PACKAGE --features fmu`, for both
/// models; crates that only dev dependencies' features pull into the workspace (getrandom, through
/// proptest's rand) are not among them.
#[test]
fn the_crates_are_cargo_trees() {
    for package in ["uav_formation", "moving_target"] {
        let ours: BTreeSet<_> = crates(package).into_iter().map(|c| (c.name, c.version)).collect();
        assert_eq!(ours, cargo_tree(package), "{package}");
        assert!(ours.iter().all(|(name, _)| name != "getrandom"), "{package}");
    }
}

/// Build and dev dependencies are not followed; the library's own dependencies come with their
/// published licence texts; a crate without a licence file is said to have none.
#[test]
fn licence_texts_of_the_formation() {
    let crates = crates("uav_formation");
    let named = |n: &str| crates.iter().find(|c| c.name == n).unwrap_or_else(|| panic!("{n} missing"));
    for absent in ["bindgen", "cc", "proptest", "tempfile", "quick-xml", "zip", "clap"] {
        assert!(crates.iter().all(|c| c.name != absent), "{absent} is not compiled into the library");
    }
    let text = |c: &licenses::CrateLicense, file: &str| {
        let (_, bytes) = c.files.iter().find(|(n, _)| n == file).unwrap_or_else(|| panic!("{} has no {file}", c.name));
        String::from_utf8(bytes.clone()).expect("utf-8")
    };
    let serde = named("serde");
    assert_eq!(serde.license.as_deref(), Some("MIT OR Apache-2.0"));
    assert!(text(serde, "LICENSE-MIT").contains("Permission is hereby granted"));
    assert!(text(serde, "LICENSE-APACHE").contains("Apache License"));
    assert!(text(named("nalgebra"), "LICENSE").contains("Apache License"));
    assert!(named("serde_derive").proc_macro && !serde.proc_macro);
    assert_eq!(named("uav_formation").source, "workspace");

    let own = licenses::Own { model: "UavFormation", license: "MIT OR Apache-2.0", copyright: "Copyright (c) 2026 X" };
    let files = licenses::documentation_files(&crates, own, "uav_formation", "x86_64");
    let (index_path, index) = &files[0];
    assert_eq!(index_path, "documentation/licenses/license.txt");
    let index = String::from_utf8(index.clone()).expect("utf-8");
    assert!(index.starts_with(
        "UavFormation: licence information\n\nUavFormation is licensed under MIT OR Apache-2.0. Copyright (c) 2026 X.\n"
    ));
    for c in &crates {
        assert!(index.contains(&format!("\n{} {} (", c.name, c.version)), "{} not in the index", c.name);
        for (name, _) in &c.files {
            let path = format!("{}/{}/{name}", licenses::FOLDER, c.folder());
            assert!(files.iter().any(|(p, _)| *p == path), "{path} listed but not written");
            assert!(index.contains(&format!("  {}/{name}\n", c.folder())));
        }
    }
    // fmi-sys publishes no licence file (only its manifest's SPDX expression).
    let fmi_sys = named("fmi-sys");
    assert!(fmi_sys.files.is_empty());
    let entry = &index[index.find("\nfmi-sys ").expect("fmi-sys in the index")..];
    assert!(entry.contains("licence: MIT OR Apache-2.0\n  no licence file in the package"), "{entry}");
    assert_eq!(files.len(), 1 + crates.iter().map(|c| c.files.len()).sum::<usize>());
}

/// UavFormation's documentation has its figure and the licences; MovingTarget has no figure.
#[test]
fn documentation_of_each_model() {
    let formation = Documentation::of(&root(), &uav_formation::UavFormation::INFO).expect("documentation");
    let (src, caption) = formation.attachments().figure.expect("a figure");
    let (_, png) = formation.files.iter().find(|(p, _)| *p == format!("documentation/{src}")).expect("figure file");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(caption.contains("UAV 3 lost at 300 s"));
    assert_eq!(formation.attachments().licenses, Some("licenses/license.txt"));
    let (_, index) = &formation.files[0];
    assert!(String::from_utf8_lossy(index).starts_with("UavFormation: licence information"));
    let target = Documentation::of(&root(), &moving_target::MovingTarget::INFO).expect("documentation");
    assert!(target.attachments().figure.is_none());
    assert!(target.files.iter().all(|(p, _)| p.starts_with("documentation/licenses/")));
}
