//! modelDescription.xml and documentation/index.html of any model of the `fmi_export` layer,
//! written from its one variable table (quick-xml for the XML).

pub mod documentation;
mod xml;

pub use documentation::{Attachments, index_html, index_html_with};
pub use xml::model_description;

use fmi_export::Model;
pub use fmi_export::guid_of;

/// The model's one-line description for `structure`.
pub fn description_of<M: Model>(structure: M::Structure) -> String {
    M::INFO.description.replace("{structure}", &structure.to_string())
}
