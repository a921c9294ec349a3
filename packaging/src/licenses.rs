//! The licence texts of the crates compiled into a model's library.
//!
//! The crates are the packages of the library's normal dependency graph for the build's platform
//! and features, as `cargo tree -e normal` resolves it: the model's package and, transitively,
//! every normal dependency. Build dependencies (build scripts) and dev dependencies are not
//! compiled into the library and are not followed; proc-macro crates are (they generate code of
//! the library). `cargo metadata` then gives each package's manifest: its SPDX expression and
//! its folder. Each crate's licence files
//! (`LICENSE*`, `LICENCE*`, `COPYING*`, `UNLICENSE*`, `NOTICE*`, the manifest's `license-file`)
//! are copied as published from its manifest directory (the cargo registry's copy, or the
//! workspace for path dependencies); a crate without any gets its SPDX expression and a note
//! saying so.

use cargo_metadata::{MetadataCommand, Package};
use std::collections::BTreeSet;
use std::fmt::Write;
use std::path::Path;
use std::process::Command;

/// Folder of the licence texts inside the FMU.
pub const FOLDER: &str = "documentation/licenses";
/// The entry point of the licence information, relative to documentation/: the name FMI 3.0
/// gives it (`documentation/licenses/license.{txt|html}`), used in FMI 2.0 archives too.
pub const INDEX: &str = "licenses/license.txt";

/// One crate of the graph and its licence.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CrateLicense {
    pub name: String,
    pub version: String,
    /// The manifest's `license` (an SPDX expression), if it has one.
    pub license: Option<String>,
    /// A proc-macro crate: it runs in the compiler and generates code of the library.
    pub proc_macro: bool,
    /// Where it comes from: `crates.io`, another source, or `workspace` for a path dependency.
    pub source: String,
    /// Its licence files: (file name, contents), sorted by name.
    pub files: Vec<(String, Vec<u8>)>,
}

impl CrateLicense {
    /// The crate's folder under [`FOLDER`].
    pub fn folder(&self) -> String {
        format!("{}-{}", self.name, self.version)
    }
}

/// The platform the library is built for: rustc's host triple (build_fmu builds for its own
/// machine; the portable Linux build only adds a glibc version to the same triple).
pub fn host_triple() -> Result<String, String> {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(&rustc).arg("-vV").output().map_err(|e| format!("cannot run {rustc} -vV: {e}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines()
        .find_map(|l| l.strip_prefix("host: "))
        .map(|h| h.trim().to_string())
        .ok_or_else(|| format!("{rustc} -vV names no host triple"))
}

/// The crates compiled into `package`'s library when it is built with `features` for
/// `platform`: (name, version) of every package `cargo tree -e normal` lists. cargo tree resolves
/// the features as that build does (only the package's own normal graph, no dev units), which the
/// workspace-wide graph of `cargo metadata` does not: there the features other members and dev
/// dependencies enable add crates (e.g. getrandom) that the library never compiles.
pub fn compiled_crates(
    manifest: &Path,
    package: &str,
    features: &str,
    platform: &str,
) -> Result<BTreeSet<(String, String)>, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(&cargo)
        .arg("tree")
        .arg("--manifest-path")
        .arg(manifest)
        .args(["-q", "-e", "normal", "-p", package, "--features", features, "--target", platform])
        .args(["--prefix", "none", "--format", "{p}"])
        .output()
        .map_err(|e| format!("cannot run {cargo} tree: {e}"))?;
    if !out.status.success() {
        return Err(format!("cargo tree -p {package}: {}", String::from_utf8_lossy(&out.stderr).trim()));
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let mut words = l.split_whitespace();
            match (words.next(), words.next().and_then(|v| v.strip_prefix('v'))) {
                (Some(name), Some(version)) => Ok((name.to_string(), version.to_string())),
                _ => Err(format!("cargo tree: unexpected line {l:?}")),
            }
        })
        .collect()
}

/// Whether a file name is a licence file: `LICENSE*`, `LICENCE*`, `COPYING*`, `UNLICENSE*` or
/// `NOTICE*` (case-insensitive; NOTICE files are what Apache-2.0 asks to pass on).
pub fn is_license_file(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    ["license", "licence", "copying", "unlicense", "notice"].iter().any(|p| lower.starts_with(p))
}

/// The licence files of `package`, read from its manifest directory.
fn license_files(package: &Package) -> Result<Vec<(String, Vec<u8>)>, String> {
    let dir = package.manifest_path.parent().ok_or_else(|| format!("{}: manifest without a folder", package.name))?;
    let mut names = BTreeSet::new();
    let listing = std::fs::read_dir(dir).map_err(|e| format!("cannot list {dir}: {e}"))?;
    for entry in listing {
        let entry = entry.map_err(|e| format!("cannot list {dir}: {e}"))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if is_license_file(&name) && entry.path().is_file() {
            names.insert(name);
        }
    }
    if let Some(file) = &package.license_file {
        // The manifest's own licence file, which may live in a subfolder or under another name.
        names.insert(file.as_str().to_string());
    }
    names
        .into_iter()
        .map(|name| {
            let path = dir.join(&name);
            let bytes = std::fs::read(&path).map_err(|e| format!("cannot read {path}: {e}"))?;
            // A subfolder's file is stored flat, by its own name.
            let flat = Path::new(&name).file_name().map_or(name.clone(), |f| f.to_string_lossy().into_owned());
            Ok((flat, bytes))
        })
        .collect()
}

/// The crates compiled into `package`'s library (built with `features` for `platform`, see
/// [`compiled_crates`]) and their licences, read from the packages `cargo metadata` describes.
pub fn crates_of(manifest: &Path, package: &str, features: &str, platform: &str) -> Result<Vec<CrateLicense>, String> {
    let compiled = compiled_crates(manifest, package, features, platform)?;
    let metadata = MetadataCommand::new().manifest_path(manifest).exec().map_err(|e| format!("cargo metadata: {e}"))?;
    compiled
        .iter()
        .map(|(name, version)| {
            let mut matching =
                metadata.packages.iter().filter(|p| p.name.as_str() == name && p.version.to_string() == *version);
            let p = match (matching.next(), matching.next()) {
                (Some(p), None) => p,
                (None, _) => return Err(format!("{name} {version} is not in cargo metadata")),
                (Some(_), Some(_)) => return Err(format!("{name} {version} comes from several sources")),
            };
            let source = match &p.source {
                None => "workspace".to_string(),
                Some(s) if s.is_crates_io() => "crates.io".to_string(),
                Some(s) => s.repr.clone(),
            };
            Ok(CrateLicense {
                name: name.clone(),
                version: version.clone(),
                license: p.license.clone(),
                proc_macro: p.targets.iter().any(|t| t.is_proc_macro()),
                source,
                files: license_files(p)?,
            })
        })
        .collect()
}

/// What the FMU says of its own licence (its ModelInfo).
#[derive(Clone, Copy, Debug)]
pub struct Own<'a> {
    pub model: &'a str,
    pub license: &'a str,
    pub copyright: &'a str,
}

/// The files of [`FOLDER`]: the entry point `license.txt` (the FMU's own licence, then every
/// crate with its version, SPDX expression and files) and each crate's licence files under
/// `<name>-<version>/`. `package` is the cargo package the library is built from.
pub fn documentation_files(
    crates: &[CrateLicense],
    own: Own<'_>,
    package: &str,
    platform: &str,
) -> Vec<(String, Vec<u8>)> {
    let Own { model, license, copyright } = own;
    let mut index = String::new();
    let _ = writeln!(index, "{model}: licence information\n");
    let _ = writeln!(index, "{model} is licensed under {license}. {copyright}.\n");
    let _ = writeln!(
        index,
        "Its library is built from the Rust package `{package}` with its feature `fmu` for {platform}.\n\
         The crates compiled into it are the {} packages of its normal dependency graph (`cargo tree\n\
         -e normal`; build and dev dependencies are not compiled into it, proc-macro crates generate\n\
         code of it). Each package's licence files are copied as published, into the folder named\n\
         after it.\n",
        crates.len()
    );
    let mut files = Vec::new();
    for c in crates {
        let spdx = c.license.as_deref().unwrap_or("(no SPDX expression in its manifest)");
        let kind = if c.proc_macro { ", proc-macro" } else { "" };
        let _ = writeln!(index, "{} {} ({}{kind})\n  licence: {spdx}", c.name, c.version, c.source);
        if c.files.is_empty() {
            let _ = writeln!(index, "  no licence file in the package: its SPDX expression above is all it declares");
        }
        for (name, bytes) in &c.files {
            let path = format!("{}/{name}", c.folder());
            let _ = writeln!(index, "  {path}");
            files.push((format!("{FOLDER}/{path}"), bytes.clone()));
        }
    }
    files.insert(0, (format!("documentation/{INDEX}"), index.into_bytes()));
    files
}
