//! Parquet output of a batch (the `parquet` crate of Apache Arrow, without Arrow).
//!
//! # Schema
//! One flat column per field of [`super::BatchRow`], in its order: counts as `INT64`, reals as
//! `DOUBLE`, text as `BYTE_ARRAY` annotated `STRING` (UTF-8), flags as `BOOLEAN`; a column that
//! can be absent is `OPTIONAL` (null), the others `REQUIRED`. Snappy-compressed, row groups of
//! [`ROW_GROUP_ROWS`] rows. pandas, polars, pyarrow and DuckDB read it as it is.
//!
//! # Resuming
//! A Parquet file is only readable once its footer is written, so it cannot grow line by line
//! as CSV does. A run appends its rows in chunks to a journal beside the output
//! ([`journal_path`]: `<out>.partial.jsonl`, JSON lines); when the shard is done the rows of the
//! old output (if any) and of the journal are written, in cell order, to `<out>.tmp`, which is
//! renamed onto `<out>`; then the journal is removed. An interrupted run leaves the output as it
//! was and the journal with every finished chunk, and a rerun skips the rows of both.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{Compression, Repetition, Type as PhysicalType};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DataType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::{SerializedColumnWriter, SerializedFileWriter};
use parquet::record::Field;
use parquet::schema::types::Type;

use super::{io_error, BatchRow, Cell, ColumnKind, COLUMNS};
use crate::PlanningError;

/// Rows per row group.
pub const ROW_GROUP_ROWS: usize = 65_536;

/// The journal of an unfinished run into the Parquet file `out`.
pub fn journal_path(out: &Path) -> PathBuf {
    let mut name = out.as_os_str().to_os_string();
    name.push(".partial.jsonl");
    PathBuf::from(name)
}

fn temp_path(out: &Path) -> PathBuf {
    let mut name = out.as_os_str().to_os_string();
    name.push(".tmp");
    PathBuf::from(name)
}

fn schema() -> parquet::errors::Result<Type> {
    let fields = COLUMNS
        .iter()
        .map(|c| {
            let (physical, logical) = match c.kind {
                ColumnKind::Count => (PhysicalType::INT64, None),
                ColumnKind::Real => (PhysicalType::DOUBLE, None),
                ColumnKind::Flag => (PhysicalType::BOOLEAN, None),
                ColumnKind::Text => (
                    PhysicalType::BYTE_ARRAY,
                    Some(parquet::basic::LogicalType::String),
                ),
            };
            let repetition = if c.optional {
                Repetition::OPTIONAL
            } else {
                Repetition::REQUIRED
            };
            Type::primitive_type_builder(c.name, physical)
                .with_repetition(repetition)
                .with_logical_type(logical)
                .build()
                .map(Arc::new)
        })
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    Type::group_type_builder("batch_row")
        .with_fields(fields)
        .build()
}

/// One column's values: the present ones, and (for an optional column) the definition level
/// of every row (1 present, 0 null).
fn split<T>(values: impl Iterator<Item = Option<T>>, optional: bool) -> (Vec<T>, Option<Vec<i16>>) {
    let mut present = Vec::new();
    let mut levels = Vec::new();
    for v in values {
        levels.push(i16::from(v.is_some()));
        present.extend(v);
    }
    (present, optional.then_some(levels))
}

/// Writes one column of physical type `T` from each row's value (`None`: null).
fn write_typed<T: DataType>(
    column: &mut SerializedColumnWriter<'_>,
    cells: impl Iterator<Item = Option<T::T>>,
    optional: bool,
) -> parquet::errors::Result<()> {
    let (v, d) = split(cells, optional);
    column.typed::<T>().write_batch(&v, d.as_deref(), None)?;
    Ok(())
}

fn write_column(
    column: &mut SerializedColumnWriter<'_>,
    index: usize,
    rows: &[BatchRow],
) -> parquet::errors::Result<()> {
    let spec = &COLUMNS[index];
    let o = spec.optional;
    // The table's kinds match its getters (a unit test of `batch` checks), so the `_` arms
    // below are never taken.
    let cells = rows.iter().map(|r| (spec.get)(r));
    match spec.kind {
        ColumnKind::Count => write_typed::<Int64Type>(
            column,
            cells.map(|c| match c {
                Cell::Count(n) => n.map(|n| n as i64),
                _ => None,
            }),
            o,
        ),
        ColumnKind::Real => write_typed::<DoubleType>(
            column,
            cells.map(|c| match c {
                Cell::Real(x) => x,
                _ => None,
            }),
            o,
        ),
        ColumnKind::Flag => write_typed::<BoolType>(
            column,
            cells.map(|c| match c {
                Cell::Flag(b) => b,
                _ => None,
            }),
            o,
        ),
        ColumnKind::Text => write_typed::<ByteArrayType>(
            column,
            cells.map(|c| match c {
                Cell::Text(s) => s.map(ByteArray::from),
                _ => None,
            }),
            o,
        ),
    }
}

fn write_file(file: File, rows: &[BatchRow]) -> parquet::errors::Result<()> {
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_created_by(format!("orchard-hand {}", env!("CARGO_PKG_VERSION")))
        .build();
    let mut writer = SerializedFileWriter::new(file, Arc::new(schema()?), Arc::new(props))?;
    for group in rows.chunks(ROW_GROUP_ROWS) {
        let mut rg = writer.next_row_group()?;
        let mut index = 0;
        while let Some(mut column) = rg.next_column()? {
            write_column(&mut column, index, group)?;
            column.close()?;
            index += 1;
        }
        rg.close()?;
    }
    writer.close()?;
    Ok(())
}

/// Writes `rows` to `path` as Parquet, replacing it atomically (through `<path>.tmp`).
pub fn write(path: &Path, rows: &[BatchRow]) -> Result<(), PlanningError> {
    let tmp = temp_path(path);
    let file = File::create(&tmp).map_err(|e| io_error(&tmp, e))?;
    if let Err(e) = write_file(file, rows) {
        let _ = std::fs::remove_file(&tmp);
        return Err(io_error(path, e));
    }
    std::fs::rename(&tmp, path).map_err(|e| io_error(path, e))
}

fn json_of(field: &Field) -> Option<serde_json::Value> {
    use serde_json::Value;
    Some(match field {
        Field::Null => Value::Null,
        Field::Bool(b) => Value::Bool(*b),
        Field::Long(n) => Value::from(*n),
        Field::Double(x) => Value::from(*x),
        Field::Str(s) => Value::String(s.clone()),
        _ => return None,
    })
}

/// Reads the rows of a Parquet batch file, in file order. A file that is not Parquet, or whose
/// columns are not the batch's, is an error naming it.
pub fn read(path: &Path) -> Result<Vec<BatchRow>, PlanningError> {
    let file = File::open(path).map_err(|e| io_error(path, e))?;
    let reader = SerializedFileReader::new(file).map_err(|e| {
        io_error(
            path,
            format!("not a complete Parquet file ({e}); an interrupted run leaves the output unchanged, so this file was not written by a batch"),
        )
    })?;
    let names: Vec<String> = reader
        .metadata()
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    let expected: Vec<&str> = COLUMNS.iter().map(|c| c.name).collect();
    if names != expected {
        return Err(io_error(
            path,
            format!("columns {names:?} are not a batch's ({expected:?})"),
        ));
    }
    let mut rows = Vec::new();
    for (n, row) in reader
        .get_row_iter(None)
        .map_err(|e| io_error(path, e))?
        .enumerate()
    {
        let bad = |what: String| io_error(path, format!("row {n}: {what}"));
        let row = row.map_err(|e| bad(e.to_string()))?;
        let mut obj = serde_json::Map::new();
        for (name, field) in row.get_column_iter() {
            let value = json_of(field)
                .ok_or_else(|| bad(format!("column {name}: unexpected type {field:?}")))?;
            obj.insert(name.clone(), value);
        }
        rows.push(
            serde_json::from_value(serde_json::Value::Object(obj))
                .map_err(|e| bad(e.to_string()))?,
        );
    }
    Ok(rows)
}
