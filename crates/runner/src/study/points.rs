//! The table of a points design (`[design] method = "points"`, `slosh evaluate --points`):
//! one row a point, one column per study key, and optionally an `id` column (kept in every
//! output row) and a `seed` column (the row's runs' seed).
//!
//! A table is CSV (a header row, then a row per point; read from a file or from standard
//! input) or Parquet (numeric columns as numbers, names as strings). A categorical key's
//! column holds its level names (`tank.cargo = rigid`). Every value is checked here as a
//! value (a number, a name, a whole seed, a unique id); whether it is in its key's range is
//! checked with the study's other cells ([`super::Study::parse`]), and both kinds of error
//! name the table, the row and the column.

use std::path::Path;

use crate::input::read_bounded;

use polars::prelude::{DataType, ParquetReader, SerReader};
use sha2::{Digest, Sha256};
use slosh_sampler::PointRows;

use super::config::CATEGORICAL;
use super::factor::Factor;

/// Largest table of points read, bytes (256 MiB: ten million rows of a few factors).
pub const MAX_POINTS_BYTES: u64 = 256 << 20;

use crate::results::ID_COLUMN;
/// The name of the column of a row's seed.
pub const SEED_COLUMN: &str = "seed";

/// How a table of points is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointsFormat {
    /// Comma-separated values with a header row.
    Csv,
    /// Apache Parquet.
    Parquet,
}

/// A table of points as read, before it is parsed.
#[derive(Debug, Clone)]
pub struct PointsInput {
    /// How messages name it: the path as given, or `standard input`.
    pub name: String,
    /// Its bytes.
    pub bytes: Vec<u8>,
    /// Its format.
    pub format: PointsFormat,
}

impl PointsInput {
    /// Reads `path` (anchored at `anchor` when relative), or CSV from standard input for
    /// `-`. A `.parquet` file is Parquet, anything else CSV.
    pub fn read(path: &str, anchor: &Path) -> Result<PointsInput, String> {
        let too_large = |name: &str| {
            format!(
                "{name}: larger than {} MiB: expected a table of points of at most {} MiB",
                MAX_POINTS_BYTES >> 20,
                MAX_POINTS_BYTES >> 20
            )
        };
        if path == "-" {
            let name = "standard input".to_string();
            let bytes = read_bounded(std::io::stdin(), MAX_POINTS_BYTES)
                .map_err(|e| format!("{name}: cannot read: {e}"))?
                .ok_or_else(|| too_large(&name))?;
            return Ok(PointsInput {
                name,
                bytes,
                format: PointsFormat::Csv,
            });
        }
        let full = anchor.join(path);
        let cannot = |e: std::io::Error| format!("{path}: cannot read {}: {e}", full.display());
        let file = std::fs::File::open(&full).map_err(cannot)?;
        if !file.metadata().is_ok_and(|m| m.is_file()) {
            return Err(format!(
                "{path}: not a regular file: expected a CSV or Parquet table of points"
            ));
        }
        // Read before it is parsed: a file that grows without end is cut here.
        let bytes = read_bounded(file, MAX_POINTS_BYTES)
            .map_err(cannot)?
            .ok_or_else(|| too_large(path))?;
        let format = if path.to_ascii_lowercase().ends_with(".parquet") {
            PointsFormat::Parquet
        } else {
            PointsFormat::Csv
        };
        Ok(PointsInput {
            name: path.to_string(),
            bytes,
            format,
        })
    }

    /// SHA-256 of the table's bytes, in hex (it enters the study's fingerprint).
    pub fn digest(&self) -> String {
        Sha256::digest(&self.bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }
}

/// A parsed table of points.
#[derive(Debug, Clone)]
pub struct PointsTable {
    /// The rows' factor values (a categorical key's as level indices).
    pub rows: PointRows,
    /// The factors, in column order.
    pub factors: Vec<Factor>,
    /// Each row's id, when the table has an `id` column.
    pub ids: Option<Vec<String>>,
}

/// One column as read: text (CSV, Parquet strings and booleans) or numbers (Parquet).
enum Values {
    Text(Vec<Option<String>>),
    Float(Vec<Option<f64>>),
    /// Integers, wide enough for every `u64` and `i64`.
    Int(Vec<Option<i128>>),
}

impl Values {
    /// Row `r` as text (a number as Rust writes it); `None` where it is missing.
    fn text(&self, r: usize) -> Option<String> {
        match self {
            Values::Text(v) => v[r].clone(),
            Values::Float(v) => v[r].map(|x| x.to_string()),
            Values::Int(v) => v[r].map(|i| i.to_string()),
        }
    }

    fn len(&self) -> usize {
        match self {
            Values::Text(v) => v.len(),
            Values::Float(v) => v.len(),
            Values::Int(v) => v.len(),
        }
    }
}

/// Where a value sits, for messages: `row 3 (line 4)` of a CSV, `row 3` of Parquet.
fn place(format: PointsFormat, row: usize) -> String {
    match format {
        PointsFormat::Csv => format!("row {} (line {})", row + 1, row + 2),
        PointsFormat::Parquet => format!("row {}", row + 1),
    }
}

/// Parses a table of points; `known` says which keys are numeric or categorical keys of the
/// study.
pub fn parse(input: &PointsInput, known: &dyn Fn(&str) -> bool) -> Result<PointsTable, String> {
    let name = &input.name;
    let columns = match input.format {
        PointsFormat::Csv => read_csv(input)?,
        PointsFormat::Parquet => read_parquet(input)?,
    };
    if columns.is_empty() {
        return Err(format!(
            "{name}: empty: expected a header row naming the factors (such as \
             maneuver.radius,tank.fill), then a row per point"
        ));
    }
    let rows = columns[0].1.len();
    if rows == 0 {
        return Err(format!(
            "{name}: a header only: expected at least one row of points"
        ));
    }
    let at = |row: usize, column: &str, what: String| {
        format!(
            "{name}: {}, column {column:?}: {what}",
            place(input.format, row)
        )
    };
    let mut seen = std::collections::BTreeSet::new();
    let mut factors = Vec::new();
    let mut factor_values: Vec<Vec<f64>> = Vec::new();
    let mut ids = None;
    let mut seeds = None;
    for (column, values) in &columns {
        if !seen.insert(column.as_str()) {
            return Err(format!(
                "{name}: column {column:?} appears twice: expected each key in one column"
            ));
        }
        if column == ID_COLUMN {
            ids = Some(parse_ids(values, &at)?);
        } else if column == SEED_COLUMN {
            seeds = Some(parse_seeds(values, &at)?);
        } else if let Some((_, names)) = CATEGORICAL.iter().find(|(k, _)| k == column) {
            factor_values.push(parse_levels(values, names, column, &at)?);
            factors.push(Factor {
                key: column.clone(),
                labels: Some(names.iter().map(|n| n.to_string()).collect()),
                log_spaced: false,
            });
        } else if known(column) {
            factor_values.push(parse_numbers(values, column, &at)?);
            factors.push(Factor {
                key: column.clone(),
                labels: None,
                log_spaced: false,
            });
        } else {
            return Err(format!(
                "{name}: column {column:?}: not a key of this study: expected a column per \
                 study key (such as maneuver.radius or tank.fill; a named key such as \
                 tank.cargo by its level names), {ID_COLUMN} or {SEED_COLUMN}"
            ));
        }
    }
    if factors.is_empty() {
        return Err(format!(
            "{name}: no factor column: expected at least one column named by a study key \
             (such as tank.fill) besides {ID_COLUMN} and {SEED_COLUMN}"
        ));
    }
    let mut values = Vec::with_capacity(rows * factors.len());
    for row in 0..rows {
        values.extend(factor_values.iter().map(|c| c[row]));
    }
    Ok(PointsTable {
        rows: PointRows::new(
            factors.iter().map(|f| f.key.clone()).collect(),
            rows as u64,
            values,
            seeds,
        ),
        factors,
        ids,
    })
}

type At<'a> = dyn Fn(usize, &str, String) -> String + 'a;

fn parse_ids(values: &Values, at: &At<'_>) -> Result<Vec<String>, String> {
    let ids: Vec<String> = (0..values.len())
        .map(|r| {
            values
                .text(r)
                .ok_or_else(|| at(r, ID_COLUMN, "missing id: expected an id per row".into()))
        })
        .collect::<Result<_, _>>()?;
    let mut first = std::collections::HashMap::with_capacity(ids.len());
    for (r, id) in ids.iter().enumerate() {
        if let Some(earlier) = first.insert(id.as_str(), r) {
            return Err(at(
                r,
                ID_COLUMN,
                format!(
                    "id {id:?} repeats that of row {}: expected a different id per row",
                    earlier + 1
                ),
            ));
        }
    }
    Ok(ids)
}

fn parse_seeds(values: &Values, at: &At<'_>) -> Result<Vec<u64>, String> {
    let expected = "expected a whole number from 0 to 18446744073709551615";
    let bad = |r: usize, shown: String| at(r, SEED_COLUMN, format!("{shown}: {expected}"));
    (0..values.len())
        .map(|r| match values {
            Values::Text(v) => match &v[r] {
                None => Err(bad(r, "missing seed".into())),
                Some(s) => s.parse::<u64>().map_err(|_| bad(r, format!("{s:?}"))),
            },
            Values::Int(v) => match v[r] {
                None => Err(bad(r, "missing seed".into())),
                Some(i) => u64::try_from(i).map_err(|_| bad(r, i.to_string())),
            },
            // A float cannot hold every 64-bit seed: a seed read as one would not be the
            // seed written.
            Values::Float(_) => Err(bad(r, "a floating-point column".into())),
        })
        .collect()
}

fn parse_levels(
    values: &Values,
    names: &[&str],
    column: &str,
    at: &At<'_>,
) -> Result<Vec<f64>, String> {
    let expected = format!("expected one of {}", names.join(", "));
    let Values::Text(v) = values else {
        return Err(at(
            0,
            column,
            format!("numbers: {expected} (a name per row)"),
        ));
    };
    v.iter()
        .enumerate()
        .map(|(r, s)| match s {
            None => Err(at(r, column, format!("missing value: {expected}"))),
            Some(s) => names
                .iter()
                .position(|n| n == s)
                .map(|i| i as f64)
                .ok_or_else(|| at(r, column, format!("{s:?}: {expected}"))),
        })
        .collect()
}

fn parse_numbers(values: &Values, column: &str, at: &At<'_>) -> Result<Vec<f64>, String> {
    let expected = "expected a finite number";
    let check = |r: usize, x: f64| {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(at(r, column, format!("{x}: {expected}")))
        }
    };
    (0..values.len())
        .map(|r| match values {
            Values::Text(v) => match &v[r] {
                None => Err(at(r, column, format!("missing value: {expected}"))),
                Some(s) => match s.parse::<f64>() {
                    Ok(x) => check(r, x),
                    Err(_) => Err(at(r, column, format!("{s:?}: {expected}"))),
                },
            },
            Values::Float(v) => match v[r] {
                None => Err(at(r, column, format!("missing value: {expected}"))),
                Some(x) => check(r, x),
            },
            Values::Int(v) => match v[r] {
                None => Err(at(r, column, format!("missing value: {expected}"))),
                Some(i) => check(r, i as f64),
            },
        })
        .collect()
}

/// A CSV table's columns: every field as text (trimmed; an empty field is missing).
fn read_csv(input: &PointsInput) -> Result<Vec<(String, Values)>, String> {
    let name = &input.name;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(input.bytes.as_slice());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| format!("{name}: {e}: expected a CSV header row naming the factors"))?
        .iter()
        .map(str::to_string)
        .collect();
    if header.iter().all(String::is_empty) {
        return Ok(Vec::new());
    }
    if let Some(i) = header.iter().position(String::is_empty) {
        return Err(format!(
            "{name}: column {} of the header has no name: expected a name per column",
            i + 1
        ));
    }
    let mut columns: Vec<Vec<Option<String>>> = vec![Vec::new(); header.len()];
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| match e.kind() {
            csv::ErrorKind::UnequalLengths {
                expected_len, len, ..
            } => format!(
                "{name}: {}: {len} field(s): expected {expected_len}, one per column of the \
                 header",
                place(PointsFormat::Csv, row)
            ),
            _ => format!("{name}: {}: {e}", place(PointsFormat::Csv, row)),
        })?;
        for (column, field) in columns.iter_mut().zip(record.iter()) {
            column.push((!field.is_empty()).then(|| field.to_string()));
        }
    }
    Ok(header
        .into_iter()
        .zip(columns)
        .map(|(h, c)| (h, Values::Text(c)))
        .collect())
}

/// A Parquet table's columns: strings and booleans as text, floats and integers as numbers.
fn read_parquet(input: &PointsInput) -> Result<Vec<(String, Values)>, String> {
    let name = &input.name;
    let unreadable = |e: String| format!("{name}: not a readable Parquet table of points: {e}");
    let df = ParquetReader::new(std::io::Cursor::new(input.bytes.as_slice()))
        .finish()
        .map_err(|e| unreadable(e.to_string()))?;
    let mut columns = Vec::with_capacity(df.width());
    for column in df.columns() {
        let series = column.as_materialized_series();
        let key = series.name().to_string();
        let values = match series.dtype() {
            DataType::String => Values::Text(
                series
                    .str()
                    .map_err(|e| unreadable(e.to_string()))?
                    .iter()
                    .map(|s| s.map(str::to_string))
                    .collect(),
            ),
            DataType::Boolean => Values::Text(
                series
                    .bool()
                    .map_err(|e| unreadable(e.to_string()))?
                    .iter()
                    .map(|b| b.map(|b| b.to_string()))
                    .collect(),
            ),
            DataType::Float32 | DataType::Float64 => Values::Float(
                series
                    .cast(&DataType::Float64)
                    .and_then(|s| s.f64().cloned())
                    .map_err(|e| unreadable(e.to_string()))?
                    .iter()
                    .collect(),
            ),
            DataType::UInt64 => Values::Int(
                series
                    .u64()
                    .map_err(|e| unreadable(e.to_string()))?
                    .iter()
                    .map(|v| v.map(i128::from))
                    .collect(),
            ),
            d if d.is_integer() => Values::Int(
                series
                    .cast(&DataType::Int64)
                    .and_then(|s| s.i64().cloned())
                    .map_err(|e| unreadable(e.to_string()))?
                    .iter()
                    .map(|v| v.map(i128::from))
                    .collect(),
            ),
            other => {
                return Err(format!(
                    "{name}: column {key:?} holds {other}: expected numbers, or names for a \
                     named key, id or seed"
                ));
            }
        };
        columns.push((key, values));
    }
    Ok(columns)
}
