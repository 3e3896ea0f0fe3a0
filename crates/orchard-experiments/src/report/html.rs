//! The self-contained HTML report (`report.html`): the Markdown report converted line by line
//! (the subset [`super::markdown`] writes: `#`/`##`/`###` headings, pipe tables, `- ` lists,
//! paragraphs, `**bold**` and `` `code` ``) with every figure link `![title](stem.svg)`
//! replaced by the figure's SVG inline, so the file needs nothing beside it.

use std::fmt::Write;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Escapes `s` and turns `` `code` `` and `**bold**` pairs into tags.
fn inline(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in escape(s).split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            for (j, p) in part.split("**").enumerate() {
                if j % 2 == 1 {
                    let _ = write!(out, "<strong>{p}</strong>");
                } else {
                    out.push_str(p);
                }
            }
        }
    }
    out
}

fn cells(line: &str) -> Vec<&str> {
    let t = line.trim().trim_start_matches('|').trim_end_matches('|');
    t.split('|').map(str::trim).collect()
}

/// The figure link of a line `![title](stem.svg)`: `(title, stem)`.
fn figure_link(line: &str) -> Option<(&str, &str)> {
    let rest = line.trim().strip_prefix("![")?;
    let (title, rest) = rest.split_once("](")?;
    let file = rest.strip_suffix(')')?;
    Some((title, file.strip_suffix(".svg")?))
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:2px 6px;text-align:left}\
th{background:#eee}figure{margin:1em 0}figure svg{max-width:100%;height:auto}code{background:#f3f3f3;padding:0 2px}";

/// Converts the Markdown report `md` to HTML, inlining the SVG of each figure from `svgs`
/// (`(stem, svg text)`); a figure without its SVG is left as a note.
pub fn render(md: &str, svgs: &[(String, String)]) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Orchard hand experiments</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
    );
    let lines: Vec<&str> = md.lines().collect();
    let mut i = 0;
    let mut paragraph: Vec<String> = Vec::new();
    let flush = |out: &mut String, p: &mut Vec<String>| {
        if !p.is_empty() {
            let _ = writeln!(out, "<p>{}</p>", p.join(" "));
            p.clear();
        }
    };
    while i < lines.len() {
        let line = lines[i];
        let trimmed = line.trim();
        if trimmed.is_empty() {
            flush(&mut out, &mut paragraph);
            i += 1;
        } else if let Some(h) = trimmed.strip_prefix("### ") {
            flush(&mut out, &mut paragraph);
            let _ = writeln!(out, "<h3>{}</h3>", inline(h));
            i += 1;
        } else if let Some(h) = trimmed.strip_prefix("## ") {
            flush(&mut out, &mut paragraph);
            let _ = writeln!(out, "<h2>{}</h2>", inline(h));
            i += 1;
        } else if let Some(h) = trimmed.strip_prefix("# ") {
            flush(&mut out, &mut paragraph);
            let _ = writeln!(out, "<h1>{}</h1>", inline(h));
            i += 1;
        } else if trimmed.starts_with('|') {
            flush(&mut out, &mut paragraph);
            out.push_str("<table>\n");
            let header = cells(trimmed);
            out.push_str("<tr>");
            for c in &header {
                let _ = write!(out, "<th>{}</th>", inline(c));
            }
            out.push_str("</tr>\n");
            i += 1;
            if i < lines.len() && lines[i].trim().starts_with("|-") {
                i += 1;
            }
            while i < lines.len() && lines[i].trim().starts_with('|') {
                out.push_str("<tr>");
                for c in cells(lines[i]) {
                    let _ = write!(out, "<td>{}</td>", inline(c));
                }
                out.push_str("</tr>\n");
                i += 1;
            }
            out.push_str("</table>\n");
        } else if trimmed.starts_with("- ") {
            flush(&mut out, &mut paragraph);
            out.push_str("<ul>\n");
            while i < lines.len() {
                let Some(item) = lines[i].trim().strip_prefix("- ") else {
                    break;
                };
                let _ = writeln!(out, "<li>{}</li>", inline(item));
                i += 1;
            }
            out.push_str("</ul>\n");
        } else if let Some((title, stem)) = figure_link(trimmed) {
            flush(&mut out, &mut paragraph);
            match svgs.iter().find(|(s, _)| s == stem) {
                Some((_, svg)) => {
                    // Drop any XML declaration: the SVG element is embedded in HTML.
                    let body = match svg.find("<svg") {
                        Some(k) => &svg[k..],
                        None => svg.as_str(),
                    };
                    let _ = writeln!(
                        out,
                        "<figure>\n{body}\n<figcaption>{}</figcaption>\n</figure>",
                        inline(title)
                    );
                }
                None => {
                    let _ = writeln!(out, "<p><em>figure {} not drawn</em></p>", inline(title));
                }
            }
            i += 1;
        } else {
            paragraph.push(inline(trimmed));
            i += 1;
        }
    }
    flush(&mut out, &mut paragraph);
    out.push_str("</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_figure_link_becomes_its_inline_svg_and_tables_become_rows() {
        let md = "# Title\n\nSome `code` and **bold** <x>.\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n- item\n\n![Fig](fig.svg)\n\n![Missing](gone.svg)\n";
        let svgs = vec![(
            "fig".to_string(),
            "<?xml version=\"1.0\"?>\n<svg width=\"10\"><circle r=\"1\"/></svg>".to_string(),
        )];
        let html = render(md, &svgs);
        assert!(html.contains("<h1>Title</h1>"));
        assert!(html.contains("<code>code</code> and <strong>bold</strong> &lt;x&gt;."));
        assert!(html.contains("<tr><th>a</th><th>b</th></tr>"));
        assert!(html.contains("<tr><td>1</td><td>2</td></tr>"));
        assert!(!html.contains("---"));
        assert!(html.contains("<li>item</li>"));
        assert!(html.contains("<svg width=\"10\"><circle r=\"1\"/></svg>"));
        assert!(!html.contains("<?xml"));
        assert!(html.contains("figure Missing not drawn"));
        assert!(!html.contains("fig.svg"));
    }
}
