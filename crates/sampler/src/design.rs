//! Factor designs: which parameter values each run of a study uses.
//!
//! A design is expanded lazily: [`Design::point`] maps a run index to its cell, replicate,
//! factor values and seed in O(factors) time without generating any other run, which is what
//! makes sharding and resuming exact.
//!
//! # Order
//!
//! `run = cell * replicates + replicate`, so a cell's replicates are contiguous.
//!
//! * **Grid** (full factorial): cells in row-major order over the factors in the order given,
//!   the **last factor varying fastest**: with factors `a = [1, 2]`, `b = [10, 20, 30]` the
//!   cells are `(1,10) (1,20) (1,30) (2,10) (2,20) (2,30)`.
//! * **Random**: each of the `samples` points is a cell (`cell` = point index).
//! * **Points**: each row of a table of points given by the user is a cell, in the table's
//!   order ([`PointRows`]); a row may carry its run's seed.
//! * **Saltelli** and **Morris** (sensitivity designs, see [`crate::analysis`]): each run is
//!   a cell of its own, with one replicate (`cell = run`), in the run order of
//!   [`SaltelliDesign`] and [`MorrisDesign`]; [`RunPoint::place`] gives a run's place in the
//!   design (`scramble`, `sample`, `block`, or `trajectory`, `step`).
//!
//! # Grid values
//!
//! `[a, b, ...]` explicit; `{ linspace = [a, b, n] }` n evenly spaced values from `a` to `b`
//! inclusive (`n = 1` gives `a`); `{ logspace = [a, b, n] }` n values from `a` to `b`
//! inclusive evenly spaced in `ln` (like numpy's `geomspace`, **not** numpy's `logspace`,
//! whose bounds are exponents); `a, b > 0`. The end points are exact.
//!
//! # Random designs
//!
//! Each point has a uniform coordinate `u_j in (0, 1)` per factor, mapped through the inverse
//! CDF of its distribution (normal via Wichura's AS 241; truncation maps `u` onto
//! `[Phi(lo), Phi(hi)]`):
//!
//! * **`mc`**: independent draws from the point's own ChaCha8 stream
//!   (`rng_from_seed(hash(study seed, "mc", cell))`) through `rand_distr` (`Uniform`, `Normal`,
//!   `LogNormal`; a truncated normal by the inverse CDF of a uniform draw).
//! * **`lhs`**: Latin hypercube. Factor `j`'s stratum of point `k` is `pi_j(k)` for a keyed
//!   random permutation `pi_j` of `0..n` (a 6-round Feistel network on the next even power of
//!   two with cycle walking, keyed by the study seed and `j`), and
//!   `u = (pi_j(k) + jitter) / n` with a hashed jitter in (0, 1). `pi_j` is a bijection, so
//!   every stratum of every factor holds exactly one point; it is evaluated per index, so
//!   nothing of size `n` is stored.
//! * **`sobol`**: Sobol' points (Joe-Kuo direction numbers, natural index order, at most
//!   2^16 points and 256 factors) from the `sobol_burley` crate — a small, dependency-free,
//!   `no_std` crate already used for this in the graphics community, preferred over a
//!   hand-written generator — with an Owen scramble per factor keyed by the study seed
//!   (Burley's hash-based nested uniform scramble, which keeps the net structure: the first
//!   `2^m` points put exactly one point in each of the `2^m` equal intervals of every factor).
//!   Only the crate's building blocks (`sobol_rev`, `owen_scramble_rev`) are used, not its
//!   `sample()`, so that the index is not shuffled and the full 32 bits reach an `f64`.

use serde::Deserialize;

use crate::analysis::morris::{MorrisDesign, MorrisPlace, MorrisSpec};
use crate::analysis::sensitivity::{SaltelliDesign, SaltelliPlace, SaltelliSpec};
use crate::error::SamplerError;
use crate::factors::{Dist, check_keys, sobol_scrambled_u32};
pub use crate::factors::{Distribution, FactorDistribution};
use crate::seed::{hash2, open01, rng_from_seed, run_seed};

/// A dotted study key such as `tank.fill` or `maneuver.radius`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize)]
#[serde(transparent)]
pub struct FactorKey(pub String);

/// The values of a grid factor: `[..]`, `{ linspace = [a, b, n] }` or `{ logspace = [a, b, n] }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "RawGrid")]
pub enum GridValues {
    /// Explicit values.
    List(Vec<f64>),
    /// `n` evenly spaced values from `start` to `stop` inclusive.
    Linspace {
        /// First value.
        start: f64,
        /// Last value.
        stop: f64,
        /// Number of values (>= 1).
        n: i64,
    },
    /// `n` values from `start` to `stop` inclusive, evenly spaced in log.
    Logspace {
        /// First value (> 0).
        start: f64,
        /// Last value (> 0).
        stop: f64,
        /// Number of values (>= 1).
        n: i64,
    },
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RawGrid {
    List(Vec<f64>),
    Table(RawGridTable),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGridTable {
    linspace: Option<(f64, f64, f64)>,
    logspace: Option<(f64, f64, f64)>,
}

fn count(word: &str, (a, b, n): (f64, f64, f64)) -> Result<i64, String> {
    if n.fract() == 0.0 && n.abs() < 9e15 {
        Ok(n as i64)
    } else {
        Err(format!(
            "{{ {word} = [{a}, {b}, {n}] }}: expected a whole number of values n"
        ))
    }
}

impl TryFrom<RawGrid> for GridValues {
    type Error = String;
    fn try_from(raw: RawGrid) -> Result<Self, String> {
        match raw {
            RawGrid::List(v) => Ok(GridValues::List(v)),
            RawGrid::Table(RawGridTable {
                linspace: Some(t),
                logspace: None,
            }) => Ok(GridValues::Linspace {
                start: t.0,
                stop: t.1,
                n: count("linspace", t)?,
            }),
            RawGrid::Table(RawGridTable {
                linspace: None,
                logspace: Some(t),
            }) => Ok(GridValues::Logspace {
                start: t.0,
                stop: t.1,
                n: count("logspace", t)?,
            }),
            RawGrid::Table(_) => {
                Err("expected a list, { linspace = [a, b, n] } or { logspace = [a, b, n] }".into())
            }
        }
    }
}

impl std::fmt::Display for GridValues {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GridValues::List(v) => {
                let s: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                write!(f, "[{}]", s.join(", "))
            }
            GridValues::Linspace { start, stop, n } => {
                write!(f, "{{ linspace = [{start}, {stop}, {n}] }}")
            }
            GridValues::Logspace { start, stop, n } => {
                write!(f, "{{ logspace = [{start}, {stop}, {n}] }}")
            }
        }
    }
}

impl GridValues {
    fn expand(&self, key: &str) -> Result<Vec<f64>, SamplerError> {
        let bad = |what: &str| SamplerError::invalid(key, self, what);
        let finite = |x: f64| x.is_finite();
        match self {
            GridValues::List(v) => {
                if v.is_empty() {
                    return Err(bad("a non-empty list of values"));
                }
                if !v.iter().all(|&x| finite(x)) {
                    return Err(bad("finite values"));
                }
                Ok(v.clone())
            }
            GridValues::Linspace { start, stop, n } | GridValues::Logspace { start, stop, n } => {
                let log = matches!(self, GridValues::Logspace { .. });
                if *n < 1 {
                    return Err(bad("n >= 1 values"));
                }
                if !finite(*start) || !finite(*stop) {
                    return Err(bad("finite bounds"));
                }
                if log && !(*start > 0.0 && *stop > 0.0) {
                    return Err(bad("positive bounds for a logspace"));
                }
                if *n > 1 << 24 {
                    return Err(bad("at most 2^24 values"));
                }
                let n = *n as usize;
                let (a, b) = if log {
                    (start.ln(), stop.ln())
                } else {
                    (*start, *stop)
                };
                Ok((0..n)
                    .map(|i| {
                        if i == 0 {
                            *start
                        } else if i == n - 1 {
                            *stop
                        } else {
                            let x = a + (b - a) * (i as f64 / (n - 1) as f64);
                            if log { x.exp() } else { x }
                        }
                    })
                    .collect())
            }
        }
    }
}

/// How a random design places its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Plain Monte Carlo.
    #[serde(alias = "monte-carlo")]
    Mc,
    /// Latin hypercube.
    #[serde(alias = "latin-hypercube")]
    Lhs,
    /// Scrambled Sobol' points.
    Sobol,
}

/// A design as described by a study (factor keys in the order given).
#[derive(Debug, Clone, PartialEq)]
pub enum DesignSpec {
    /// No factors: one cell.
    Single,
    /// Full factorial grid.
    Grid(Vec<(String, GridValues)>),
    /// Random points.
    Random {
        /// Placement method.
        method: Method,
        /// Number of points (cells).
        samples: u64,
        /// Factor distributions.
        factors: Vec<(String, Distribution)>,
    },
    /// A Saltelli design for Sobol' indices (each run a cell).
    Saltelli(SaltelliSpec),
    /// A Morris trajectory design for elementary effects (each run a cell).
    Morris(MorrisSpec),
    /// Points given one by one (a table of rows; each row a cell).
    Points(PointRows),
}

/// The rows of a points design: one value per factor and row, and optionally each row's
/// seed (its runs' seed instead of `run_seed(study seed, run)`).
///
/// Its `Debug` form (which enters a study's fingerprint) is a hash of every value and seed
/// rather than the values themselves, which for a million rows would be tens of megabytes.
#[derive(Clone, PartialEq)]
pub struct PointRows {
    factors: Vec<String>,
    /// Row-major, `factors.len()` values a row; shared, so that a design holding the table
    /// does not copy it (a table may be ten million rows).
    values: std::sync::Arc<[f64]>,
    rows: u64,
    seeds: Option<std::sync::Arc<[u64]>>,
}

impl PointRows {
    /// Rows of `factors.len()` values each (row-major in `values`), with their seeds if
    /// given (one per row).
    ///
    /// # Panics
    /// If `values` or `seeds` do not hold whole rows.
    pub fn new(factors: Vec<String>, rows: u64, values: Vec<f64>, seeds: Option<Vec<u64>>) -> Self {
        assert_eq!(
            values.len() as u64,
            rows * factors.len() as u64,
            "whole rows"
        );
        if let Some(s) = &seeds {
            assert_eq!(s.len() as u64, rows, "a seed per row");
        }
        Self {
            factors,
            values: values.into(),
            rows,
            seeds: seeds.map(Into::into),
        }
    }

    /// Number of rows.
    pub fn len(&self) -> u64 {
        self.rows
    }

    /// Whether there is no row.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// The factor keys, in column order.
    pub fn factors(&self) -> &[String] {
        &self.factors
    }

    /// The values of row `row`.
    pub fn row(&self, row: u64) -> &[f64] {
        let d = self.factors.len();
        &self.values[row as usize * d..(row as usize + 1) * d]
    }

    /// Every value of factor `j`, row by row.
    pub fn column(&self, j: usize) -> impl Iterator<Item = f64> + '_ {
        let d = self.factors.len();
        self.values.iter().skip(j).step_by(d.max(1)).copied()
    }

    /// The smallest and largest value of factor `j`.
    pub fn column_range(&self, j: usize) -> (f64, f64) {
        self.column(j)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// The seed row `row` gives, if the rows carry seeds.
    pub fn seed(&self, row: u64) -> Option<u64> {
        self.seeds.as_ref().map(|s| s[row as usize])
    }

    /// Whether the rows carry their seeds.
    pub fn has_seeds(&self) -> bool {
        self.seeds.is_some()
    }
}

impl std::fmt::Debug for PointRows {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut h = hash2(0x706F_696E_7473_5F5F, self.rows); // "points__"
        for v in self.values.iter() {
            h = hash2(h, v.to_bits());
        }
        for s in self.seeds.iter().flat_map(|s| s.iter()) {
            h = hash2(h, *s);
        }
        f.debug_struct("PointRows")
            .field("factors", &self.factors)
            .field("rows", &self.rows)
            .field("seeds", &self.seeds.is_some())
            .field("hash", &format_args!("{h:016x}"))
            .finish()
    }
}

/// A run's place in a sensitivity design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DesignPlace {
    /// Scramble, base point and block of a Saltelli design.
    Saltelli(SaltelliPlace),
    /// Trajectory and step of a Morris design.
    Morris(MorrisPlace),
}

/// One run of an expanded design.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPoint {
    /// Run index.
    pub run: u64,
    /// Cell (grid cell or random point).
    pub cell: u64,
    /// Replicate within the cell.
    pub replicate: u64,
    /// Factor values, in the order of [`Design::factor_names`].
    pub factors: Vec<f64>,
    /// The run's seed, `run_seed(study seed, run)` (or its row's, see [`PointRows`]).
    pub seed: u64,
    /// Its place in a sensitivity design (`None` for grids and random designs).
    pub place: Option<DesignPlace>,
}

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    Single,
    Grid(Vec<Vec<f64>>),
    Random { method: Method, dists: Vec<Dist> },
    Saltelli(SaltelliDesign),
    Morris(MorrisDesign),
    Points(PointRows),
}

/// A validated design, expanded lazily (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    kind: Kind,
    names: Vec<String>,
    n_cells: u64,
    replicates: u64,
    study_seed: u64,
}

const SALT_MC: u64 = 0x6D63_5F70_6F69_6E74; // "mc_point"
const SALT_LHS: u64 = 0x6C68_735F_7065_726D; // "lhs_perm"
const SALT_JITTER: u64 = 0x6A69_7474_6572_5F5F; // "jitter__"
const SALT_SOBOL: u64 = 0x736F_626F_6C5F_7363; // "sobol_sc"

/// Most points of a Sobol' design (the generator's limit).
pub const SOBOL_MAX_POINTS: u64 = 1 << 16;

impl Design {
    /// Validates a design. `known_keys` says which dotted keys are numeric parameters of the
    /// study; `replicates >= 1` runs per cell.
    pub fn new(
        spec: &DesignSpec,
        replicates: u64,
        study_seed: u64,
        known_keys: &dyn Fn(&str) -> bool,
    ) -> Result<Design, SamplerError> {
        if replicates < 1 {
            return Err(SamplerError::invalid(
                "design.replicates",
                replicates,
                "at least 1 run per cell",
            ));
        }
        let one_replicate = |method: &str| {
            if replicates == 1 {
                Ok(())
            } else {
                Err(SamplerError::invalid(
                    "design.replicates",
                    replicates,
                    format!("1 for method = \"{method}\" (each run is a point of the design)"),
                ))
            }
        };
        let (kind, names, n_cells) = match spec {
            DesignSpec::Single => (Kind::Single, Vec::new(), 1u64),
            DesignSpec::Saltelli(s) => {
                one_replicate("saltelli")?;
                let d = SaltelliDesign::new(s, study_seed, known_keys)?;
                let names = d.factor_names().to_vec();
                let n = d.n_runs();
                (Kind::Saltelli(d), names, n)
            }
            DesignSpec::Morris(m) => {
                one_replicate("morris")?;
                let d = MorrisDesign::new(m, study_seed, known_keys)?;
                let names = d.factor_names().to_vec();
                let n = d.n_runs();
                (Kind::Morris(d), names, n)
            }
            DesignSpec::Points(rows) => {
                if rows.is_empty() {
                    return Err(SamplerError::invalid(
                        "design.file",
                        "0 rows",
                        "at least 1 point",
                    ));
                }
                if rows.has_seeds() {
                    one_replicate("points")?;
                }
                let mut seen = std::collections::BTreeSet::new();
                for k in rows.factors() {
                    if !known_keys(k) {
                        return Err(SamplerError::invalid(
                            "design.file",
                            format!("column {k:?}"),
                            "a column per study key (such as tank.fill), id or seed",
                        ));
                    }
                    if !seen.insert(k) {
                        return Err(SamplerError::invalid(
                            "design.file",
                            format!("column {k:?}"),
                            "each key in one column",
                        ));
                    }
                }
                if let Some(v) = rows.values.iter().find(|v| !v.is_finite()) {
                    return Err(SamplerError::invalid("design.file", v, "finite values"));
                }
                let n = rows.len();
                (Kind::Points(rows.clone()), rows.factors().to_vec(), n)
            }
            DesignSpec::Grid(factors) => {
                let names = check_keys(
                    "design.grid",
                    factors.iter().map(|(k, v)| (k, v)),
                    known_keys,
                )?;
                let mut axes = Vec::with_capacity(factors.len());
                let mut cells: u64 = 1;
                for (k, v) in factors {
                    let vals = v.expand(&format!("design.grid.\"{k}\""))?;
                    cells = cells.checked_mul(vals.len() as u64).ok_or_else(|| {
                        SamplerError::invalid(
                            format!("design.grid.\"{k}\""),
                            v,
                            "a grid of fewer than 2^64 cells",
                        )
                    })?;
                    axes.push(vals);
                }
                (Kind::Grid(axes), names, cells)
            }
            DesignSpec::Random {
                method,
                samples,
                factors,
            } => {
                let names = check_keys(
                    "design.factors",
                    factors.iter().map(|(k, v)| (k, v)),
                    known_keys,
                )?;
                if *samples < 1 {
                    return Err(SamplerError::invalid(
                        "design.samples",
                        samples,
                        "at least 1 point",
                    ));
                }
                if *method == Method::Sobol {
                    if *samples > SOBOL_MAX_POINTS {
                        return Err(SamplerError::invalid(
                            "design.samples",
                            samples,
                            "at most 65536 points for method = \"sobol\" (use \"lhs\" or \"mc\")",
                        ));
                    }
                    if factors.len() > sobol_burley::NUM_DIMENSIONS as usize {
                        return Err(SamplerError::invalid(
                            "design.factors",
                            format!("{} factors", factors.len()),
                            "at most 256 factors for method = \"sobol\"",
                        ));
                    }
                }
                let dists = factors
                    .iter()
                    .map(|(k, d)| Dist::new(d, &format!("design.factors.\"{k}\"")))
                    .collect::<Result<Vec<_>, _>>()?;
                (
                    Kind::Random {
                        method: *method,
                        dists,
                    },
                    names,
                    *samples,
                )
            }
        };
        n_cells.checked_mul(replicates).ok_or_else(|| {
            SamplerError::invalid(
                "design.replicates",
                replicates,
                "fewer than 2^64 runs in all",
            )
        })?;
        Ok(Design {
            kind,
            names,
            n_cells,
            replicates,
            study_seed,
        })
    }

    /// Factor keys, in the order of [`RunPoint::factors`].
    pub fn factor_names(&self) -> &[String] {
        &self.names
    }

    /// The levels of each factor of a grid, in the order of [`Design::factor_names`]
    /// (`None` for a random design or a single cell).
    pub fn grid_levels(&self) -> Option<&[Vec<f64>]> {
        match &self.kind {
            Kind::Grid(levels) => Some(levels),
            _ => None,
        }
    }

    /// The Saltelli design, when this is one.
    pub fn saltelli(&self) -> Option<&SaltelliDesign> {
        match &self.kind {
            Kind::Saltelli(d) => Some(d),
            _ => None,
        }
    }

    /// The Morris design, when this is one.
    pub fn morris(&self) -> Option<&MorrisDesign> {
        match &self.kind {
            Kind::Morris(d) => Some(d),
            _ => None,
        }
    }

    /// The place of run `run` in a sensitivity design (`None` for grids and random designs).
    ///
    /// # Panics
    /// If `run >= n_runs()`.
    pub fn place(&self, run: u64) -> Option<DesignPlace> {
        match &self.kind {
            Kind::Saltelli(d) => Some(DesignPlace::Saltelli(d.place(run))),
            Kind::Morris(d) => Some(DesignPlace::Morris(d.place(run))),
            _ => None,
        }
    }

    /// Number of cells.
    pub fn n_cells(&self) -> u64 {
        self.n_cells
    }

    /// Runs per cell.
    pub fn replicates(&self) -> u64 {
        self.replicates
    }

    /// Number of runs, `n_cells * replicates`.
    pub fn n_runs(&self) -> u64 {
        self.n_cells * self.replicates
    }

    /// The factor values of a cell.
    pub fn cell_factors(&self, cell: u64) -> Vec<f64> {
        match &self.kind {
            Kind::Single => Vec::new(),
            Kind::Grid(axes) => {
                let mut out = vec![0.0; axes.len()];
                let mut rest = cell;
                // Last factor fastest: peel indices off from the back.
                for (j, axis) in axes.iter().enumerate().rev() {
                    let n = axis.len() as u64;
                    out[j] = axis[(rest % n) as usize];
                    rest /= n;
                }
                out
            }
            Kind::Random { method, dists } => match method {
                Method::Mc => {
                    let mut rng = rng_from_seed(hash2(hash2(self.study_seed, SALT_MC), cell));
                    dists.iter().map(|d| d.sample(&mut rng)).collect()
                }
                Method::Lhs => dists
                    .iter()
                    .enumerate()
                    .map(|(j, d)| d.quantile(self.lhs_uniform(cell, j as u64)))
                    .collect(),
                Method::Sobol => dists
                    .iter()
                    .enumerate()
                    .map(|(j, d)| d.quantile(self.sobol_uniform(cell, j as u32)))
                    .collect(),
            },
            Kind::Saltelli(d) => d.point(cell).factors,
            Kind::Morris(d) => d.point(cell).factors,
            Kind::Points(rows) => rows.row(cell).to_vec(),
        }
    }

    /// The rows of a points design, when this is one.
    pub fn points(&self) -> Option<&PointRows> {
        match &self.kind {
            Kind::Points(rows) => Some(rows),
            _ => None,
        }
    }

    /// The seed of run `run`: its row's for a points design that gives seeds,
    /// `run_seed(study seed, run)` otherwise.
    pub fn run_seed(&self, run: u64) -> u64 {
        match &self.kind {
            Kind::Points(rows) => rows
                .seed(run / self.replicates)
                .unwrap_or_else(|| run_seed(self.study_seed, run)),
            _ => run_seed(self.study_seed, run),
        }
    }

    fn lhs_uniform(&self, cell: u64, factor: u64) -> f64 {
        let key = hash2(hash2(self.study_seed, SALT_LHS), factor);
        let stratum = feistel_permute(cell, self.n_cells, key);
        let jitter = open01(hash2(hash2(key, SALT_JITTER), cell));
        (stratum as f64 + jitter) / self.n_cells as f64
    }

    /// The LHS stratum (`0..n_cells`) of factor `factor` for a cell.
    pub fn lhs_stratum(&self, cell: u64, factor: usize) -> u64 {
        let key = hash2(hash2(self.study_seed, SALT_LHS), factor as u64);
        feistel_permute(cell, self.n_cells, key)
    }

    fn sobol_uniform(&self, cell: u64, dim: u32) -> f64 {
        let scramble = hash2(hash2(self.study_seed, SALT_SOBOL), dim as u64) as u32;
        let x = sobol_scrambled_u32(cell as u32, dim, scramble);
        (x as f64 + 0.5) * (1.0 / 4_294_967_296.0)
    }

    /// The uniform coordinates in (0, 1) of a random or sensitivity design's cell (before the
    /// inverse CDFs); `None` for grids and Monte Carlo.
    pub fn cell_uniforms(&self, cell: u64) -> Option<Vec<f64>> {
        match &self.kind {
            Kind::Random {
                method: Method::Lhs,
                dists,
            } => Some(
                (0..dists.len())
                    .map(|j| self.lhs_uniform(cell, j as u64))
                    .collect(),
            ),
            Kind::Random {
                method: Method::Sobol,
                dists,
            } => Some(
                (0..dists.len())
                    .map(|j| self.sobol_uniform(cell, j as u32))
                    .collect(),
            ),
            Kind::Saltelli(d) => Some(d.uniforms(cell)),
            Kind::Morris(d) => Some(d.uniforms(cell)),
            _ => None,
        }
    }

    /// The run at index `run` (pure; computed without any other run).
    ///
    /// # Panics
    /// If `run >= n_runs()`.
    pub fn point(&self, run: u64) -> RunPoint {
        assert!(
            run < self.n_runs(),
            "run {run} out of range (the design has {} runs)",
            self.n_runs()
        );
        let cell = run / self.replicates;
        RunPoint {
            run,
            cell,
            replicate: run % self.replicates,
            factors: self.cell_factors(cell),
            seed: self.run_seed(run),
            place: self.place(run),
        }
    }
}

/// The unscrambled Sobol' coordinate of point `index` in dimension `dim`, as a fraction with
/// 32 bits (Joe-Kuo direction numbers, natural order). For tests and references.
pub fn sobol_unscrambled(index: u32, dim: u32) -> f64 {
    let x = sobol_burley::parts::sobol_rev(index.reverse_bits(), dim).reverse_bits();
    x as f64 / 4_294_967_296.0
}

/// A keyed pseudo-random permutation of `0..n`: 6 Feistel rounds on `2^(2h) >= n` values,
/// cycle-walking until the image falls inside `0..n` (expected fewer than 4 steps).
pub(crate) fn feistel_permute(x: u64, n: u64, key: u64) -> u64 {
    debug_assert!(x < n);
    if n <= 1 {
        return 0;
    }
    let bits = 64 - (n - 1).leading_zeros();
    let half = bits.div_ceil(2).max(1);
    let mask = (1u64 << half) - 1;
    let mut y = x;
    loop {
        let (mut l, mut r) = (y >> half, y & mask);
        for round in 0..6u64 {
            let f = hash2(key ^ round.wrapping_mul(0xA076_1D64_78BD_642F), r) & mask;
            (l, r) = (r, l ^ f);
        }
        y = (l << half) | r;
        if y < n {
            return y;
        }
    }
}
