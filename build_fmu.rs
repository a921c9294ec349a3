//! Builds and packages the FMUs of this project, one per model of the `fmi_export` layer:
//! compiles the model's library in release with only the FMI functions exported, writes
//! modelDescription.xml and documentation/index.html from the model's variable table, and zips
//! them into an .fmu.
//!
//! `cargo run --release --bin build_fmu` writes every model's FMU to target/fmu/
//! (UavFormation.fmu for N = 4, MovingTarget.fmu); `-- --model uav_formation --uavs N --out PATH`
//! builds one model for another N (2 <= N <= 10000).

use clap::Parser;
use fmi_export::Fmi;
use fmi_export::Model;
use model_description::{guid_of, index_html_with, model_description};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use zip::write::SimpleFileOptions;

/// How one model is built.
type Build = fn(&Options) -> Result<PathBuf, String>;

/// The models this tool builds: (name on the command line, its build). Adding a model is one
/// line here.
const MODELS: &[(&str, Build)] =
    &[("uav_formation", build::<uav_formation::UavFormation>), ("moving_target", build::<moving_target::MovingTarget>)];

#[derive(Parser)]
#[command(about = "Build and package the project's FMI 2.0 Co-Simulation FMUs")]
struct Args {
    /// Which model to build (default: all of them; with --uavs or --out: uav_formation).
    #[arg(long, value_parser = model_names())]
    model: Option<String>,
    /// Number of UAVs of UavFormation (fixed at build time: FMI 2.0 has no structural parameters).
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=10_000))]
    uavs: Option<u32>,
    /// Where to write the .fmu (one model only; default: target/fmu/<ModelName>.fmu).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Link against this machine's glibc instead of glibc 2.17 (no cargo-zigbuild needed; the
    /// library then loads only on systems with this machine's glibc or newer).
    #[arg(long)]
    native: bool,
}

fn model_names() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(MODELS.iter().map(|(name, _)| *name))
}

/// What a build needs beyond the model.
struct Options {
    root: PathBuf,
    /// cargo-zigbuild, to link the Linux library against glibc 2.17 (None: natively).
    zigbuild: Option<PathBuf>,
    uavs: Option<usize>,
    out: Option<PathBuf>,
    /// Every model is built: `--uavs` then sizes only the models that have a size.
    all: bool,
}

/// The binaries folder of this platform in FMI version `fmi` (FMI 3.0 names architecture and OS).
fn platform(fmi: Fmi) -> Result<&'static str, String> {
    match (fmi, std::env::consts::OS, std::env::consts::ARCH) {
        (Fmi::V2, "linux", "x86_64") => Ok("linux64"),
        (Fmi::V2, "linux", "x86") => Ok("linux32"),
        (Fmi::V2, "windows", "x86_64") => Ok("win64"),
        (Fmi::V2, "macos", _) => Ok("darwin64"),
        (Fmi::V3, "linux", "x86_64") => Ok("x86_64-linux"),
        (Fmi::V3, "linux", "x86") => Ok("x86-linux"),
        (Fmi::V3, "windows", "x86_64") => Ok("x86_64-windows"),
        (Fmi::V3, "macos", "aarch64") => Ok("aarch64-darwin"),
        (Fmi::V3, "macos", "x86_64") => Ok("x86_64-darwin"),
        (_, os, arch) => Err(format!("no {} platform folder for {os}/{arch}", fmi.prefix())),
    }
}

/// A linker version script that exports the FMI functions and hides everything else. rustc
/// passes its own script, which makes every `#[no_mangle]` function of every dependency global;
/// a name listed as local here overrides it, a wildcard does not. The one such function is
/// fmi-sys's importer-side logger `callback_log`; tests/symbols.rs fails on any other.
const EXPORTS: &str = "{\n  global: fmi2*; fmi3*;\n  local: callback_log; *;\n};\n";

/// The Rust target of the portable Linux library: x86-64 with glibc 2.17 (the manylinux2014
/// baseline: RHEL 7, Ubuntu 14.04, Debian 8 and everything newer), linked by zig.
const PORTABLE_LINUX_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

/// cargo-zigbuild on PATH or in the project's .venv (scripts/setup.sh installs it with ziglang).
fn find_zigbuild(root: &Path) -> Result<PathBuf, String> {
    let venv = root.join(".venv").join("bin").join("cargo-zigbuild");
    let on_path = std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).map(|d| d.join("cargo-zigbuild")).collect::<Vec<_>>())
        .unwrap_or_default();
    on_path.into_iter().chain([venv]).find(|p| p.is_file()).ok_or_else(|| {
        "cargo-zigbuild not found (on PATH or in .venv/bin): run scripts/setup.sh, which installs it with \
         ziglang, or pass --native to link against this machine's glibc"
            .to_string()
    })
}

/// `cargo rustc --release` of the model's package as a cdylib with its `fmu` feature, in a
/// target directory of its own, so that builds for other N and the workspace's own builds do
/// not invalidate each other. On Linux it is linked by cargo-zigbuild against glibc 2.17 unless
/// `zigbuild` is None.
fn build_library(
    root: &Path,
    zigbuild: Option<&Path>,
    package: &str,
    size: Option<(&str, usize)>,
) -> Result<PathBuf, String> {
    let target = root.join("target").join("fmu-build");
    std::fs::create_dir_all(&target).map_err(|e| format!("cannot create {}: {e}", target.display()))?;
    let script = target.join("exports.map");
    std::fs::write(&script, EXPORTS).map_err(|e| format!("cannot write {}: {e}", script.display()))?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let portable = zigbuild.filter(|_| std::env::consts::OS == "linux");
    let mut command = match portable {
        Some(zigbuild) => {
            let mut c = Command::new(zigbuild);
            c.arg("rustc").env("CARGO", &cargo);
            // zig comes from the ziglang package of the same .venv (`python3 -m ziglang`).
            if let Some(bin) = zigbuild.parent() {
                let path = std::env::var_os("PATH").unwrap_or_default();
                let paths = std::iter::once(bin.to_path_buf()).chain(std::env::split_paths(&path));
                c.env("PATH", std::env::join_paths(paths).map_err(|e| format!("PATH: {e}"))?);
            }
            c
        }
        None => {
            let mut c = Command::new(&cargo);
            c.arg("rustc");
            c
        }
    };
    // Run from the target directory, not the project root: zig reports its library directory
    // relative to the working directory when it lies below it (as .venv does), and the build
    // scripts, which run elsewhere, would then not find zig's C headers.
    command
        .current_dir(&target)
        .arg("--manifest-path")
        .arg(root.join("Cargo.toml"))
        .args(["--release", "--lib", "--crate-type", "cdylib", "--features", "fmu", "-p", package])
        .arg("--target-dir")
        .arg(&target);
    if portable.is_some() {
        command.args(["--target", PORTABLE_LINUX_TARGET]);
    }
    if std::env::consts::OS == "linux" {
        // Only the FMI functions exported; and never unloaded while instances live (the registry
        // of live instances is in the library's static memory, and some importers, Ecos among
        // them, dlclose and reopen the library between two instantiations).
        command
            .arg("--")
            .arg(format!("-Clink-arg=-Wl,--version-script={}", script.display()))
            .arg("-Clink-arg=-Wl,-z,nodelete");
    }
    if let Some((variable, n)) = size {
        command.env(variable, n.to_string());
    }
    let status = command.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of {package} failed ({status})"));
    }
    let file = format!("{}{package}{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    let out_dir = match portable {
        // cargo-zigbuild strips the glibc suffix from the target directory's name.
        Some(_) => target.join("x86_64-unknown-linux-gnu").join("release"),
        None => target.join("release"),
    };
    let lib = out_dir.join(file);
    lib.exists().then_some(lib.clone()).ok_or_else(|| format!("{} was not produced", lib.display()))
}

fn package(out: &Path, entries: &[(String, &[u8])]) -> Result<(), String> {
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let partial = out.with_extension("fmu.partial");
    let file = std::fs::File::create(&partial).map_err(|e| format!("cannot create {}: {e}", partial.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    // A fixed timestamp (the zip epoch, 1980-01-01) on every entry: the same build gives the
    // same archive, byte for byte.
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options).map_err(|e| format!("zip {name}: {e}"))?;
        zip.write_all(bytes).map_err(|e| format!("zip {name}: {e}"))?;
    }
    zip.finish().map_err(|e| format!("zip: {e}"))?;
    std::fs::rename(&partial, out).map_err(|e| format!("cannot move the FMU to {}: {e}", out.display()))
}

/// Builds the FMU of model `M`.
fn build<M: Model>(opts: &Options) -> Result<PathBuf, String> {
    let info = M::INFO;
    let uavs = if opts.all && M::SIZE_VARIABLE.is_none() { None } else { opts.uavs };
    let structure = M::structure_of_size(uavs)?;
    let size = match (M::SIZE_VARIABLE, uavs) {
        (Some(variable), Some(n)) => Some((variable, n)),
        _ => None,
    };
    let out =
        opts.out.clone().unwrap_or_else(|| opts.root.join("target").join("fmu").join(format!("{}.fmu", info.name)));
    let lib = build_library(&opts.root, opts.zigbuild.as_deref(), info.package, size)?;
    let binary = std::fs::read(&lib).map_err(|e| format!("cannot read {}: {e}", lib.display()))?;
    let table = fmi_export::variables::Table::<M>::of(structure);
    table.check().map_err(|e| format!("{}: variable table: {e}", info.name))?;
    // documentation/: licence texts of the library's crates and the model's figure (packaging).
    let docs = packaging::Documentation::of(&opts.root, &info)?;
    let html = index_html_with::<M>(structure, docs.attachments());
    let suffix = std::env::consts::DLL_SUFFIX;
    // One library serves both archives: it exports the fmi2* and the fmi3* functions.
    for fmi in [Fmi::V2, Fmi::V3] {
        let xml = model_description::<M>(structure, fmi).map_err(|e| format!("modelDescription.xml: {e}"))?;
        let platform = platform(fmi)?;
        let mut entries: Vec<(String, &[u8])> = vec![
            ("modelDescription.xml".into(), xml.as_bytes()),
            (format!("binaries/{platform}/{}{suffix}", info.name), &binary),
            ("documentation/index.html".into(), html.as_bytes()),
        ];
        entries.extend(docs.files.iter().map(|(name, bytes)| (name.clone(), bytes.as_slice())));
        let path = archive_path(&out, fmi);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        }
        package(&path, &entries)?;
        let interfaces = fmi_export::interfaces::<M>();
        let token = guid_of::<M>(structure, fmi);
        println!(
            "wrote {} ({} {interfaces}, {structure}, {} variables, {token})",
            path.display(),
            fmi.prefix(),
            table.count()
        );
    }
    Ok(out)
}

/// Where the archive of FMI version `fmi` goes: the FMI 2.0 archive at `out`, the FMI 3.0 one
/// under `fmi3/` beside it, with the same file name.
fn archive_path(out: &Path, fmi: Fmi) -> PathBuf {
    match (fmi, out.parent(), out.file_name()) {
        (Fmi::V3, Some(dir), Some(file)) => dir.join("fmi3").join(file),
        _ => out.to_path_buf(),
    }
}

fn run(args: Args) -> Result<(), String> {
    // `build_fmu --uavs N --out PATH` (the interface's form) means the formation.
    let model = args.model.or_else(|| (args.uavs.is_some() || args.out.is_some()).then(|| "uav_formation".into()));
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let zigbuild = if args.native || std::env::consts::OS != "linux" { None } else { Some(find_zigbuild(&root)?) };
    let opts = Options { zigbuild, root, uavs: args.uavs.map(|n| n as usize), out: args.out, all: model.is_none() };
    for (_, build) in MODELS.iter().filter(|(name, _)| model.as_deref().is_none_or(|m| m == *name)) {
        build(&opts)?;
    }
    if opts.all {
        write_systems(&opts.root.join("target").join("fmu"))?;
    }
    Ok(())
}

/// After a build of every model: the shipped systems of MovingTarget -> UavFormation next to the
/// FMUs (`OspSystemStructure*.xml`, `UavFormationSystem.ssp`; docs/systems.md), from the same
/// variable tables and structures as the FMUs just built. Zip times: `SOURCE_DATE_EPOCH` if set,
/// else 1980-01-01.
fn write_systems(dir: &Path) -> Result<(), String> {
    use moving_target::MovingTarget;
    use uav_formation::UavFormation;
    let target = systems::Component::of::<MovingTarget>(systems::TARGET, MovingTarget::structure_of_size(None)?);
    let formation = systems::Component::of::<UavFormation>(systems::FORMATION, UavFormation::structure_of_size(None)?);
    let system = systems::uav_formation_system(target, formation)?;
    let time = systems::archive::archive_time(std::env::var("SOURCE_DATE_EPOCH").ok().as_deref())?;
    for path in systems::write(&system, dir, time)? {
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn main() -> std::process::ExitCode {
    match run(Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("build_fmu: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
