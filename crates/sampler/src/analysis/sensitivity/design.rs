//! The Saltelli design: its blocks and the place of each run in them, the layout the
//! estimators read, and the design's points (see the module docs of [`super`]).

use std::fmt;
use std::str::FromStr;

use crate::error::SamplerError;
use crate::factors::{Dist, Distribution, check_keys, sobol_scrambled_u32};
use crate::seed::{hash2, run_seed};

use super::error::AnalysisError;

const SALT_SALTELLI: u64 = 0x7361_6C74_656C_6C69; // "saltelli"

/// Most base points of a Saltelli design (the Sobol' generator's limit).
pub const SALTELLI_MAX_SAMPLES: u64 = 1 << 16;

/// Most factors of a Saltelli design (`2D` coordinates of a 256-dimensional generator).
pub const SALTELLI_MAX_FACTORS: usize = 128;

/// A run's role within its base point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Block {
    /// The `A` matrix row.
    A,
    /// `A` with factor `i`'s coordinate from `B`.
    AB(usize),
    /// `B` with factor `i`'s coordinate from `A` (second order only).
    BA(usize),
    /// The `B` matrix row.
    B,
}

impl fmt::Display for Block {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Block::A => f.write_str("A"),
            Block::B => f.write_str("B"),
            Block::AB(i) => write!(f, "AB_{i}"),
            Block::BA(i) => write!(f, "BA_{i}"),
        }
    }
}

impl FromStr for Block {
    type Err = AnalysisError;
    /// Parses `"A"`, `"B"`, `"AB_<i>"` or `"BA_<i>"` (`i` a 0-based decimal factor index).
    fn from_str(s: &str) -> Result<Block, AnalysisError> {
        let index = |rest: &str| -> Option<usize> {
            if !rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit()) {
                rest.parse().ok()
            } else {
                None
            }
        };
        let parsed = match s {
            "A" => Some(Block::A),
            "B" => Some(Block::B),
            _ => {
                if let Some(rest) = s.strip_prefix("AB_") {
                    index(rest).map(Block::AB)
                } else if let Some(rest) = s.strip_prefix("BA_") {
                    index(rest).map(Block::BA)
                } else {
                    None
                }
            }
        };
        parsed.ok_or_else(|| AnalysisError::InvalidOption {
            key: "block".into(),
            value: format!("{s:?}"),
            expected: "\"A\", \"B\", \"AB_<i>\" or \"BA_<i>\" with i a factor index".into(),
        })
    }
}

/// A run's place in a Saltelli design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SaltelliPlace {
    /// Scramble (replicate design), `0..R`.
    pub scramble: u64,
    /// Base point, `0..N`.
    pub sample: u64,
    /// Role within the base point.
    pub block: Block,
}

impl fmt::Display for SaltelliPlace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "scramble {}, sample {}, block {}",
            self.scramble, self.sample, self.block
        )
    }
}

/// The shape of a Saltelli design: enough to place runs and to run the estimators, without
/// the factors' distributions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SaltelliLayout {
    pub(super) factors: usize,
    pub(super) samples: u64,
    pub(super) second_order: bool,
    pub(super) scrambles: u64,
}

impl SaltelliLayout {
    /// A layout of `factors >= 1` factors, `samples >= 1` base points and `scrambles >= 1`
    /// replicates. The design itself ([`SaltelliDesign::new`]) further requires a power of
    /// two; the estimators do not.
    pub fn new(
        factors: usize,
        samples: u64,
        second_order: bool,
        scrambles: u64,
    ) -> Result<SaltelliLayout, SamplerError> {
        if factors < 1 {
            return Err(SamplerError::invalid(
                "design.factors",
                "0 factors",
                "at least one factor",
            ));
        }
        if samples < 1 {
            return Err(SamplerError::invalid(
                "design.samples",
                samples,
                "at least 1 base point",
            ));
        }
        if scrambles < 1 {
            return Err(SamplerError::invalid(
                "design.scrambles",
                scrambles,
                "at least 1 scramble",
            ));
        }
        let layout = SaltelliLayout {
            factors,
            samples,
            second_order,
            scrambles,
        };
        (layout.runs_per_sample())
            .checked_mul(samples)
            .and_then(|n| n.checked_mul(scrambles))
            .filter(|&n| n <= usize::MAX as u64)
            .ok_or_else(|| {
                SamplerError::invalid(
                    "design.samples",
                    samples,
                    "a design with fewer runs than this machine can index",
                )
            })?;
        Ok(layout)
    }

    /// Number of factors `D`.
    pub fn factors(&self) -> usize {
        self.factors
    }

    /// Base points per scramble `N`.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Whether the `BA_i` blocks (and second-order indices) are part of the design.
    pub fn second_order(&self) -> bool {
        self.second_order
    }

    /// Number of scrambles `R`.
    pub fn scrambles(&self) -> u64 {
        self.scrambles
    }

    /// Runs per base point: `D + 2`, or `2 D + 2` with second order.
    pub fn runs_per_sample(&self) -> u64 {
        let d = self.factors as u64;
        if self.second_order { 2 * d + 2 } else { d + 2 }
    }

    /// Number of runs: `R N (D + 2)` or `R N (2 D + 2)`.
    pub fn n_runs(&self) -> u64 {
        self.scrambles * self.samples * self.runs_per_sample()
    }

    /// Position of a block within its base point, `None` if the block is not in the design.
    pub fn block_offset(&self, block: Block) -> Option<u64> {
        let d = self.factors;
        match block {
            Block::A => Some(0),
            Block::AB(i) if i < d => Some(1 + i as u64),
            Block::BA(i) if i < d && self.second_order => Some((1 + d + i) as u64),
            Block::B => Some(self.runs_per_sample() - 1),
            _ => None,
        }
    }

    /// The place of run `run` (O(1)).
    ///
    /// # Panics
    /// If `run >= n_runs()`.
    pub fn place(&self, run: u64) -> SaltelliPlace {
        assert!(
            run < self.n_runs(),
            "run {run} out of range (the design has {} runs)",
            self.n_runs()
        );
        let k = self.runs_per_sample();
        let base = run / k;
        let offset = run % k;
        let d = self.factors as u64;
        let block = if offset == 0 {
            Block::A
        } else if offset == k - 1 {
            Block::B
        } else if offset <= d {
            Block::AB((offset - 1) as usize)
        } else {
            Block::BA((offset - 1 - d) as usize)
        };
        SaltelliPlace {
            scramble: base / self.samples,
            sample: base % self.samples,
            block,
        }
    }

    /// The run index of a place, `None` if the place is not in the design (O(1)).
    pub fn run_index(&self, place: &SaltelliPlace) -> Option<u64> {
        if place.scramble >= self.scrambles || place.sample >= self.samples {
            return None;
        }
        let offset = self.block_offset(place.block)?;
        Some((place.scramble * self.samples + place.sample) * self.runs_per_sample() + offset)
    }
}

/// A Saltelli design as a study describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliSpec {
    /// Factor keys and distributions, in the order of the study file.
    pub factors: Vec<(String, Distribution)>,
    /// Base points `N` per scramble (a power of two, at most 65536).
    pub samples: u64,
    /// Whether to add the `BA_i` blocks for second-order indices. Default `false`.
    pub second_order: bool,
    /// Number of independent scrambles `R`. Default 1.
    pub scrambles: u64,
}

impl SaltelliSpec {
    /// A design of `samples` base points over `factors`, with `second_order = false` and
    /// `scrambles = 1`.
    pub fn new(factors: Vec<(String, Distribution)>, samples: u64) -> SaltelliSpec {
        SaltelliSpec {
            factors,
            samples,
            second_order: false,
            scrambles: 1,
        }
    }
}

/// One run of a Saltelli design.
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliPoint {
    /// Run index.
    pub run: u64,
    /// Its place in the design.
    pub place: SaltelliPlace,
    /// Factor values, in the order of [`SaltelliDesign::factor_names`].
    pub factors: Vec<f64>,
    /// The run's seed, `run_seed(study seed, run)`, for whatever else of the run is random.
    pub seed: u64,
}

/// A validated Saltelli design, expanded per run index (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliDesign {
    names: Vec<String>,
    dists: Vec<Dist>,
    layout: SaltelliLayout,
    study_seed: u64,
}

impl SaltelliDesign {
    /// Validates a design. `known_keys` says which dotted keys are numeric parameters of the
    /// study. `samples` must be a power of two of at most [`SALTELLI_MAX_SAMPLES`], there must
    /// be 1 to [`SALTELLI_MAX_FACTORS`] factors and `scrambles >= 1`.
    pub fn new(
        spec: &SaltelliSpec,
        study_seed: u64,
        known_keys: &dyn Fn(&str) -> bool,
    ) -> Result<SaltelliDesign, SamplerError> {
        let names = check_keys(
            "design.factors",
            spec.factors.iter().map(|(k, v)| (k, v)),
            known_keys,
        )?;
        if spec.factors.is_empty() {
            return Err(SamplerError::missing(
                "design.factors",
                "at least one factor with a distribution for method = \"saltelli\"",
            ));
        }
        if spec.factors.len() > SALTELLI_MAX_FACTORS {
            return Err(SamplerError::invalid(
                "design.factors",
                format!("{} factors", spec.factors.len()),
                "at most 128 factors for method = \"saltelli\"",
            ));
        }
        let n = spec.samples;
        if !n.is_power_of_two() {
            let below = if n > 1 {
                1u64 << (63 - n.leading_zeros())
            } else {
                1
            };
            return Err(SamplerError::invalid(
                "design.samples",
                n,
                format!(
                    "a power of two for method = \"saltelli\" (Sobol' points are balanced only \
                     in blocks of 2^m), e.g. {below} or {}",
                    below.saturating_mul(2)
                ),
            ));
        }
        if n > SALTELLI_MAX_SAMPLES {
            return Err(SamplerError::invalid(
                "design.samples",
                n,
                "at most 65536 base points for method = \"saltelli\" (the Sobol' generator's \
                 limit); use more scrambles for more runs",
            ));
        }
        let dists = spec
            .factors
            .iter()
            .map(|(k, d)| Dist::new(d, &format!("design.factors.\"{k}\"")))
            .collect::<Result<Vec<_>, _>>()?;
        let layout = SaltelliLayout::new(spec.factors.len(), n, spec.second_order, spec.scrambles)?;
        Ok(SaltelliDesign {
            names,
            dists,
            layout,
            study_seed,
        })
    }

    /// Factor keys, in the order of [`SaltelliPoint::factors`] and of the block indices.
    pub fn factor_names(&self) -> &[String] {
        &self.names
    }

    /// The design's shape, for placing runs and for [`sobol_analyze`].
    pub fn layout(&self) -> SaltelliLayout {
        self.layout
    }

    /// Number of runs (see [`SaltelliLayout::n_runs`]).
    pub fn n_runs(&self) -> u64 {
        self.layout.n_runs()
    }

    /// The place of run `run` (see [`SaltelliLayout::place`]).
    pub fn place(&self, run: u64) -> SaltelliPlace {
        self.layout.place(run)
    }

    /// The uniform coordinates in (0, 1) of run `run`, before the inverse CDFs (O(D)).
    ///
    /// # Panics
    /// If `run >= n_runs()`.
    pub fn uniforms(&self, run: u64) -> Vec<f64> {
        let place = self.layout.place(run);
        let d = self.layout.factors;
        (0..d)
            .map(|j| {
                let from_b = match place.block {
                    Block::A => false,
                    Block::B => true,
                    Block::AB(i) => i == j,
                    Block::BA(i) => i != j,
                };
                let coordinate = if from_b { d + j } else { j };
                self.uniform(place.scramble, place.sample, coordinate as u32)
            })
            .collect()
    }

    fn uniform(&self, scramble: u64, sample: u64, coordinate: u32) -> f64 {
        let key = hash2(
            hash2(hash2(self.study_seed, SALT_SALTELLI), scramble),
            coordinate as u64,
        ) as u32;
        let x = sobol_scrambled_u32(sample as u32, coordinate, key);
        (x as f64 + 0.5) * (1.0 / 4_294_967_296.0)
    }

    /// The run at index `run` (pure; computed without any other run).
    ///
    /// # Panics
    /// If `run >= n_runs()`.
    pub fn point(&self, run: u64) -> SaltelliPoint {
        let factors = self
            .uniforms(run)
            .into_iter()
            .zip(&self.dists)
            .map(|(u, d)| d.quantile(u))
            .collect();
        SaltelliPoint {
            run,
            place: self.layout.place(run),
            factors,
            seed: run_seed(self.study_seed, run),
        }
    }
}
