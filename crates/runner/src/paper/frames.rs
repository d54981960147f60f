//! Reading the studies' runs and summaries: rows selected by factor levels, columns as
//! plain vectors.

use anyhow::{Result, bail};
use polars::prelude::*;

// Data access
// ---------------------------------------------------------------------------------------

/// A factor level to select rows by.
#[derive(Clone, Copy)]
pub(super) enum Lv<'a> {
    N(f64),
    S(&'a str),
}

/// The rows of `df` whose factor columns take the given levels (numbers to 1e-9).
pub(super) fn select(df: &DataFrame, by: &[(&str, Lv<'_>)]) -> Result<DataFrame> {
    let mut e: Option<Expr> = None;
    for (k, v) in by {
        let c = match *v {
            Lv::N(x) => {
                let eps = 1e-9 * x.abs().max(1.0);
                col(*k).gt(lit(x - eps)).and(col(*k).lt(lit(x + eps)))
            }
            Lv::S(s) => col(*k).eq(lit(s)),
        };
        e = Some(match e {
            Some(p) => p.and(c),
            None => c,
        });
    }
    let lf = df.clone().lazy();
    let lf = match e {
        Some(e) => lf.filter(e),
        None => lf,
    };
    Ok(lf.collect()?)
}

pub(super) fn f64s(df: &DataFrame, name: &str) -> Result<Vec<f64>> {
    let c = df
        .column(name)
        .map_err(|e| anyhow::anyhow!("no column {name:?}: {e}"))?
        .cast(&DataType::Float64)?;
    Ok(c.f64()?.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

pub(super) fn strs(df: &DataFrame, name: &str) -> Result<Vec<String>> {
    let c = df
        .column(name)
        .map_err(|e| anyhow::anyhow!("no column {name:?}: {e}"))?;
    Ok(c.str()?
        .iter()
        .map(|v| v.unwrap_or("").to_owned())
        .collect())
}

/// The single value of `name` in the one summary row selected by `by`.
pub(super) fn one(df: &DataFrame, by: &[(&str, Lv<'_>)], name: &str) -> Result<f64> {
    let rows = select(df, by)?;
    let v = f64s(&rows, name)?;
    match v.first() {
        Some(x) => Ok(*x),
        None => bail!("no row for the selection in column {name}"),
    }
}

/// The first run index of the rows selected by `by`.
pub(super) fn run_of(df: &DataFrame, by: &[(&str, Lv<'_>)]) -> Result<u64> {
    let rows = select(df, by)?;
    let v = f64s(&rows, "run")?;
    match v.first() {
        Some(x) => Ok(*x as u64),
        None => bail!("no run for the selection"),
    }
}

// ---------------------------------------------------------------------------------------
