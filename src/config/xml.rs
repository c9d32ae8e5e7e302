//! The one XML writer of the model exports (MatODE/odesim, MJCF, OpenSim):
//! elements opened, closed and nested with two spaces of indentation a
//! level, and every attribute value and text escaped here, in one place;
//! and the joints' names every export gives.

/// The names an export gives an arm's joints: the paper's for 3 segments,
/// `joint1` ... otherwise.
pub(crate) fn joint_names(n: usize) -> Vec<String> {
    if n == 3 {
        ["shoulder", "elbow", "wrist"].map(String::from).to_vec()
    } else {
        (1..=n).map(|i| format!("joint{i}")).collect()
    }
}

/// `s` as an attribute value or an element's text: the characters XML
/// gives a meaning escaped (`&`, `<`, `>`, `"`); tab, line feed and
/// carriage return as character references, which a reader's attribute
/// normalisation keeps (written raw, each would be read back as a space);
/// and a character XML 1.0 cannot carry at all (the other control
/// characters, U+FFFE, U+FFFF) as U+FFFD. No exported name holds one of
/// those: [`crate::sim::param::check_name`] refuses them in every segment
/// name before an arm is built, so the replacement only keeps a document
/// well formed whatever text reaches it.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c if !is_xml_char(c) => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// Whether XML 1.0 can carry `c` (its production `Char`).
fn is_xml_char(c: char) -> bool {
    matches!(u32::from(c), 0x9 | 0xA | 0xD | 0x20..=0xD7FF | 0xE000..=0xFFFD | 0x10000..=0x10FFFF)
}

/// Refuses a segment name that an export's reader would refuse or take
/// for another element: given twice, or one of `reserved` (the names the
/// export gives elements of its own, and its reader's). `format` names the
/// export in the message, `why` says what the reader needs.
pub(crate) fn check_segment_names(
    names: &[&str],
    reserved: &[&str],
    format: &str,
) -> Result<(), String> {
    for (i, name) in names.iter().enumerate() {
        let twice = names[..i].contains(name);
        if twice || reserved.contains(name) {
            let why = if twice {
                "is given to an earlier segment too".to_string()
            } else {
                format!("is a name the {format} gives its own elements")
            };
            return Err(format!(
                "arm.segments[{i}].name = {} {why}: every segment needs a name of its own \
                 in the {format}, other than {}",
                crate::sim::param::quoted(name),
                reserved
                    .iter()
                    .map(|r| format!("\"{r}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    Ok(())
}

/// An XML document being written, one element or comment a line.
pub(crate) struct Xml {
    out: String,
    depth: usize,
}

/// An element's attributes: (name, value), the values escaped when written.
pub(crate) type Attrs<'a> = &'a [(&'a str, &'a str)];

impl Xml {
    /// An empty document.
    pub(crate) fn new() -> Xml {
        Xml {
            out: String::new(),
            depth: 0,
        }
    }

    /// A line as it is, at the current depth (the declaration, a comment
    /// written by hand).
    pub(crate) fn raw(&mut self, line: &str) {
        self.indent();
        self.out.push_str(line);
        self.out.push('\n');
    }

    /// `<!-- text -->` at the current depth.
    pub(crate) fn comment(&mut self, text: &str) {
        self.raw(&format!("<!-- {text} -->"));
    }

    /// `<tag a="v">`, and what follows one level deeper.
    pub(crate) fn open(&mut self, tag: &str, attrs: Attrs<'_>) {
        self.raw(&format!("<{tag}{}>", attributes(attrs)));
        self.depth += 1;
    }

    /// `</tag>`, back one level.
    pub(crate) fn close(&mut self, tag: &str) {
        self.depth -= 1;
        self.raw(&format!("</{tag}>"));
    }

    /// `<tag a="v"/>`.
    pub(crate) fn empty(&mut self, tag: &str, attrs: Attrs<'_>) {
        self.raw(&format!("<{tag}{}/>", attributes(attrs)));
    }

    /// `<tag>text</tag>`.
    pub(crate) fn leaf(&mut self, tag: &str, text: &str) {
        self.leaves(&[(tag, text)]);
    }

    /// Several `<tag>text</tag>` on one line.
    pub(crate) fn leaves(&mut self, items: &[(&str, &str)]) {
        self.raw(&inline(items));
    }

    /// `<tag>` holding `items` as [`Xml::leaves`] writes them, on one line.
    pub(crate) fn group(&mut self, tag: &str, items: &[(&str, &str)]) {
        self.raw(&format!("<{tag}>{}</{tag}>", inline(items)));
    }

    /// The document's text.
    pub(crate) fn finish(self) -> String {
        debug_assert_eq!(self.depth, 0, "every element closed");
        self.out
    }

    fn indent(&mut self) {
        for _ in 0..self.depth {
            self.out.push_str("  ");
        }
    }
}

/// ` a="v" b="w"`, the values escaped.
fn attributes(attrs: Attrs<'_>) -> String {
    attrs
        .iter()
        .map(|(k, v)| format!(" {k}=\"{}\"", escape(v)))
        .collect()
}

/// `<a>x</a><b>y</b>`, the texts escaped.
fn inline(items: &[(&str, &str)]) -> String {
    items
        .iter()
        .map(|(tag, text)| format!("<{tag}>{}</{tag}>", escape(text)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_nest_and_values_are_escaped() {
        let mut x = Xml::new();
        x.raw("<?xml version=\"1.0\"?>");
        x.open("a", &[("name", "x<\"&>")]);
        x.leaf("b", "1 < 2");
        x.group("c", &[("d", "0"), ("e", "&")]);
        x.empty("f", &[("g", "h")]);
        x.close("a");
        assert_eq!(
            x.finish(),
            "<?xml version=\"1.0\"?>\n<a name=\"x&lt;&quot;&amp;&gt;\">\n  <b>1 &lt; 2</b>\n  \
             <c><d>0</d><e>&amp;</e></c>\n  <f g=\"h\"/>\n</a>\n"
        );
    }
}
