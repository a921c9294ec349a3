//! What `build_fmu` puts into an FMU's documentation/ folder besides index.html:
//!
//! - [`licenses`]: `documentation/licenses/`, the licence texts of every crate compiled into the
//!   model's library, with an index (`licenses/license.txt`, the entry point FMI 3.0 names);
//! - the model's figure, if it has one in [`FIGURES`]: a committed image under `docs/figures/`,
//!   copied to `documentation/` and shown on index.html.
//!
//! [`Documentation::of`] gathers both for one model; its [`Documentation::attachments`] tell
//! `model_description::index_html_with` what to show and link.

pub mod licenses;

use fmi_export::ModelInfo;
use model_description::Attachments;
use std::path::Path;

/// The figure of each model's documentation page: (model name, file under docs/figures/, caption).
/// The files are made by examples/paper_experiment.py (docs/python.md says how to regenerate
/// them).
pub const FIGURES: &[(&str, &str, &str)] = &[(
    "UavFormation",
    "UavFormation_paper_scenario.png",
    "The paper's scenario through this FMU (4 UAVs in a chain, six_dof aircraft, UAV 3 lost at 300 s): \
     airspeeds without adaptation, where the survivors settle at V* = 11.5432 m/s, and with the \
     adaptation law (tau_p = 0.1), which brings them back to V0 = 12 m/s. Made by \
     examples/paper_experiment.py.",
)];

/// The documentation/ files of one model besides index.html.
#[derive(Clone, Debug)]
pub struct Documentation {
    /// (path in the FMU, contents).
    pub files: Vec<(String, Vec<u8>)>,
    /// The figure's path relative to documentation/ and its caption.
    figure: Option<(String, &'static str)>,
}

impl Documentation {
    /// The licence texts of the crates of the model's library (its package built with the
    /// feature `fmu` for this machine, as build_fmu builds it) and the model's figure, from the
    /// workspace at `root`.
    pub fn of(root: &Path, info: &ModelInfo) -> Result<Self, String> {
        let (model, package) = (info.name, info.package);
        let platform = licenses::host_triple()?;
        let crates = licenses::crates_of(&root.join("Cargo.toml"), package, "fmu", &platform)?;
        let own = licenses::Own { model, license: info.license, copyright: info.copyright };
        let mut files = licenses::documentation_files(&crates, own, package, &platform);
        let mut figure = None;
        if let Some((_, file, caption)) = FIGURES.iter().find(|(m, _, _)| *m == model) {
            let path = root.join("docs").join("figures").join(file);
            let bytes =
                std::fs::read(&path).map_err(|e| format!("figure of {model}: cannot read {}: {e}", path.display()))?;
            files.push((format!("documentation/{file}"), bytes));
            figure = Some((file.to_string(), *caption));
        }
        Ok(Documentation { files, figure })
    }

    /// What index.html shows and links.
    pub fn attachments(&self) -> Attachments<'_> {
        Attachments {
            figure: self.figure.as_ref().map(|(src, caption)| (src.as_str(), *caption)),
            licenses: Some(licenses::INDEX),
        }
    }
}

#[cfg(test)]
mod tests;
