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

/// `s` with the characters XML gives a meaning escaped (`&`, `<`, `>`,
/// `"`), for an attribute value or an element's text.
pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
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
