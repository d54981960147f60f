//! Speed profiles: constant, random (a Gaussian process along the road) and recorded traces.
//!
//! # Random profiles
//!
//! `v(s) = v_mean (1 + COV z(s))`, where `z` is a stationary zero-mean unit-variance Gaussian
//! process along the road with the Matérn-3/2 correlation function
//!
//! ```text
//! rho(h) = (1 + h/l_c) exp(-h/l_c)          (l_c = correlation_length, default 50 m)
//! ```
//!
//! This is the second-order Gauss-Markov process `z'' + 2 z'/l_c + z/l_c^2 = white noise`: it is
//! once mean-square differentiable, so `a_pitch = -v dv/ds` is finite. It is sampled exactly
//! (no discretisation error) on a uniform grid of spacing `h <= l_c/10` through its 2-state
//! exact discretisation `x_{k+1} = Phi(h) x_k + L w_k`, `x = (z, l_c z')`, which yields `z` and
//! `z'` together in O(n). The grid values are then standardised to sample mean 0 and
//! (population, 1/N) standard deviation 1, `z'` divided by the same standard deviation, so
//! that on the grid the profile's mean is `v_mean` and its COV (population sd / mean) is
//! exactly the requested one (to rounding). Between nodes `v` is the cubic Hermite
//! interpolant with the exact node derivatives, so `v` is C1 and `a_pitch` is continuous.
//! A profile whose interpolant dips under `v_min = v_min_fraction * v_mean` anywhere is
//! redrawn from the same run stream, at most [`MAX_REDRAWS`] times.
//!
//! # Traces
//!
//! A CSV file with a header row and two columns, `x` (distance or time) then speed; the units
//! are read from the header (`distance_m`, `distance [km]`, `time_s`, `speed_kmh`,
//! `speed (m/s)`, ...) or given in the study (`x_units`, `speed_units`), which must agree with
//! the header when both are present. `x` must be strictly increasing and the speed
//! non-negative (positive for a distance trace, whose time is `integral ds / v`). The trace is
//! interpolated with the shape-preserving monotone cubic (PCHIP, Fritsch-Carlson), which keeps
//! `v` within the data between nodes and C1. A distance trace must cover the road
//! (`x_0 <= 0`, `x_last >= road length`); a time trace starts at its first time and must
//! reach the end of the road.

use std::path::{Path as FsPath, PathBuf};

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::error::SamplerError;

/// Most draws of a random profile before giving up on `v >= v_min`.
pub const MAX_REDRAWS: u32 = 1000;
/// Default minimum speed as a fraction of the mean.
pub const DEFAULT_V_MIN_FRACTION: f64 = 0.2;
/// Default correlation length, m.
pub const DEFAULT_CORRELATION_LENGTH: f64 = 50.0;
/// Grid nodes per correlation length of a random profile.
pub const NODES_PER_CORRELATION_LENGTH: f64 = 10.0;

/// `speed_profile = "constant" | "random" | { csv = "...", ... }` as written in a study.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum SpeedProfileSpec {
    /// `"constant"` or `"random"` (checked when built).
    Name(String),
    /// A recorded trace.
    Csv(CsvTraceSpec),
}

/// Which quantity a trace's first column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TraceAxis {
    /// Distance along the road.
    Distance,
    /// Time since the start of the trace.
    Time,
}

/// `{ csv = "trace.csv", x = "distance", x_units = "m", speed_units = "km/h" }`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CsvTraceSpec {
    /// File name, relative to the study's directory.
    pub csv: String,
    /// Distance or time; inferred from the header's unit when absent.
    pub x: Option<TraceAxis>,
    /// Unit of the first column: `m`, `km`, `s`, `min`, `h`.
    pub x_units: Option<String>,
    /// Unit of the speed column: `m/s` or `km/h`.
    pub speed_units: Option<String>,
}

/// Parameters of a random profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomProfile {
    /// Mean speed, m/s.
    pub mean: f64,
    /// Coefficient of variation (sd / mean) on the grid.
    pub cov: f64,
    /// Correlation length `l_c` of `rho(h) = (1 + h/l_c) exp(-h/l_c)`, m.
    pub correlation_length: f64,
    /// `v_min / v_mean`.
    pub v_min_fraction: f64,
}

/// A validated speed profile.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedProfile {
    /// Constant speed, m/s.
    Constant(f64),
    /// A random profile, redrawn for every run.
    Random(RandomProfile),
    /// Speed against distance (nodes in m, m/s).
    DistanceTrace(Hermite),
    /// Speed against time (nodes in s, m/s).
    TimeTrace(Hermite),
}

impl SpeedProfile {
    /// The speed used for `"auto"` transitions: the constant or mean speed, or a trace's
    /// mean node speed.
    pub fn reference_speed(&self) -> f64 {
        match self {
            SpeedProfile::Constant(v) => *v,
            SpeedProfile::Random(r) => r.mean,
            SpeedProfile::DistanceTrace(h) | SpeedProfile::TimeTrace(h) => {
                h.y.iter().sum::<f64>() / h.y.len() as f64
            }
        }
    }
}

/// A C1 cubic Hermite curve through nodes `(x[i], y[i])` with slopes `dy[i]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Hermite {
    /// Strictly increasing abscissae.
    pub x: Vec<f64>,
    /// Values.
    pub y: Vec<f64>,
    /// Slopes `dy/dx`.
    pub dy: Vec<f64>,
}

impl Hermite {
    /// Index of the interval containing `x` (clamped to the first / last interval).
    pub fn interval(&self, x: f64) -> usize {
        let n = self.x.len();
        self.x.partition_point(|&xi| xi <= x).clamp(1, n - 1) - 1
    }

    /// Value and slope at `x` on interval `i`.
    pub fn eval_on(&self, i: usize, x: f64) -> (f64, f64) {
        let (x0, x1) = (self.x[i], self.x[i + 1]);
        let h = x1 - x0;
        let t = (x - x0) / h;
        let (y0, y1, m0, m1) = (self.y[i], self.y[i + 1], self.dy[i], self.dy[i + 1]);
        let t2 = t * t;
        let t3 = t2 * t;
        let v = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
            + (t3 - 2.0 * t2 + t) * h * m0
            + (-2.0 * t3 + 3.0 * t2) * y1
            + (t3 - t2) * h * m1;
        let d = (6.0 * t2 - 6.0 * t) * (y0 - y1) / h
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (3.0 * t2 - 2.0 * t) * m1;
        (v, d)
    }

    /// Coefficients `[c0, c1, c2, c3]` of interval `i` as a cubic in `u = x - x[i]`:
    /// `y = c0 + c1 u + c2 u^2 + c3 u^3` (the same curve as [`Hermite::eval_on`]).
    pub fn monomial(&self, i: usize) -> [f64; 4] {
        let h = self.x[i + 1] - self.x[i];
        let (y0, y1, m0, m1) = (self.y[i], self.y[i + 1], self.dy[i], self.dy[i + 1]);
        [
            y0,
            m0,
            (3.0 * (y1 - y0) - h * (2.0 * m0 + m1)) / (h * h),
            (2.0 * (y0 - y1) + h * (m0 + m1)) / (h * h * h),
        ]
    }

    /// Value and slope at `x`.
    pub fn eval(&self, x: f64) -> (f64, f64) {
        self.eval_on(self.interval(x), x)
    }

    /// `integral_{x_i}^{x} y` on interval `i`, closed form.
    pub fn integral_on(&self, i: usize, x: f64) -> f64 {
        let (x0, x1) = (self.x[i], self.x[i + 1]);
        let h = x1 - x0;
        let t = (x - x0) / h;
        let (y0, y1, m0, m1) = (self.y[i], self.y[i + 1], self.dy[i], self.dy[i + 1]);
        let t2 = t * t;
        let t3 = t2 * t;
        let t4 = t3 * t;
        h * ((t - t3 + 0.5 * t4) * y0
            + (0.5 * t2 - 2.0 * t3 / 3.0 + 0.25 * t4) * h * m0
            + (t3 - 0.5 * t4) * y1
            + (-t3 / 3.0 + 0.25 * t4) * h * m1)
    }

    /// Smallest value of the curve on interval `i`.
    fn interval_min(&self, i: usize) -> f64 {
        let (x0, x1) = (self.x[i], self.x[i + 1]);
        let h = x1 - x0;
        let (y0, y1, m0, m1) = (self.y[i], self.y[i + 1], self.dy[i], self.dy[i + 1]);
        let mut m = y0.min(y1);
        // Zeros of the slope: A t^2 + B t + C = 0.
        let a = 6.0 * (y0 - y1) / h + 3.0 * m0 + 3.0 * m1;
        let b = -6.0 * (y0 - y1) / h - 4.0 * m0 - 2.0 * m1;
        let c = m0;
        let mut check = |t: f64| {
            if t > 0.0 && t < 1.0 {
                m = m.min(self.eval_on(i, x0 + t * h).0);
            }
        };
        if a.abs() < 1e-300 {
            if b != 0.0 {
                check(-c / b);
            }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let sq = disc.sqrt();
                check((-b - sq) / (2.0 * a));
                check((-b + sq) / (2.0 * a));
            }
        }
        m
    }

    /// Whether the curve stays at or above `floor`: `self.min_value() >= floor`, found
    /// without the exact minimum of an interval where a bound settles it. On an interval the
    /// cubic lies within the convex hull of its Bezier control points `y0`, `y0 + m0 h / 3`,
    /// `y1 - m1 h / 3` and `y1`, so an interval whose control points are all at or above the
    /// floor stays above it; only the others need the minimum (a random profile draws one
    /// curve per run and tests it). The answer is the minimum's but where the curve's
    /// minimum lies within rounding of the floor, and a curve with a NaN fails.
    pub fn stays_at_or_above(&self, floor: f64) -> bool {
        (0..self.x.len() - 1).all(|i| {
            let third = (self.x[i + 1] - self.x[i]) / 3.0;
            let (y0, y1) = (self.y[i], self.y[i + 1]);
            let hull_low = y0
                .min(y1)
                .min(y0 + self.dy[i] * third)
                .min(y1 - self.dy[i + 1] * third);
            hull_low >= floor || self.interval_min(i) >= floor
        })
    }

    /// Smallest value over the whole curve.
    pub fn min_value(&self) -> f64 {
        (0..self.x.len() - 1)
            .map(|i| self.interval_min(i))
            .fold(f64::INFINITY, f64::min)
    }

    /// Shape-preserving monotone cubic (PCHIP) through the given nodes.
    pub fn pchip(x: Vec<f64>, y: Vec<f64>) -> Hermite {
        let n = x.len();
        let mut dy = vec![0.0; n];
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let del: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        if n == 2 {
            dy[0] = del[0];
            dy[1] = del[0];
        } else {
            for k in 1..n - 1 {
                let (d0, d1) = (del[k - 1], del[k]);
                if d0 == 0.0 || d1 == 0.0 || d0.signum() != d1.signum() {
                    dy[k] = 0.0;
                } else {
                    let w1 = 2.0 * h[k] + h[k - 1];
                    let w2 = h[k] + 2.0 * h[k - 1];
                    dy[k] = (w1 + w2) / (w1 / d0 + w2 / d1);
                }
            }
            dy[0] = pchip_end(h[0], h[1], del[0], del[1]);
            dy[n - 1] = pchip_end(h[n - 2], h[n - 3], del[n - 2], del[n - 3]);
        }
        Hermite { x, y, dy }
    }
}

fn pchip_end(h0: f64, h1: f64, d0: f64, d1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if d.signum() != d0.signum() || d0 == 0.0 {
        0.0
    } else if d0.signum() != d1.signum() && d.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        d
    }
}

/// Realised statistics of a run's speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileStats {
    /// Mean speed, m/s.
    pub speed_mean: f64,
    /// Coefficient of variation: population standard deviation / mean.
    pub speed_cov: f64,
}

impl ProfileStats {
    /// Mean and population COV of `v`.
    pub fn of(v: &[f64]) -> ProfileStats {
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
        ProfileStats {
            speed_mean: mean,
            speed_cov: if mean != 0.0 { var.sqrt() / mean } else { 0.0 },
        }
    }
}

impl RandomProfile {
    /// Number of grid intervals used for a road of length `road_length`.
    pub fn grid_intervals(&self, road_length: f64) -> usize {
        let h = self.correlation_length / NODES_PER_CORRELATION_LENGTH;
        ((road_length / h).ceil() as usize).clamp(16, 1 << 22)
    }

    /// Draws the raw (unstandardised) process on `n_int + 1` nodes of spacing `h`:
    /// `z` into `z`, `z'` (1/m) into `dz`.
    pub fn draw_process<R: Rng + ?Sized>(
        correlation_length: f64,
        h: f64,
        n_nodes: usize,
        rng: &mut R,
        z: &mut Vec<f64>,
        dz: &mut Vec<f64>,
    ) {
        Self::process_from(
            correlation_length,
            h,
            n_nodes,
            || rng.sample(StandardNormal),
            z,
            dz,
        );
    }

    /// The raw process of [`RandomProfile::draw_process`] from given white noise: `normals`
    /// holds, in the order they are drawn, the two normals of the initial state `(z, l_c z')`
    /// then two per grid step, `2 n_nodes` in all (see [`RandomProfile::noise_len`]).
    ///
    /// # Panics
    /// If `normals` holds fewer than `2 n_nodes` values.
    pub fn process_from_normals(
        correlation_length: f64,
        h: f64,
        n_nodes: usize,
        normals: &[f64],
        z: &mut Vec<f64>,
        dz: &mut Vec<f64>,
    ) {
        assert!(
            normals.len() >= 2 * n_nodes,
            "{} normals for a process on {n_nodes} nodes (2 per node)",
            normals.len()
        );
        let mut it = normals.iter().copied();
        Self::process_from(
            correlation_length,
            h,
            n_nodes,
            || it.next().expect("checked length"),
            z,
            dz,
        );
    }

    /// The exact discretisation driven by `next`, a source of standard normals: the one place
    /// where the process is computed, so a profile drawn from a stream and one mapped from
    /// the same normals are bit-identical.
    #[inline(always)]
    fn process_from(
        correlation_length: f64,
        h: f64,
        n_nodes: usize,
        mut next: impl FnMut() -> f64,
        z: &mut Vec<f64>,
        dz: &mut Vec<f64>,
    ) {
        // State x = (z, w) with w = l_c z', whose stationary covariance is the identity.
        let lam = 1.0 / correlation_length;
        let a = lam * h;
        let e = (-a).exp();
        let (p11, p12, p21, p22) = (e * (1.0 + a), e * a, -e * a, e * (1.0 - a));
        let e2 = e * e;
        // Q = I - Phi Phi^T, written to avoid cancellation where it is cheap to.
        let q11 = (-(-2.0 * a).exp_m1() - e2 * (2.0 * a + 2.0 * a * a)).max(0.0);
        let q12 = 2.0 * e2 * a * a;
        let q22 = (-(-2.0 * a).exp_m1() - e2 * (2.0 * a * a - 2.0 * a)).max(0.0);
        let l11 = q11.sqrt();
        let l21 = if l11 > 0.0 { q12 / l11 } else { 0.0 };
        let l22 = (q22 - l21 * l21).max(0.0).sqrt();
        z.clear();
        dz.clear();
        let mut zc: f64 = next();
        let mut wc: f64 = next();
        z.push(zc);
        dz.push(wc * lam);
        for _ in 1..n_nodes {
            let g1: f64 = next();
            let g2: f64 = next();
            let zn = p11 * zc + p12 * wc + l11 * g1;
            let wn = p21 * zc + p22 * wc + l21 * g1 + l22 * g2;
            zc = zn;
            wc = wn;
            z.push(zc);
            dz.push(wc * lam);
        }
    }

    /// Draws one profile over `[0, road_length]` into `out` (reusing its buffers), redrawing
    /// while it dips under `v_min`. Returns the realised grid statistics.
    pub fn draw<R: Rng + ?Sized>(
        &self,
        road_length: f64,
        rng: &mut R,
        out: &mut Hermite,
    ) -> Result<ProfileStats, SamplerError> {
        let (h, n) = self.grid(road_length, out);
        for _ in 0..MAX_REDRAWS {
            Self::draw_process(self.correlation_length, h, n, rng, &mut out.y, &mut out.dy);
            if self.standardise(out) {
                return Ok(ProfileStats::of(&out.y));
            }
        }
        Err(SamplerError::ProfileBelowMinimum {
            cov: self.cov,
            v_min: self.v_min(),
            tries: MAX_REDRAWS,
        })
    }

    /// The floor `v_min = v_min_fraction * mean`, m/s.
    pub fn v_min(&self) -> f64 {
        self.v_min_fraction * self.mean
    }

    /// Number of standard normals that drive one draw of the profile over a road of length
    /// `road_length`: two per grid node (see [`RandomProfile::process_from_normals`]).
    pub fn noise_len(&self, road_length: f64) -> usize {
        2 * (self.grid_intervals(road_length) + 1)
    }

    /// The profile over `[0, road_length]` that the white noise `normals` (the first
    /// [`noise_len`](RandomProfile::noise_len) of them; any further ones are not used) drives,
    /// into `out`: the deterministic map from standard normals to a profile. Returns the
    /// realised grid statistics, or `None` when the profile dips under `v_min` (`out` then
    /// holds that profile): such noise lies outside the support of the random profile.
    ///
    /// One attempt of [`RandomProfile::draw`] is exactly this map applied to the next
    /// `noise_len` normals of the run's stream, so `draw` is "draw normals from the stream
    /// until their profile is inside the support". Because the draws are independent, the
    /// profile `draw` returns is distributed as the Gaussian noise conditioned on the floor
    /// event `{min v >= v_min}`; a sampler that works on the normals directly (a Markov chain
    /// of subset simulation) targets the same law when it rejects every step whose noise
    /// gives `None`.
    ///
    /// # Panics
    /// If `normals` holds fewer than `noise_len(road_length)` values.
    pub fn profile_from_normals(
        &self,
        road_length: f64,
        normals: &[f64],
        out: &mut Hermite,
    ) -> Option<ProfileStats> {
        let (h, n) = self.grid(road_length, out);
        Self::process_from_normals(
            self.correlation_length,
            h,
            n,
            normals,
            &mut out.y,
            &mut out.dy,
        );
        self.standardise(out).then(|| ProfileStats::of(&out.y))
    }

    /// Writes the grid into `out.x`; returns the spacing and the number of nodes.
    fn grid(&self, road_length: f64, out: &mut Hermite) -> (f64, usize) {
        let n_int = self.grid_intervals(road_length);
        let h = road_length / n_int as f64;
        let n = n_int + 1;
        out.x.clear();
        out.x.extend((0..n).map(|i| {
            if i == n_int {
                road_length
            } else {
                i as f64 * h
            }
        }));
        (h, n)
    }

    /// Standardises the raw process in `out.y`, `out.dy` on its grid into the speed profile;
    /// whether the profile stays at or above `v_min`.
    fn standardise(&self, out: &mut Hermite) -> bool {
        let n = out.y.len();
        let mean = out.y.iter().sum::<f64>() / n as f64;
        let var = out.y.iter().map(|z| (z - mean) * (z - mean)).sum::<f64>() / n as f64;
        let sd = var.sqrt();
        for (z, dz) in out.y.iter_mut().zip(out.dy.iter_mut()) {
            let zs = (*z - mean) / sd;
            *z = self.mean * (1.0 + self.cov * zs);
            *dz = self.mean * self.cov * (*dz / sd);
        }
        out.stays_at_or_above(self.v_min())
    }
}

/// Parses a unit word, returning (kind, factor to SI).
fn parse_unit(u: &str) -> Option<(UnitKind, f64)> {
    let u = u.trim().to_ascii_lowercase().replace(' ', "");
    Some(match u.as_str() {
        "m" => (UnitKind::Distance, 1.0),
        "km" => (UnitKind::Distance, 1000.0),
        "s" => (UnitKind::Time, 1.0),
        "min" => (UnitKind::Time, 60.0),
        "h" => (UnitKind::Time, 3600.0),
        "m/s" | "mps" | "m_s" | "ms^-1" => (UnitKind::Speed, 1.0),
        "km/h" | "kmh" | "kph" | "km_h" => (UnitKind::Speed, 1.0 / 3.6),
        _ => return None,
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum UnitKind {
    Distance,
    Time,
    Speed,
}

/// The unit stated in a header name such as `distance_m`, `time [s]` or `speed (km/h)`.
fn header_unit(name: &str) -> Option<(UnitKind, f64)> {
    let n = name.trim();
    if let (Some(a), Some(b)) = (n.find(['[', '(']), n.rfind([']', ')']))
        && b > a
    {
        return parse_unit(&n[a + 1..b]);
    }
    // Longest suffix after an underscore that is a unit (`speed_km_h` -> `km_h`).
    let lower = n.to_ascii_lowercase();
    for (i, _) in lower.match_indices('_') {
        if let Some(u) = parse_unit(&lower[i + 1..]) {
            return Some(u);
        }
    }
    None
}

fn trace_err(path: &FsPath, line: Option<u64>, message: impl Into<String>) -> SamplerError {
    SamplerError::Trace {
        path: path.display().to_string(),
        line,
        message: message.into(),
    }
}

/// Reads a speed trace: returns the axis and the PCHIP curve in SI units.
pub fn read_trace(
    spec: &CsvTraceSpec,
    base_dir: &FsPath,
) -> Result<(TraceAxis, Hermite), SamplerError> {
    let path: PathBuf = base_dir.join(&spec.csv);
    let file = std::fs::File::open(&path)
        .map_err(|e| trace_err(&path, None, format!("cannot open: {e}")))?;
    read_trace_from(spec, &path, file)
}

/// Like [`read_trace`] from any reader; `path` is only used in messages.
pub fn read_trace_from(
    spec: &CsvTraceSpec,
    path: &FsPath,
    reader: impl std::io::Read,
) -> Result<(TraceAxis, Hermite), SamplerError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(reader);
    let headers = rdr
        .headers()
        .map_err(|e| trace_err(path, Some(1), format!("cannot read the header: {e}")))?
        .clone();
    if headers.len() < 2 {
        return Err(trace_err(
            path,
            Some(1),
            format!(
                "header {:?} has {} column(s); expected two: distance or time, then speed",
                headers.iter().collect::<Vec<_>>(),
                headers.len()
            ),
        ));
    }
    let study_x = match &spec.x_units {
        Some(u) => Some(
            parse_unit(u)
                .filter(|(k, _)| *k != UnitKind::Speed)
                .ok_or_else(|| {
                    SamplerError::invalid(
                        "maneuver.speed_profile.x_units",
                        format!("{u:?}"),
                        "one of \"m\", \"km\", \"s\", \"min\", \"h\"",
                    )
                })?,
        ),
        None => None,
    };
    let study_v = match &spec.speed_units {
        Some(u) => Some(
            parse_unit(u)
                .filter(|(k, _)| *k == UnitKind::Speed)
                .ok_or_else(|| {
                    SamplerError::invalid(
                        "maneuver.speed_profile.speed_units",
                        format!("{u:?}"),
                        "\"m/s\" or \"km/h\"",
                    )
                })?,
        ),
        None => None,
    };
    let head_x = header_unit(&headers[0]).filter(|(k, _)| *k != UnitKind::Speed);
    let head_v = header_unit(&headers[1]).filter(|(k, _)| *k == UnitKind::Speed);
    let pick = |study: Option<(UnitKind, f64)>,
                head: Option<(UnitKind, f64)>,
                col: &str,
                key: &str|
     -> Result<(UnitKind, f64), SamplerError> {
        match (study, head) {
            (Some(s), Some(h)) if s != h => Err(trace_err(
                path,
                Some(1),
                format!("the header's unit of column {col:?} disagrees with {key}"),
            )),
            (Some(s), _) => Ok(s),
            (None, Some(h)) => Ok(h),
            (None, None) => Err(trace_err(
                path,
                Some(1),
                format!(
                    "no unit for column {col:?}: state it in the header (e.g. `distance_m`, `time_s`, `speed_kmh`) or as {key}"
                ),
            )),
        }
    };
    let (xk, xf) = pick(
        study_x,
        head_x,
        &headers[0],
        "maneuver.speed_profile.x_units",
    )?;
    let (_, vf) = pick(
        study_v,
        head_v,
        &headers[1],
        "maneuver.speed_profile.speed_units",
    )?;
    let axis = match (spec.x, xk) {
        (Some(TraceAxis::Distance), UnitKind::Distance) | (None, UnitKind::Distance) => {
            TraceAxis::Distance
        }
        (Some(TraceAxis::Time), UnitKind::Time) | (None, UnitKind::Time) => TraceAxis::Time,
        (Some(a), _) => {
            return Err(trace_err(
                path,
                Some(1),
                format!("x = {a:?} but the first column's unit is not one of {a:?}"),
            ));
        }
        (None, UnitKind::Speed) => unreachable!("speed units were filtered out"),
    };
    let mut xs = Vec::new();
    let mut vs = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| p.line());
            trace_err(path, line, format!("malformed row: {e}"))
        })?;
        let line = rec.position().map(|p| p.line());
        if rec.len() < 2 {
            return Err(trace_err(
                path,
                line,
                format!("row has {} field(s); expected 2", rec.len()),
            ));
        }
        let num = |i: usize| -> Result<f64, SamplerError> {
            rec[i]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    trace_err(path, line, format!("{:?} is not a finite number", &rec[i]))
                })
        };
        let x = num(0)? * xf;
        let v = num(1)? * vf;
        if v < 0.0 {
            return Err(trace_err(path, line, format!("negative speed {}", &rec[1])));
        }
        if axis == TraceAxis::Distance && v == 0.0 {
            return Err(trace_err(
                path,
                line,
                "zero speed in a distance trace (the time to cover it would be infinite)",
            ));
        }
        if let Some(&last) = xs.last()
            && x <= last
        {
            return Err(trace_err(
                path,
                line,
                format!(
                    "{} = {} does not increase (previous row: {})",
                    &headers[0],
                    &rec[0],
                    last / xf
                ),
            ));
        }
        xs.push(x);
        vs.push(v);
    }
    if xs.len() < 2 {
        return Err(trace_err(
            path,
            None,
            format!("{} data row(s); expected at least 2", xs.len()),
        ));
    }
    if axis == TraceAxis::Time {
        let t0 = xs[0];
        xs.iter_mut().for_each(|t| *t -= t0);
    }
    Ok((axis, Hermite::pchip(xs, vs)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_integral_matches_quadrature() {
        let h = Hermite::pchip(vec![0.0, 1.0, 3.0, 4.0], vec![1.0, 2.0, 2.5, 1.0]);
        let n = 10_000;
        let mut sum = 0.0;
        for k in 0..n {
            let x = 1.0 + 2.0 * (k as f64 + 0.5) / n as f64;
            sum += h.eval(x).0 * 2.0 / n as f64;
        }
        assert!((h.integral_on(1, 3.0) - sum).abs() < 1e-7);
        // PCHIP stays within the data.
        assert!(h.min_value() >= 1.0 - 1e-15);
    }

    proptest::proptest! {
        /// The hull test gives `min_value() >= floor` for Hermite curves with free slopes
        /// (which dip below their end values) and floors at, near and away from the minimum.
        #[test]
        fn staying_above_a_floor_is_the_minimum_against_it(
            nodes in proptest::collection::vec((0.1f64..3.0, 0.0f64..10.0, -20.0f64..20.0), 2..12),
            offset in -0.5f64..0.5,
            at_the_minimum in proptest::bool::ANY,
        ) {
            let mut x = vec![0.0];
            for (step, _, _) in &nodes[1..] {
                x.push(x.last().unwrap() + step);
            }
            let curve = Hermite {
                x,
                y: nodes.iter().map(|n| n.1).collect(),
                dy: nodes.iter().map(|n| n.2).collect(),
            };
            let min = curve.min_value();
            let floor = if at_the_minimum { min } else { min + offset };
            proptest::prop_assert_eq!(curve.stays_at_or_above(floor), min >= floor);
        }
    }

    #[test]
    fn header_units() {
        assert_eq!(header_unit("distance_m"), Some((UnitKind::Distance, 1.0)));
        assert_eq!(
            header_unit("speed_km_h"),
            Some((UnitKind::Speed, 1.0 / 3.6))
        );
        assert_eq!(header_unit("time [s]"), Some((UnitKind::Time, 1.0)));
        assert_eq!(header_unit("speed (m/s)"), Some((UnitKind::Speed, 1.0)));
        assert_eq!(header_unit("speed"), None);
    }
}
