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

/// Most rows of a table of points (as many as the largest CSV table can hold: a row a
/// point, two bytes at least).
pub const MAX_POINTS_ROWS: usize = (MAX_POINTS_BYTES / 2) as usize;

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
    /// The memory the parsed table holds, bytes (it stays in memory while the study runs).
    pub bytes: f64,
}

/// One column as read from Parquet: text (strings and booleans) or numbers.
enum Values {
    Text(Vec<Option<String>>),
    Float(Vec<Option<f64>>),
    /// Integers, wide enough for every `u64` and `i64`.
    Int(Vec<Option<i128>>),
}

impl Values {
    fn cell(&self, r: usize) -> Cell<'_> {
        match self {
            Values::Text(v) => v[r].as_deref().map_or(Cell::Missing, Cell::Text),
            Values::Float(v) => v[r].map_or(Cell::Missing, Cell::Float),
            Values::Int(v) => v[r].map_or(Cell::Missing, Cell::Int),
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

/// One value as read: missing, text (CSV, Parquet strings and booleans) or a number.
#[derive(Clone, Copy)]
enum Cell<'a> {
    Missing,
    Text(&'a str),
    Float(f64),
    Int(i128),
}

/// What a column holds, from its name.
#[derive(Clone, Copy)]
enum Kind {
    Id,
    Seed,
    Level(&'static [&'static str]),
    Number,
}

/// Where a value sits, for messages: `row 3 (line 4)` of a CSV (the line the row starts
/// on), `row 3` of Parquet.
fn place(row: usize, line: Option<u64>) -> String {
    match line {
        Some(line) => format!("row {} (line {line})", row + 1),
        None => format!("row {}", row + 1),
    }
}

/// Bytes a row's id takes in memory besides its text: the string and its allocation, and
/// the index that finds repeated ids.
const ID_OVERHEAD_BYTES: f64 = 56.0;

/// The table as it is parsed: values row by row (8 bytes each, straight from the text).
struct Builder<'a> {
    name: &'a str,
    kinds: Vec<(String, Kind)>,
    values: Vec<f64>,
    ids: Option<Vec<String>>,
    seeds: Option<Vec<u64>>,
    rows: usize,
}

impl<'a> Builder<'a> {
    /// The columns' kinds from the header: each key once, every column known.
    fn new(
        name: &'a str,
        header: Vec<String>,
        known: &dyn Fn(&str) -> bool,
    ) -> Result<Builder<'a>, String> {
        let mut seen = std::collections::BTreeSet::new();
        let mut kinds = Vec::with_capacity(header.len());
        for column in header {
            if !seen.insert(column.clone()) {
                return Err(format!(
                    "{name}: column {column:?} appears twice: expected each key in one column"
                ));
            }
            let kind = if column == ID_COLUMN {
                Kind::Id
            } else if column == SEED_COLUMN {
                Kind::Seed
            } else if let Some((_, names)) = CATEGORICAL.iter().find(|(k, _)| *k == column) {
                Kind::Level(names)
            } else if known(&column) {
                Kind::Number
            } else {
                return Err(format!(
                    "{name}: column {column:?}: not a key of this study: expected a column per \
                     study key (such as maneuver.radius or tank.fill; a named key such as \
                     tank.cargo by its level names), {ID_COLUMN} or {SEED_COLUMN}"
                ));
            };
            kinds.push((column, kind));
        }
        if !kinds
            .iter()
            .any(|(_, k)| matches!(k, Kind::Level(_) | Kind::Number))
        {
            return Err(format!(
                "{name}: no factor column: expected at least one column named by a study key \
                 (such as tank.fill) besides {ID_COLUMN} and {SEED_COLUMN}"
            ));
        }
        let has = |want: fn(&Kind) -> bool| kinds.iter().any(|(_, k)| want(k));
        let ids = has(|k| matches!(k, Kind::Id)).then(Vec::new);
        let seeds = has(|k| matches!(k, Kind::Seed)).then(Vec::new);
        Ok(Builder {
            name,
            kinds,
            values: Vec::new(),
            ids,
            seeds,
            rows: 0,
        })
    }

    fn factors(&self) -> usize {
        self.kinds
            .iter()
            .filter(|(_, k)| matches!(k, Kind::Level(_) | Kind::Number))
            .count()
    }

    /// Refuses a table of about `rows` rows and `text` bytes whose parsed values would not
    /// fit in the memory available, before any is parsed.
    fn check_memory(&self, rows: usize, text: usize) -> Result<(), String> {
        let per_row = 8.0 * (self.factors() + usize::from(self.seeds.is_some())) as f64
            + if self.ids.is_some() {
                ID_OVERHEAD_BYTES
            } else {
                0.0
            };
        let need = rows as f64 * per_row + if self.ids.is_some() { text as f64 } else { 0.0 };
        crate::budget::check_available(
            "memory",
            need,
            crate::budget::available_memory(),
            "expected a smaller table of points (split it into several studies)",
        )
        .map_err(|e| format!("{}: about {rows} rows: {e}", self.name))
    }

    /// Adds row `self.rows` from its cells, in column order; `line` is where a CSV row
    /// starts.
    fn push_row<'c>(
        &mut self,
        cells: impl Iterator<Item = Cell<'c>>,
        line: Option<u64>,
    ) -> Result<(), String> {
        let row = self.rows;
        let name = self.name;
        let at = |column: &str, what: String| {
            format!("{name}: {}, column {column:?}: {what}", place(row, line))
        };
        for ((column, kind), cell) in self.kinds.iter().zip(cells) {
            match kind {
                Kind::Id => {
                    let id = match cell {
                        // Kept verbatim (spaces included): the id is the caller's key.
                        Cell::Text(s) if !s.trim().is_empty() => s.to_string(),
                        Cell::Missing | Cell::Text(_) => {
                            return Err(at(column, "missing id: expected an id per row".into()));
                        }
                        Cell::Float(x) => x.to_string(),
                        Cell::Int(i) => i.to_string(),
                    };
                    self.ids.as_mut().expect("an id column").push(id);
                }
                Kind::Seed => {
                    let seed = parse_seed(cell).map_err(|e| at(column, e))?;
                    self.seeds.as_mut().expect("a seed column").push(seed);
                }
                Kind::Level(names) => {
                    let level = parse_level(cell, names).map_err(|e| at(column, e))?;
                    self.values.push(level);
                }
                Kind::Number => {
                    let x = parse_number(cell).map_err(|e| at(column, e))?;
                    self.values.push(x);
                }
            }
        }
        self.rows += 1;
        Ok(())
    }

    /// The table, once every row is in; `line_of` finds a CSV row's line for the message
    /// of a repeated id.
    fn finish(self, line_of: &dyn Fn(usize) -> Option<u64>) -> Result<PointsTable, String> {
        let name = self.name;
        if self.rows == 0 {
            return Err(format!(
                "{name}: a header only: expected at least one row of points"
            ));
        }
        if let Some(ids) = &self.ids {
            // Repeated ids by sorting the rows' indices (4 bytes a row, not a hash map of
            // every id): the first row, in table order, whose id an earlier row has.
            let mut order: Vec<u32> = (0..ids.len() as u32).collect();
            order.sort_unstable_by(|&a, &b| ids[a as usize].cmp(&ids[b as usize]).then(a.cmp(&b)));
            let repeat = order
                .windows(2)
                .filter(|w| ids[w[0] as usize] == ids[w[1] as usize])
                .map(|w| (w[1] as usize, w[0] as usize))
                .min();
            if let Some((r, _)) = repeat {
                let first = order
                    .iter()
                    .map(|&i| i as usize)
                    .find(|&i| ids[i] == ids[r])
                    .expect("a repeated id");
                return Err(format!(
                    "{name}: {}, column {ID_COLUMN:?}: id {:?} repeats that of row {}: \
                     expected a different id per row",
                    place(r, line_of(r)),
                    ids[r],
                    first + 1
                ));
            }
        }
        let factors: Vec<Factor> = self
            .kinds
            .iter()
            .filter_map(|(key, kind)| match kind {
                Kind::Level(names) => Some(Factor {
                    key: key.clone(),
                    labels: Some(names.iter().map(|n| n.to_string()).collect()),
                    log_spaced: false,
                }),
                Kind::Number => Some(Factor {
                    key: key.clone(),
                    labels: None,
                    log_spaced: false,
                }),
                _ => None,
            })
            .collect();
        let id_bytes = self.ids.as_ref().map_or(0.0, |ids| {
            ids.iter()
                .map(|id| id.len() as f64 + ID_OVERHEAD_BYTES)
                .sum()
        });
        let bytes =
            8.0 * (self.values.len() + self.seeds.as_ref().map_or(0, Vec::len)) as f64 + id_bytes;
        Ok(PointsTable {
            rows: PointRows::new(
                factors.iter().map(|f| f.key.clone()).collect(),
                self.rows as u64,
                self.values,
                self.seeds,
            ),
            factors,
            ids: self.ids,
            bytes,
        })
    }
}

fn parse_seed(cell: Cell<'_>) -> Result<u64, String> {
    let expected = "expected a whole number from 0 to 18446744073709551615";
    match cell {
        Cell::Missing => Err(format!("missing seed: {expected}")),
        Cell::Text(s) => s
            .trim()
            .parse::<u64>()
            .map_err(|_| format!("{s:?}: {expected}")),
        Cell::Int(i) => u64::try_from(i).map_err(|_| format!("{i}: {expected}")),
        // A float cannot hold every 64-bit seed: a seed read as one would not be the seed
        // written.
        Cell::Float(_) => Err(format!("a floating-point column: {expected}")),
    }
}

fn parse_level(cell: Cell<'_>, names: &[&str]) -> Result<f64, String> {
    let expected = format!("expected one of {}", names.join(", "));
    match cell {
        Cell::Missing => Err(format!("missing value: {expected}")),
        Cell::Text(s) => {
            let s = s.trim();
            names
                .iter()
                .position(|n| *n == s)
                .map(|i| i as f64)
                .ok_or_else(|| format!("{s:?}: {expected}"))
        }
        Cell::Float(_) | Cell::Int(_) => Err(format!("numbers: {expected} (a name per row)")),
    }
}

fn parse_number(cell: Cell<'_>) -> Result<f64, String> {
    let expected = "expected a finite number";
    let x = match cell {
        Cell::Missing => return Err(format!("missing value: {expected}")),
        Cell::Text(s) => s
            .trim()
            .parse::<f64>()
            .map_err(|_| format!("{s:?}: {expected}"))?,
        Cell::Float(x) => x,
        Cell::Int(i) => i as f64,
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{x}: {expected}"))
    }
}

/// Parses a table of points; `known` says which keys are numeric or categorical keys of the
/// study.
pub fn parse(input: &PointsInput, known: &dyn Fn(&str) -> bool) -> Result<PointsTable, String> {
    match input.format {
        PointsFormat::Csv => parse_csv(input, known),
        PointsFormat::Parquet => parse_parquet(input, known),
    }
}

fn empty(name: &str) -> String {
    format!(
        "{name}: empty: expected a header row naming the factors (such as \
         maneuver.radius,tank.fill), then a row per point"
    )
}

/// A CSV table, parsed row by row: no comment character (an id may start with `#`), a
/// field's surrounding spaces ignored except in an id, an empty field missing.
fn parse_csv(input: &PointsInput, known: &dyn Fn(&str) -> bool) -> Result<PointsTable, String> {
    let name = &input.name;
    let new_reader = || {
        csv::ReaderBuilder::new()
            .trim(csv::Trim::Headers)
            .from_reader(input.bytes.as_slice())
    };
    let mut reader = new_reader();
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| format!("{name}: {e}: expected a CSV header row naming the factors"))?
        .iter()
        .map(str::to_string)
        .collect();
    if header.iter().all(String::is_empty) {
        return Err(empty(name));
    }
    if let Some(i) = header.iter().position(String::is_empty) {
        return Err(format!(
            "{name}: column {} of the header has no name: expected a name per column",
            i + 1
        ));
    }
    let mut table = Builder::new(name, header, known)?;
    let lines = input.bytes.iter().filter(|&&b| b == b'\n').count() + 1;
    table.check_memory(lines, input.bytes.len())?;
    let mut record = csv::StringRecord::new();
    loop {
        let row = table.rows;
        let more = reader.read_record(&mut record).map_err(|e| {
            let line = e.position().map(|p| p.line());
            match e.kind() {
                csv::ErrorKind::UnequalLengths {
                    expected_len, len, ..
                } => format!(
                    "{name}: {}: {len} field(s): expected {expected_len}, one per column of the \
                     header",
                    place(row, line)
                ),
                _ => format!("{name}: {}: {e}", place(row, line)),
            }
        })?;
        if !more {
            break;
        }
        let line = record.position().map(|p| p.line());
        let cells = record.iter().map(|f| {
            if f.trim().is_empty() {
                Cell::Missing
            } else {
                Cell::Text(f)
            }
        });
        table.push_row(cells, line)?;
    }
    let line_of = |row: usize| {
        let mut reader = new_reader();
        let mut record = csv::StringRecord::new();
        for _ in 0..=row {
            if !reader.read_record(&mut record).ok()? {
                return None;
            }
        }
        record.position().map(|p| p.line())
    };
    table.finish(&line_of)
}

fn parse_parquet(input: &PointsInput, known: &dyn Fn(&str) -> bool) -> Result<PointsTable, String> {
    let name = &input.name;
    let columns = read_parquet(input)?;
    if columns.is_empty() {
        return Err(empty(name));
    }
    let header = columns.iter().map(|(k, _)| k.clone()).collect();
    let mut table = Builder::new(name, header, known)?;
    let rows = columns[0].1.len();
    table.check_memory(rows, 0)?;
    for r in 0..rows {
        table.push_row(columns.iter().map(|(_, v)| v.cell(r)), None)?;
    }
    table.finish(&|_| None)
}

/// A Parquet table's columns: strings and booleans as text, floats and integers as numbers.
fn read_parquet(input: &PointsInput) -> Result<Vec<(String, Values)>, String> {
    let name = &input.name;
    let unreadable = |e: String| format!("{name}: not a readable Parquet table of points: {e}");
    let mut reader = ParquetReader::new(std::io::Cursor::new(input.bytes.as_slice()));
    // A few bytes of Parquet can hold many rows of one value: the count is checked before
    // the columns are read.
    let rows = reader.num_rows().map_err(|e| unreadable(e.to_string()))?;
    if rows > MAX_POINTS_ROWS {
        return Err(format!(
            "{name}: {rows} rows: expected a table of points of at most {MAX_POINTS_ROWS} rows"
        ));
    }
    // Its columns are read whole, then as values, then into the table: about 32 bytes a
    // value at once, checked before any is read.
    let width = reader.schema().map_or(1, |s| s.len());
    crate::budget::check_available(
        "memory",
        32.0 * rows as f64 * width as f64,
        crate::budget::available_memory(),
        "expected a smaller table of points (split it into several studies)",
    )
    .map_err(|e| format!("{name}: {rows} rows of {width} column(s): {e}"))?;
    let df = reader.finish().map_err(|e| unreadable(e.to_string()))?;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn csv(text: &str) -> PointsInput {
        PointsInput {
            name: "X.csv".into(),
            bytes: text.as_bytes().to_vec(),
            format: PointsFormat::Csv,
        }
    }

    fn known(key: &str) -> bool {
        key.starts_with("tank.") || key.starts_with("maneuver.")
    }

    #[test]
    fn a_table_holds_eight_bytes_a_value_and_its_ids() {
        let mut text = "tank.fill,maneuver.radius\n".to_string();
        for i in 0..1000 {
            text.push_str(&format!("0.{},{}\n", i % 9 + 1, 40 + i));
        }
        let table = parse(&csv(&text), &known).unwrap();
        assert_eq!(table.rows.len(), 1000);
        assert_eq!(table.bytes, 8.0 * 2000.0);
        assert_eq!(table.rows.row(999), &[0.1, 1039.0]);
        let with_ids = parse(&csv("id,tank.fill\nabc,0.5\nd,0.6\n"), &known).unwrap();
        assert_eq!(with_ids.bytes, 8.0 * 2.0 + 4.0 + 2.0 * ID_OVERHEAD_BYTES);
    }

    #[test]
    fn a_table_too_large_for_the_memory_is_refused_before_its_rows_are_parsed() {
        let table = Builder::new("X.csv", vec!["id".into(), "tank.fill".into()], &known).unwrap();
        let e = table.check_memory(usize::MAX >> 8, 1 << 28).unwrap_err();
        assert!(e.contains("X.csv") && e.contains("memory"), "{e}");
        table.check_memory(1000, 10_000).unwrap();
    }

    #[test]
    fn repeated_ids_name_the_first_row_that_repeats_one() {
        let e = parse(
            &csv("id,tank.fill\nb,0.1\na,0.2\nc,0.3\na,0.4\nb,0.5\n"),
            &known,
        )
        .unwrap_err();
        assert!(
            e.contains("row 4 (line 5)") && e.contains("\"a\" repeats that of row 2"),
            "{e}"
        );
    }
}
