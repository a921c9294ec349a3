//! documentation/index.html: what the FMU is, the codes of its choices and every variable, from
//! the same table as the XML.

use crate::xml::{choices, units};
use crate::{description_of, guid_of};
use fmi_export::Model;
use fmi_export::variables::Table;
use std::fmt::Write;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Files of the FMU's documentation/ folder that the page shows or links to, besides itself.
#[derive(Clone, Copy, Debug, Default)]
pub struct Attachments<'a> {
    /// A figure: (its path relative to documentation/, its caption as plain text).
    pub figure: Option<(&'a str, &'a str)>,
    /// The index of the licence texts of the crates compiled into the library, relative to
    /// documentation/.
    pub licenses: Option<&'a str>,
}

/// The HTML page shipped in the FMU.
pub fn index_html<M: Model>(structure: M::Structure) -> String {
    index_html_with::<M>(structure, Attachments::default())
}

/// The HTML page shipped in the FMU, showing the figure and linking the licences of `attachments`.
pub fn index_html_with<M: Model>(structure: M::Structure, attachments: Attachments<'_>) -> String {
    let table = Table::<M>::of(structure);
    let defaults = M::default_settings(structure);
    let info = M::INFO;
    let mut choice_tables = String::new();
    for c in choices(&table) {
        let _ = write!(choice_tables, "<h3>{}</h3>\n<table><tr><th>code</th><th>name</th></tr>", c.type_name);
        for (code, name) in c.items {
            let _ = write!(choice_tables, "<tr><td>{code}</td><td><code>{name}</code></td></tr>");
        }
        choice_tables.push_str("</table>\n");
    }
    let mut unit_rows = String::new();
    for u in units(&table) {
        let base: Vec<String> = u.base.iter().map(|(b, e)| format!("{b}^{e}")).collect();
        let display = u.display.map_or(String::new(), |d| format!("{} (x {:.6})", d.name, d.factor));
        let _ =
            write!(unit_rows, "<tr><td><code>{}</code></td><td>{}</td><td>{display}</td></tr>", u.name, base.join(" "));
    }
    let mut rows = String::new();
    for v in table.iter() {
        let s = v.spec;
        let _ = writeln!(
            rows,
            "<tr><td><code>{}</code></td><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&v.name()),
            v.vr,
            s.access.var_type(),
            s.causality.xml(),
            s.variability.xml(),
            s.unit.map_or("", |u| u.name),
            s.access.start(&defaults, v.index).map(|x| x.to_xml()).unwrap_or_default(),
            escape(&v.description()),
        );
    }
    let figure = attachments.figure.map_or(String::new(), |(src, caption)| {
        format!(
            "<figure><img src=\"{}\" alt=\"{}\" style=\"max-width:100%\"><figcaption>{}</figcaption></figure>\n",
            escape(src),
            escape(caption).replace('"', "&quot;"),
            escape(caption)
        )
    });
    let licenses = attachments.licenses.map_or(String::new(), |index| {
        format!(" The licence texts of the crates compiled into the library: <a href=\"{0}\">{0}</a>.", escape(index))
    });
    let e = info.default_experiment;
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{name}</title>
<style>body{{font-family:sans-serif;max-width:72em;margin:auto}}td,th{{border-bottom:1px solid #ccc;padding:2px 6px;text-align:left}}</style>
</head><body>
<h1>{name}</h1>
<p><em>{description}</em></p>
{documentation}
{figure}<ul>
<li>Default experiment: {t0} s to {t1} s, communication step {h} s.</li>
<li>GUID {guid} (FMI 2.0), instantiation token {token} (FMI 3.0), derived from this variable table and checked at instantiation.</li>
<li>{author}. {copyright}. License: {license}.{licenses}</li>
</ul>
<h2>Choices</h2>
<p>Each choice is an Integer variable with a declared Integer type (min and max); set it by code.</p>
{choice_tables}
<h2>Units</h2>
<table><tr><th>unit</th><th>SI base units</th><th>display unit</th></tr>{unit_rows}</table>
<h2>Variables</h2>
<table><tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>
{rows}</table>
</body></html>
"#,
        name = info.name,
        description = escape(&description_of::<M>(structure)),
        documentation = info.documentation,
        t0 = e.start_time,
        t1 = e.stop_time,
        h = e.step_size,
        guid = guid_of::<M>(structure, fmi_export::Fmi::V2),
        token = guid_of::<M>(structure, fmi_export::Fmi::V3),
        author = escape(info.author),
        copyright = escape(info.copyright),
        license = escape(info.license),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use uav_formation::UavFormation;
    use uav_formation::fmu::Uavs;

    /// Without attachments the page has no figure and no licence link; with them it shows the
    /// figure (escaped caption as alt text and caption) and links the licence index.
    #[test]
    fn attachments_show_on_the_page() {
        let plain = index_html::<UavFormation>(Uavs(4));
        assert!(!plain.contains("<figure>") && !plain.contains("licenses/"), "nothing attached, nothing shown");
        let attachments = Attachments {
            figure: Some(("UavFormation.png", "Airspeeds & \"errors\" <after> the loss")),
            licenses: Some("licenses/license.txt"),
        };
        let page = index_html_with::<UavFormation>(Uavs(4), attachments);
        let figure = r#"<figure><img src="UavFormation.png" alt="Airspeeds &amp; &quot;errors&quot; &lt;after&gt; the loss" style="max-width:100%"><figcaption>Airspeeds &amp; "errors" &lt;after&gt; the loss</figcaption></figure>"#;
        assert!(page.contains(figure), "{page}");
        assert!(page.contains(r#"<a href="licenses/license.txt">licenses/license.txt</a>"#));
        // Everything else is the plain page.
        let link = " The licence texts of the crates compiled into the library: \
                    <a href=\"licenses/license.txt\">licenses/license.txt</a>.";
        assert_eq!(page.replace(&format!("{figure}\n"), "").replace(link, ""), plain);
    }
}
