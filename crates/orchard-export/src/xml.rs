//! A small indenting XML writer (elements, attributes, escaping, numbers at full precision).

use std::fmt::Write;

/// Writes one XML document into a string.
pub(crate) struct Xml {
    out: String,
    stack: Vec<String>,
}

/// An attribute value.
pub(crate) enum Val<'a> {
    S(&'a str),
    Owned(String),
}

impl<'a> From<&'a str> for Val<'a> {
    fn from(s: &'a str) -> Self {
        Val::S(s)
    }
}
impl From<String> for Val<'_> {
    fn from(s: String) -> Self {
        Val::Owned(s)
    }
}
impl From<f64> for Val<'_> {
    fn from(x: f64) -> Self {
        Val::Owned(num(x))
    }
}

/// A number in the shortest form that reads back to the same `f64` (`-0` written as `0`).
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else {
        format!("{x}")
    }
}

/// Numbers separated by spaces.
pub(crate) fn nums<I: IntoIterator<Item = f64>>(xs: I) -> String {
    xs.into_iter().map(num).collect::<Vec<_>>().join(" ")
}

fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c => o.push(c),
        }
    }
    o
}

impl Xml {
    pub fn new() -> Xml {
        Xml {
            out: String::from("<?xml version=\"1.0\"?>\n"),
            stack: Vec::new(),
        }
    }
    fn indent(&mut self) {
        for _ in 0..self.stack.len() {
            self.out.push_str("  ");
        }
    }
    fn tag(&mut self, name: &str, attrs: Vec<(&str, Val)>) {
        self.indent();
        let _ = write!(self.out, "<{name}");
        for (k, v) in attrs {
            let v = match v {
                Val::S(s) => escape(s),
                Val::Owned(s) => escape(&s),
            };
            let _ = write!(self.out, " {k}=\"{v}\"");
        }
    }
    /// `<name attrs/>`.
    pub fn empty(&mut self, name: &str, attrs: Vec<(&str, Val)>) {
        self.tag(name, attrs);
        self.out.push_str("/>\n");
    }
    /// `<name attrs>`; close with [`Xml::close`].
    pub fn open(&mut self, name: &str, attrs: Vec<(&str, Val)>) {
        self.tag(name, attrs);
        self.out.push_str(">\n");
        self.stack.push(name.to_string());
    }
    /// Closes the innermost open element.
    pub fn close(&mut self) {
        let name = self.stack.pop().expect("close without open");
        self.indent();
        let _ = writeln!(self.out, "</{name}>");
    }
    /// `<!-- text -->` (`--` in the text is replaced).
    pub fn comment(&mut self, text: &str) {
        self.indent();
        let _ = writeln!(self.out, "<!-- {} -->", text.replace("--", "- -"));
    }
    pub fn finish(mut self) -> String {
        while !self.stack.is_empty() {
            self.close();
        }
        self.out
    }
}
