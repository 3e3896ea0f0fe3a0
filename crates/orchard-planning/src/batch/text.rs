//! The text formats of a batch: CSV (a header of [`COLUMNS`], then one line per row; fields
//! with a comma or a quote are quoted, quotes doubled, newlines in a reason become spaces;
//! numbers in Rust's shortest round-trip `{:e}` form, so they read back bit for bit; an absent
//! value is an empty field) and JSON lines (one serde object per line).
//!
//! Both are append-only: a run adds its rows in chunks, and a cut-off last line (an interrupted
//! write) is dropped before a rerun appends again.

use std::collections::HashSet;
use std::fs::OpenOptions;
use std::path::Path;

use super::{io_error, BatchRow, Cell, ColumnKind, RowKey, COLUMNS};
use crate::PlanningError;

/// Which text format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Text {
    Csv,
    JsonLines,
}

fn csv_field(s: &str) -> String {
    let s = s.replace(['\n', '\r'], " ");
    if s.contains([',', '"']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

fn csv_cell(cell: Cell<'_>) -> String {
    match cell {
        Cell::Count(v) => v.map_or_else(String::new, |n| n.to_string()),
        Cell::Real(v) => v.map_or_else(String::new, |x| format!("{x:e}")),
        Cell::Text(v) => v.map_or_else(String::new, csv_field),
        Cell::Flag(v) => v.map_or_else(String::new, |b| b.to_string()),
    }
}

fn csv_line(r: &BatchRow) -> String {
    COLUMNS
        .iter()
        .map(|c| csv_cell((c.get)(r)))
        .collect::<Vec<_>>()
        .join(",")
}

/// Splits one CSV line (quoted fields with doubled quotes; no newlines inside fields).
fn csv_split(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut field)),
            (c, _) => field.push(c),
        }
    }
    out.push(field);
    out
}

fn csv_value(kind: ColumnKind, optional: bool, v: &str) -> serde_json::Value {
    use serde_json::Value;
    match kind {
        ColumnKind::Text if v.is_empty() && optional => Value::Null,
        ColumnKind::Text => Value::String(v.to_string()),
        _ if v.is_empty() => Value::Null,
        ColumnKind::Flag => Value::Bool(v == "true"),
        ColumnKind::Count => v.parse::<u64>().map_or(Value::Null, Value::from),
        ColumnKind::Real => v.parse::<f64>().map_or(Value::Null, Value::from),
    }
}

fn header() -> String {
    COLUMNS.iter().map(|c| c.name).collect::<Vec<_>>().join(",")
}

impl Text {
    /// What a new file starts with (the CSV header line, with its newline).
    pub(super) fn preamble(self) -> String {
        match self {
            Text::Csv => format!("{}\n", header()),
            Text::JsonLines => String::new(),
        }
    }

    /// One row as a line, with its newline.
    pub(super) fn line(self, row: &BatchRow, path: &Path) -> Result<String, PlanningError> {
        let mut s = match self {
            Text::Csv => csv_line(row),
            Text::JsonLines => serde_json::to_string(row).map_err(|e| io_error(path, e))?,
        };
        s.push('\n');
        Ok(s)
    }

    /// The rows of a file's text (complete lines only), in file order.
    pub(super) fn parse(self, text: &str, path: &Path) -> Result<Vec<BatchRow>, PlanningError> {
        let mut rows = Vec::new();
        for (n, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let bad = |what: String| io_error(path, format!("line {}: {what}", n + 1));
            let row = match self {
                Text::JsonLines => serde_json::from_str(line).map_err(|e| bad(e.to_string()))?,
                Text::Csv => {
                    let f = csv_split(line);
                    if n == 0 {
                        if line != header() {
                            return Err(bad("not a batch CSV header".into()));
                        }
                        continue;
                    }
                    if f.len() != COLUMNS.len() {
                        return Err(bad(format!(
                            "{} fields where a row has {}",
                            f.len(),
                            COLUMNS.len()
                        )));
                    }
                    let obj: serde_json::Map<String, serde_json::Value> = COLUMNS
                        .iter()
                        .zip(&f)
                        .map(|(c, v)| (c.name.to_string(), csv_value(c.kind, c.optional, v)))
                        .collect();
                    serde_json::from_value(serde_json::Value::Object(obj))
                        .map_err(|e| bad(e.to_string()))?
                }
            };
            rows.push(row);
        }
        Ok(rows)
    }

    /// The keys of the complete rows in `path` (none if it does not exist). A last line without
    /// its newline (a cut-off write) is first removed from the file.
    pub(super) fn keys_after_repair(self, path: &Path) -> Result<HashSet<RowKey>, PlanningError> {
        if !path.exists() {
            return Ok(HashSet::new());
        }
        let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
        let complete = text.rfind('\n').map_or(0, |i| i + 1);
        if complete < text.len() {
            let f = OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| io_error(path, e))?;
            f.set_len(complete as u64).map_err(|e| io_error(path, e))?;
        }
        Ok(self
            .parse(&text[..complete], path)?
            .iter()
            .map(BatchRow::key)
            .collect())
    }
}
