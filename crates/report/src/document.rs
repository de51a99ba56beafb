//! The reproduction report: one folder with `index.html` (self-contained: the figures beside
//! it, no network) and the same content as `report.md`.
//!
//! The content is plain data ([`Document`]): sections of paragraphs, figures (image files with
//! the command that makes them alone, their data files and a comparison with the paper's text)
//! and tables (the validation table: paper value, our value, difference, method and accuracy,
//! verdict). Rendering escapes all text for HTML.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::ReportError;
use crate::write::atomic_write;

/// A figure of the report.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// Identifier, e.g. `"fig04"`.
    pub id: String,
    /// Caption.
    pub title: String,
    /// Image file names relative to the report folder (PNG first; SVG beside it).
    pub images: Vec<String>,
    /// Data files relative to the report folder.
    pub data: Vec<String>,
    /// The command that makes this figure alone.
    pub command: String,
    /// One or two sentences comparing the figure with the paper's text.
    pub comparison: String,
}

/// A table with a header row.
#[derive(Debug, Clone, Serialize)]
pub struct Table {
    /// Caption.
    pub title: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

/// One block of a section.
#[derive(Debug, Clone, Serialize)]
pub enum Block {
    /// A paragraph of text.
    Paragraph(String),
    /// A figure.
    Figure(Figure),
    /// A table (without a caption when its title is empty).
    Table(Table),
    /// Preformatted text (a command line), shown as is.
    Code(String),
    /// A list of items.
    List(Vec<String>),
}

/// A section (without a heading when its title is empty: the text under the document's title).
#[derive(Debug, Clone, Serialize)]
pub struct Section {
    /// Heading.
    pub title: String,
    /// Content.
    pub blocks: Vec<Block>,
}

impl Section {
    /// The section `title` (empty: no heading) holding `blocks`.
    pub fn new(title: impl Into<String>, blocks: Vec<Block>) -> Self {
        Self {
            title: title.into(),
            blocks,
        }
    }
}

impl Block {
    /// A [`Block::Table`] captioned `title` (empty: no caption) with the column names
    /// `header` and the given rows.
    pub fn table(title: impl Into<String>, header: &[&str], rows: Vec<Vec<String>>) -> Self {
        Block::Table(Table {
            title: title.into(),
            header: header.iter().map(|h| h.to_string()).collect(),
            rows,
        })
    }
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct Document {
    /// Title.
    pub title: String,
    /// Sections in order.
    pub sections: Vec<Section>,
}

impl Document {
    /// Writes `index.html` and `report.md` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), ReportError> {
        atomic_write(&dir.join("index.html"), self.html().as_bytes())?;
        atomic_write(&dir.join("report.md"), self.markdown().as_bytes())?;
        Ok(())
    }

    /// The report as Markdown.
    pub fn markdown(&self) -> String {
        let mut s = format!("# {}\n\n", self.title);
        for sec in &self.sections {
            if !sec.title.is_empty() {
                let _ = write!(s, "## {}\n\n", sec.title);
            }
            for b in &sec.blocks {
                match b {
                    Block::Paragraph(p) => {
                        let _ = write!(s, "{p}\n\n");
                    }
                    Block::Figure(f) => {
                        let _ = write!(s, "### {}\n\n", f.title);
                        if let Some(img) = f.images.first() {
                            let _ = write!(s, "![{}]({img})\n\n", f.title);
                        }
                        let _ = write!(s, "{}\n\n", f.comparison);
                        let _ = write!(s, "Command: `{}`", f.command);
                        if !f.data.is_empty() {
                            let links: Vec<String> = f
                                .images
                                .iter()
                                .chain(&f.data)
                                .map(|d| format!("[{d}]({d})"))
                                .collect();
                            let _ = write!(s, "; files: {}", links.join(", "));
                        }
                        s.push_str("\n\n");
                    }
                    Block::Code(c) => {
                        let _ = write!(s, "```\n{c}\n```\n\n");
                    }
                    Block::List(items) => {
                        for i in items {
                            let _ = writeln!(s, "- {i}");
                        }
                        s.push('\n');
                    }
                    Block::Table(t) => {
                        if !t.title.is_empty() {
                            let _ = write!(s, "**{}**\n\n", t.title);
                        }
                        let _ = writeln!(s, "| {} |", t.header.join(" | "));
                        let _ = writeln!(s, "|{}", "---|".repeat(t.header.len()));
                        for r in &t.rows {
                            let cells: Vec<String> =
                                r.iter().map(|c| c.replace('|', "\\|")).collect();
                            let _ = writeln!(s, "| {} |", cells.join(" | "));
                        }
                        s.push('\n');
                    }
                }
            }
        }
        s
    }

    /// The report as a self-contained HTML page.
    pub fn html(&self) -> String {
        let mut s = String::new();
        let _ = write!(
            s,
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n\
             <style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.45}}\
             img{{max-width:100%;border:1px solid #ddd}}table{{border-collapse:collapse;font-size:90%}}\
             td,th{{border:1px solid #bbb;padding:3px 6px;vertical-align:top}}code{{background:#f4f4f4}}\
             .differs{{background:#fff3e0}}</style></head><body>\n<h1>{}</h1>\n",
            esc(&self.title),
            esc(&self.title)
        );
        for sec in &self.sections {
            if !sec.title.is_empty() {
                let _ = writeln!(s, "<h2>{}</h2>", esc(&sec.title));
            }
            for b in &sec.blocks {
                match b {
                    Block::Paragraph(p) => {
                        let _ = writeln!(s, "<p>{}</p>", esc(p));
                    }
                    Block::Figure(f) => {
                        let _ = writeln!(s, "<h3 id=\"{}\">{}</h3>", esc(&f.id), esc(&f.title));
                        if let Some(img) = f.images.first() {
                            let _ =
                                writeln!(s, "<img src=\"{}\" alt=\"{}\">", esc(img), esc(&f.title));
                        }
                        let _ = writeln!(s, "<p>{}</p>", esc(&f.comparison));
                        let files: Vec<String> = f
                            .images
                            .iter()
                            .chain(&f.data)
                            .map(|d| format!("<a href=\"{0}\">{0}</a>", esc(d)))
                            .collect();
                        let _ = writeln!(
                            s,
                            "<p>Command: <code>{}</code><br>Files: {}</p>",
                            esc(&f.command),
                            files.join(", ")
                        );
                    }
                    Block::Code(c) => {
                        let _ = writeln!(s, "<pre><code>{}</code></pre>", esc(c));
                    }
                    Block::List(items) => {
                        s.push_str("<ul>");
                        for i in items {
                            let _ = write!(s, "<li>{}</li>", esc(i));
                        }
                        s.push_str("</ul>\n");
                    }
                    Block::Table(t) => {
                        if !t.title.is_empty() {
                            let _ = write!(s, "<p><b>{}</b></p>", esc(&t.title));
                        }
                        s.push_str("<table><tr>\n");
                        for h in &t.header {
                            let _ = write!(s, "<th>{}</th>", esc(h));
                        }
                        s.push_str("</tr>\n");
                        for r in &t.rows {
                            let class = if r.iter().any(|c| c.starts_with("differs")) {
                                " class=\"differs\""
                            } else {
                                ""
                            };
                            let _ = write!(s, "<tr{class}>");
                            for c in r {
                                let _ = write!(s, "<td>{}</td>", esc(c));
                            }
                            s.push_str("</tr>\n");
                        }
                        s.push_str("</table>\n");
                    }
                }
            }
        }
        s.push_str("</body></html>\n");
        s
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_escaped_html_and_markdown() {
        let d = Document {
            title: "T <1>".into(),
            sections: vec![Section {
                title: "S".into(),
                blocks: vec![
                    Block::Paragraph("a & b".into()),
                    Block::Table(Table {
                        title: "v".into(),
                        header: vec!["x".into(), "verdict".into()],
                        rows: vec![vec!["1|2".into(), "differs: because".into()]],
                    }),
                ],
            }],
        };
        let h = d.html();
        assert!(
            h.contains("T &lt;1&gt;") && h.contains("a &amp; b") && h.contains("class=\"differs\"")
        );
        let m = d.markdown();
        assert!(m.contains("| 1\\|2 | differs: because |"));
    }

    #[test]
    fn untitled_sections_and_tables_code_and_lists() {
        let d = Document {
            title: "T".into(),
            sections: vec![Section {
                title: String::new(),
                blocks: vec![
                    Block::Code("hunting follow".into()),
                    Block::Table(Table {
                        title: String::new(),
                        header: vec!["a".into()],
                        rows: vec![vec!["1".into()]],
                    }),
                    Block::List(vec!["x <y>".into()]),
                ],
            }],
        };
        assert_eq!(
            d.markdown(),
            "# T\n\n```\nhunting follow\n```\n\n| a |\n|---|\n| 1 |\n\n- x <y>\n\n"
        );
        let h = d.html();
        assert!(!h.contains("<h2>") && !h.contains("<b></b>"));
        assert!(
            h.contains("<pre><code>hunting follow</code></pre>")
                && h.contains("<li>x &lt;y&gt;</li>")
        );
    }
}
