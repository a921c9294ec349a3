//! Deterministic zip archives and atomic file writes.
//!
//! The same inputs give the same bytes: entries in a fixed order, one fixed modification time
//! ([`archive_time`]: 1980-01-01 00:00:00, the first zip time, or `SOURCE_DATE_EPOCH`), fixed
//! permissions, and the FMUs stored as they are (already compressed; they are the freshly built
//! files, byte for byte).

use std::io::{Read, Write};
use std::path::Path;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// One entry of an archive.
pub struct Entry {
    pub name: String,
    pub bytes: Vec<u8>,
    kind: Kind,
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Deflated,
    Stored,
    Directory,
}

impl Entry {
    /// A text file, deflated.
    pub fn text(name: &str, text: String) -> Self {
        Entry { name: name.into(), bytes: text.into_bytes(), kind: Kind::Deflated }
    }
    /// A file stored without compression (an FMU is a zip already).
    pub fn stored(name: &str, bytes: Vec<u8>) -> Self {
        Entry { name: name.into(), bytes, kind: Kind::Stored }
    }
    /// A directory entry (`name` ends with `/`), for unzippers that do not create parents.
    pub fn directory(name: &str) -> Self {
        Entry { name: name.into(), bytes: Vec::new(), kind: Kind::Directory }
    }
}

/// 1980-01-01 00:00:00 UTC, the first time a zip entry can carry.
const ZIP_EPOCH: i64 = 315_532_800;
/// 2107-12-31 23:59:58 UTC, the last one.
const ZIP_END: i64 = 4_354_819_198;

/// The modification time of every entry: `SOURCE_DATE_EPOCH` (seconds since 1970, UTC; see
/// reproducible-builds.org) when given, clamped to the zip range (1980 to 2107, even seconds),
/// else 1980-01-01 00:00:00. A value that is not an integer is an error.
pub fn archive_time(source_date_epoch: Option<&str>) -> Result<DateTime, String> {
    let Some(text) = source_date_epoch else {
        return Ok(DateTime::default());
    };
    let seconds: i64 =
        text.trim().parse().map_err(|_| format!("SOURCE_DATE_EPOCH = {text:?} is not a whole number of seconds"))?;
    let seconds = seconds.clamp(ZIP_EPOCH, ZIP_END);
    let (days, rest) = (seconds.div_euclid(86_400), seconds.rem_euclid(86_400));
    let (year, month, day) = civil_from_days(days);
    let (hour, minute, second) = (rest / 3600, rest % 3600 / 60, rest % 60);
    DateTime::from_date_and_time(year as u16, month as u8, day as u8, hour as u8, minute as u8, second as u8)
        .map_err(|_| format!("SOURCE_DATE_EPOCH = {text}: no zip time"))
}

/// (year, month, day) of the day `days` after 1970-01-01 (proleptic Gregorian calendar;
/// H. Hinnant's `civil_from_days`).
pub fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

/// The archive's bytes.
pub fn zip_bytes(entries: &[Entry], time: DateTime) -> Result<Vec<u8>, String> {
    let mut zip = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let base = SimpleFileOptions::default().last_modified_time(time).large_file(false);
    for e in entries {
        let name = e.name.as_str();
        match e.kind {
            Kind::Directory => {
                let options = base.unix_permissions(0o755).compression_method(CompressionMethod::Stored);
                zip.add_directory(name, options).map_err(|err| format!("zip {name}: {err}"))?;
            }
            Kind::Deflated | Kind::Stored => {
                let method =
                    if e.kind == Kind::Stored { CompressionMethod::Stored } else { CompressionMethod::Deflated };
                let options = base.unix_permissions(0o644).compression_method(method);
                zip.start_file(name, options).map_err(|err| format!("zip {name}: {err}"))?;
                zip.write_all(&e.bytes).map_err(|err| format!("zip {name}: {err}"))?;
            }
        }
    }
    Ok(zip.finish().map_err(|e| format!("zip: {e}"))?.into_inner())
}

/// Writes the archive of `entries` to `path` (atomically).
pub fn write_zip(path: &Path, entries: &[Entry], time: DateTime) -> Result<(), String> {
    write_atomically(path, &zip_bytes(entries, time)?)
}

/// Writes `bytes` to `path` through a `.partial` file renamed into place, so that a reader never
/// sees half a file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let partial = std::path::PathBuf::from(partial);
    std::fs::write(&partial, bytes).map_err(|e| format!("cannot write {}: {e}", partial.display()))?;
    std::fs::rename(&partial, path).map_err(|e| format!("cannot move {} to {}: {e}", partial.display(), path.display()))
}

/// The FMU `fmu` (its bytes) declares `guid` in its modelDescription.xml: it is the build the
/// system was made for.
pub fn check_guid(fmu: &[u8], guid: &str) -> Result<(), String> {
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(fmu)).map_err(|e| format!("not an FMU: {e}"))?;
    let mut md = String::new();
    archive
        .by_name("modelDescription.xml")
        .map_err(|e| format!("no modelDescription.xml: {e}"))?
        .read_to_string(&mut md)
        .map_err(|e| format!("modelDescription.xml: {e}"))?;
    if md.contains(&format!("guid=\"{guid}\"")) {
        Ok(())
    } else {
        Err(format!("its GUID is not {guid} (an FMU of another build)"))
    }
}
