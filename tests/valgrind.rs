//! Misuse and fault suite, part 3 (docs/misuse.md): a small C importer (`tests/c_driver/driver.c`)
//! runs each built FMU's library from a temp-extracted copy of its `.fmu` under valgrind's
//! memcheck: UavFormation through the paper's loss of UAV 3 at 300 s (kinematic), MovingTarget on
//! a circle; both with an FMU state saved, serialized, deserialized and restored (the restored run
//! must end bit-identical), a series of calls that must be refused (wrong state, bad values,
//! unknown value references, NULL arrays, ...), the states and the instance freed (twice) and the
//! library closed. valgrind must report no error and no definitely lost block.
//!
//! The test fails, never skips, when valgrind is missing: `scripts/setup.sh` installs it.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The library of FMU `name` written into `dir`, its GUID and its variables (name, value reference).
fn extract(name: &str, dir: &Path) -> (PathBuf, String, Vec<(String, u32)>) {
    let path = root().join("target").join("fmu").join(format!("{name}.fmu"));
    assert!(path.is_file(), "{} is missing: build it with `cargo run --release --bin build_fmu`", path.display());
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).expect("open the FMU")).expect("a zip archive");
    let mut read = |entry: &str| {
        let mut bytes = Vec::new();
        zip.by_name(entry).unwrap_or_else(|e| panic!("{entry}: {e}")).read_to_end(&mut bytes).expect("read");
        bytes
    };
    let xml = String::from_utf8(read("modelDescription.xml")).expect("UTF-8");
    let so = dir.join(format!("{name}.so"));
    std::fs::write(&so, read(&format!("binaries/linux64/{name}.so"))).expect("write the library");
    let mut reader = quick_xml::Reader::from_str(&xml);
    let (mut guid, mut vars) = (String::new(), Vec::new());
    loop {
        match reader.read_event().expect("modelDescription.xml parses") {
            quick_xml::events::Event::Start(e) | quick_xml::events::Event::Empty(e) => {
                let attr = |key: &str| {
                    e.attributes()
                        .flatten()
                        .find(|a| a.key.0 == key)
                        .map(|a| a.normalized_value(quick_xml::XmlVersion::Implicit1_0).expect("a value").into_owned())
                };
                match e.name().0 {
                    "fmiModelDescription" => guid = attr("guid").expect("a guid"),
                    "ScalarVariable" => vars.push((
                        attr("name").expect("a name"),
                        attr("valueReference").and_then(|v| v.parse().ok()).expect("a value reference"),
                    )),
                    _ => {}
                }
            }
            quick_xml::events::Event::Eof => break,
            _ => {}
        }
    }
    (so, guid, vars)
}

fn valgrind_version() -> String {
    match Command::new("valgrind").arg("--version").output() {
        Ok(out) if out.status.success() => String::from_utf8_lossy(&out.stdout).trim().to_string(),
        other => panic!(
            "valgrind is not installed ({:?}): run scripts/setup.sh, which installs it (apt-get install valgrind); \
             this test does not skip",
            other.map(|o| o.status)
        ),
    }
}

/// Compiles the driver with the system C compiler ($CC, or cc).
fn compile_driver(dir: &Path) -> PathBuf {
    let source = root().join("tests").join("c_driver").join("driver.c");
    let exe = dir.join("driver");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(&cc)
        .args(["-std=c11", "-O1", "-g", "-Wall", "-Wextra", "-Werror", "-o"])
        .arg(&exe)
        .arg(&source)
        .args(["-ldl", "-lm"])
        .output()
        .unwrap_or_else(|e| panic!("run {cc}: {e} (a C compiler is needed: apt-get install gcc)"));
    assert!(out.status.success(), "{cc} {}:\n{}", source.display(), String::from_utf8_lossy(&out.stderr));
    exe
}

#[test]
fn the_c_driver_runs_clean_under_valgrind() {
    let version = valgrind_version();
    let dir = tempfile::Builder::new().prefix("valgrind-").tempdir().expect("a temp dir");
    let driver = compile_driver(dir.path());
    for (name, used) in [
        (
            "UavFormation",
            &["uav_model", "lost_uav", "loss_time", "tau_p", "step_size", "alive_count", "uav[1].airspeed"][..],
        ),
        ("MovingTarget", &["motion", "radius", "north"][..]),
    ] {
        let (so, guid, vars) = extract(name, dir.path());
        let mut args = vec![so.display().to_string(), guid, name.to_string()];
        for &u in used {
            let vr = vars.iter().find(|(n, _)| n == u).unwrap_or_else(|| panic!("{name} has no variable {u}")).1;
            args.push(format!("{u}={vr}"));
        }
        // Natively first: a failed check of the driver is told apart from a memory error.
        let native = Command::new(&driver).args(&args).output().expect("run the driver");
        let stdout = String::from_utf8_lossy(&native.stdout);
        assert!(native.status.success(), "{name}: the driver failed natively ({}):\n{stdout}", native.status);
        let started = Instant::now();
        let out = Command::new("valgrind")
            .args(["--error-exitcode=1", "--leak-check=full", "--errors-for-leak-kinds=definite"])
            .arg(&driver)
            .args(&args)
            .output()
            .expect("run valgrind");
        let took = started.elapsed();
        let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        let summary = stderr.lines().find(|l| l.contains("ERROR SUMMARY")).unwrap_or("(no ERROR SUMMARY)");
        assert!(out.status.success(), "{name} under valgrind: {}\n{stdout}\n{stderr}", out.status);
        assert!(summary.contains("ERROR SUMMARY: 0 errors"), "{name} under valgrind: {summary}\n{stderr}");
        let lost =
            stderr.lines().find(|l| l.contains("definitely lost:")).unwrap_or("definitely lost: (no leak summary)");
        let ok =
            stdout.lines().find(|l| l.starts_with("driver: ") && l.contains(" OK: ")).expect("the driver's OK line");
        println!("valgrind ({version}) {name}: {ok}");
        println!(
            "valgrind {name}: {} | {} | {:.1} s",
            summary.split("== ").last().unwrap_or(summary),
            lost.split("== ").last().unwrap_or(lost).trim(),
            took.as_secs_f64()
        );
    }
}
