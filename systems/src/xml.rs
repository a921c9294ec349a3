//! A thin layer over quick-xml's writer: elements with attributes, text elements, comments.

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};

pub(crate) type Result<T> = std::io::Result<T>;

pub(crate) struct Xml {
    w: Writer<Vec<u8>>,
}

impl Xml {
    /// A document with its XML declaration.
    pub(crate) fn new() -> Result<Self> {
        let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
        w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
        Ok(Xml { w })
    }
    pub(crate) fn open(&mut self, name: &str, attrs: &[(&str, &str)]) -> Result<()> {
        self.w.write_event(Event::Start(BytesStart::new(name).with_attributes(attrs.iter().copied())))
    }
    pub(crate) fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) -> Result<()> {
        self.w.write_event(Event::Empty(BytesStart::new(name).with_attributes(attrs.iter().copied())))
    }
    pub(crate) fn close(&mut self, name: &str) -> Result<()> {
        self.w.write_event(Event::End(BytesEnd::new(name)))
    }
    /// `<name>text</name>` on one line.
    pub(crate) fn text_element(&mut self, name: &str, text: &str) -> Result<()> {
        self.w.create_element(name).write_text_content(BytesText::new(text))?;
        Ok(())
    }
    /// A comment; `text` must not contain `--`.
    pub(crate) fn comment(&mut self, text: &str) -> Result<()> {
        assert!(!text.contains("--"), "an XML comment cannot contain --");
        self.w.write_event(Event::Comment(BytesText::from_escaped(format!(" {text} "))))
    }
    pub(crate) fn finish(self) -> Result<String> {
        let mut bytes = self.w.into_inner();
        bytes.push(b'\n');
        String::from_utf8(bytes).map_err(std::io::Error::other)
    }
}

/// A value as the XML formats write it: the shortest decimal that reads back to the same f64
/// (`300.0`, `0.1`), Integers as integers, Booleans as `true`/`false`.
pub(crate) fn value_text(value: &fmi_export::variables::Value) -> String {
    value.to_xml()
}
