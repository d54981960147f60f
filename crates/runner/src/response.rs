//! The tank-response problem of `slosh liquid --motion`: a motion file in, the liquid's loads
//! on the tank out ([`slosh_core::liquid`]).

use crate::error::UsageError;
use anyhow::Result;
use slosh_core::liquid::ResponseRow;
use slosh_core::liquid::motion::{Motion, MotionRow};
use std::path::Path;

/// Largest motion file read, bytes (16 MiB: some hundred thousand rows).
pub const MAX_MOTION_BYTES: u64 = 16 << 20;

/// Largest reference response read, bytes (64 MiB: an hour of a response every 5 ms).
pub const MAX_REFERENCE_BYTES: u64 = 64 << 20;

/// The columns of a motion file, in any order.
pub const MOTION_COLUMNS: [&str; 3] = ["t", "a_p", "a_r"];

/// The columns of a response, in order: time, the force and moment of the liquid on the
/// tank, its centroid.
pub const RESPONSE_COLUMNS: [&str; 9] = ["t", "fx", "fy", "fz", "mx", "my", "cx", "cy", "cz"];

/// Named columns of numbers, in order: a response read back ([`read_response_csv`]).
pub type Columns = Vec<(String, Vec<f64>)>;

/// Largest magnitude of a reference's value (forces in N, moments in N m, times in s): as
/// for a model's parameters, a larger one would overflow the running means.
pub const MAX_REFERENCE_MAGNITUDE: f64 = 1e12;

/// Most samples of a response (as of a run: its rows are held until they are written).
pub const MAX_RESPONSE_SAMPLES: f64 = 2e6;

/// Most sub-steps of a response (about 100 s of compute: a 200 s motion in 1 ms sub-steps
/// takes 1 s with the modal model, 0.6 s with the geometric one).
pub const MAX_RESPONSE_STEPS: f64 = 2e7;

/// A CSV reader of a motion or a response: a header row, fields trimmed, a UTF-8 BOM and
/// quoted fields as any CSV tool writes them.
fn csv_reader(text: &str) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes())
}

/// The message of a row that cannot be read (counted from 1 after the header).
fn record_error(e: &csv::Error, row: usize) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("row {}: {len} fields, expected {expected_len}", row + 1),
        _ => format!("row {}: {e}", row + 1),
    }
}

/// Checks, before anything is computed, that a response of `duration` s sampled every `dt`
/// s (with sub-steps of at most `max_step` s) fits the bounds: its samples are held in
/// memory, and its sub-steps take the time.
pub fn check_response_size(duration: f64, dt: f64, max_step: f64) -> Result<(), String> {
    let samples = (duration / dt).round() + 1.0;
    let steps = duration / max_step.min(dt);
    if samples > MAX_RESPONSE_SAMPLES {
        return Err(format!(
            "{} samples ({duration} s every {dt} s): expected at most {MAX_RESPONSE_SAMPLES:e} \
             (a shorter motion, or a larger --dt)",
            crate::budget::round_sig(samples)
        ));
    }
    if steps > MAX_RESPONSE_STEPS {
        return Err(format!(
            "{} sub-steps ({duration} s in steps of {} s): expected at most \
             {MAX_RESPONSE_STEPS:e} (a shorter motion)",
            crate::budget::round_sig(steps),
            max_step.min(dt)
        ));
    }
    Ok(())
}

/// Checks that a reference (columns read by [`read_response_csv`]) can be compared with a
/// response sampled every `dt` s from 0 to `end` s: at least two rows, sampled every `dt`
/// from `t = 0` to at least `end`, and a liquid's weight (`fz < 0`) at `t = 0`.
pub fn check_reference(columns: &[(String, Vec<f64>)], dt: f64, end: f64) -> Result<(), String> {
    let col = |k: &str| {
        columns
            .iter()
            .find(|(n, _)| n == k)
            .map_or(&[][..], |(_, v)| v.as_slice())
    };
    let t = col("t");
    if t.len() < 2 {
        return Err(format!(
            "{} row(s): expected a response of at least two rows",
            t.len()
        ));
    }
    // Written times carry a few digits: a thousandth of a step is sampling, not noise.
    let tol = 1e-3 * dt;
    if t[0].abs() > tol {
        return Err(format!(
            "starts at t = {}: expected a response from t = 0, as the motion's",
            t[0]
        ));
    }
    if let Some(i) = (1..t.len()).find(|&i| ((t[i] - t[i - 1]) - dt).abs() > tol) {
        return Err(format!(
            "row {}: sampled every {} s from t = {}; expected every sample at the response's \
             --dt {dt}",
            i + 1,
            t[i] - t[i - 1],
            t[i - 1]
        ));
    }
    let last = t[t.len() - 1];
    if last < end - tol {
        return Err(format!(
            "ends at t = {last} s: expected a response up to t = {end} s, the end of the motion"
        ));
    }
    let fz0 = col("fz").first().copied().unwrap_or(f64::NAN);
    if fz0.is_nan() || fz0 >= 0.0 {
        return Err(format!(
            "fz = {fz0} at t = 0: expected the liquid's weight at rest (a negative fz)"
        ));
    }
    Ok(())
}

/// Reads a motion CSV (`t,a_p,a_r` with a header, in any column order). Every error names
/// the file and the row (counted from 1 after the header) or the column.
pub fn read_motion(path: &Path) -> Result<Motion> {
    let shown = path.display();
    let bytes = std::fs::File::open(path)
        .and_then(|f| crate::input::read_bounded(f, MAX_MOTION_BYTES))
        .map_err(|e| UsageError(format!("--motion {shown}: cannot read it: {e}")))?
        .ok_or_else(|| {
            UsageError(format!(
                "--motion {shown}: larger than {} MiB: expected a motion CSV of at most {} MiB",
                MAX_MOTION_BYTES >> 20,
                MAX_MOTION_BYTES >> 20
            ))
        })?;
    let text = String::from_utf8(bytes)
        .map_err(|_| UsageError(format!("--motion {shown}: not UTF-8 text: expected a CSV")))?;
    let mut reader = csv_reader(&text);
    let names: Vec<String> = match reader.headers() {
        Ok(h) if !h.iter().all(str::is_empty) => h.iter().map(str::to_string).collect(),
        Ok(_) => {
            return Err(UsageError(format!(
                "--motion {shown}: empty: expected a header `t,a_p,a_r` and at least one row"
            ))
            .into());
        }
        Err(e) => return Err(UsageError(format!("--motion {shown}: {e}")).into()),
    };
    for name in &names {
        if !MOTION_COLUMNS.contains(&name.as_str()) {
            return Err(UsageError(format!(
                "--motion {shown}: unknown column {name:?}: expected the columns t, a_p, a_r"
            ))
            .into());
        }
    }
    let mut index = [0usize; 3];
    for (k, want) in MOTION_COLUMNS.iter().enumerate() {
        let found: Vec<usize> = (0..names.len()).filter(|&i| names[i] == *want).collect();
        if found.len() != 1 {
            return Err(UsageError(format!(
                "--motion {shown}: column {want:?} {}: expected the columns t, a_p, a_r, each \
                 once",
                if found.is_empty() {
                    "is missing"
                } else {
                    "is given twice"
                }
            ))
            .into());
        }
        index[k] = found[0];
    }
    let mut rows = Vec::new();
    let mut record = csv::StringRecord::new();
    for row in 0.. {
        let more = reader
            .read_record(&mut record)
            .map_err(|e| UsageError(format!("--motion {shown}: {}", record_error(&e, row))))?;
        if !more {
            break;
        }
        let mut v = [0.0; 3];
        for k in 0..3 {
            let field = &record[index[k]];
            v[k] = field.parse::<f64>().map_err(|_| {
                UsageError(format!(
                    "--motion {shown}: row {}, column {}: {field:?} is not a number",
                    row + 1,
                    MOTION_COLUMNS[k]
                ))
            })?;
        }
        rows.push(MotionRow {
            t: v[0],
            a_p: v[1],
            a_r: v[2],
        });
    }
    if rows.is_empty() {
        return Err(UsageError(format!(
            "--motion {shown}: no rows: expected at least one row after the header"
        ))
        .into());
    }
    Motion::new(rows).map_err(|e| UsageError(format!("--motion {shown}: {e}")).into())
}

/// The response as named columns ([`RESPONSE_COLUMNS`]).
pub fn response_columns(rows: &[ResponseRow]) -> Vec<(&'static str, Vec<f64>)> {
    let col = |f: &dyn Fn(&ResponseRow) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    vec![
        ("t", col(&|r| r.t)),
        ("fx", col(&|r| r.loads.force[0])),
        ("fy", col(&|r| r.loads.force[1])),
        ("fz", col(&|r| r.loads.force[2])),
        ("mx", col(&|r| r.loads.moment[0])),
        ("my", col(&|r| r.loads.moment[1])),
        ("cx", col(&|r| r.loads.centroid[0])),
        ("cy", col(&|r| r.loads.centroid[1])),
        ("cz", col(&|r| r.loads.centroid[2])),
    ]
}

/// A response read back from a CSV with (at least) the columns [`RESPONSE_COLUMNS`]: a
/// reference (a CFD solution, another model's response) to draw against.
pub fn read_response_csv(path: &Path) -> Result<Columns> {
    let shown = path.display();
    let bytes = std::fs::File::open(path)
        .and_then(|f| crate::input::read_bounded(f, MAX_REFERENCE_BYTES))
        .map_err(|e| UsageError(format!("--reference {shown}: cannot read it: {e}")))?
        .ok_or_else(|| {
            UsageError(format!(
                "--reference {shown}: larger than {} MiB: expected a response CSV of at most {} MiB",
                MAX_REFERENCE_BYTES >> 20,
                MAX_REFERENCE_BYTES >> 20
            ))
        })?;
    let text = String::from_utf8(bytes).map_err(|_| {
        UsageError(format!(
            "--reference {shown}: not UTF-8 text: expected a CSV"
        ))
    })?;
    let mut reader = csv_reader(&text);
    let header: Vec<String> = match reader.headers() {
        Ok(h) if !h.iter().all(str::is_empty) => h.iter().map(str::to_string).collect(),
        Ok(_) => {
            return Err(UsageError(format!("--reference {shown}: empty: expected a CSV")).into());
        }
        Err(e) => return Err(UsageError(format!("--reference {shown}: {e}")).into()),
    };
    for want in RESPONSE_COLUMNS {
        if !header.iter().any(|h| h == want) {
            return Err(UsageError(format!(
                "--reference {shown}: no column {want:?}: expected the columns of a response \
                 ({})",
                RESPONSE_COLUMNS.join(", ")
            ))
            .into());
        }
    }
    let mut columns: Columns = header.iter().map(|h| (h.clone(), Vec::new())).collect();
    let mut record = csv::StringRecord::new();
    for row in 0.. {
        let more = reader
            .read_record(&mut record)
            .map_err(|e| UsageError(format!("--reference {shown}: {}", record_error(&e, row))))?;
        if !more {
            break;
        }
        for (c, f) in columns.iter_mut().zip(record.iter()) {
            let x = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.abs() <= MAX_REFERENCE_MAGNITUDE);
            c.1.push(x.ok_or_else(|| {
                UsageError(format!(
                    "--reference {shown}: row {}, column {}: {f:?}: expected a finite number of \
                     magnitude at most {MAX_REFERENCE_MAGNITUDE:e}",
                    row + 1,
                    c.0
                ))
            })?);
        }
    }
    Ok(columns)
}

/// The peaks of a response, taken of running means over `window` s (as the CFD validation
/// takes them: roof impacts last some 20 ms and their raw peaks depend on the mesh).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peaks {
    /// Largest `fx`, `fy`, N.
    pub fx_max: f64,
    /// Largest `fy`, N.
    pub fy_max: f64,
    /// Smallest and largest `fz`, N.
    pub fz_min: f64,
    /// Largest `fz`, N.
    pub fz_max: f64,
    /// Largest `|mx|`, `|my|`, N m.
    pub mx_abs: f64,
    /// Largest `|my|`, N m.
    pub my_abs: f64,
}

/// Centred running means of `v` sampled every `dt` over `window` s (shorter at the ends).
pub fn running_mean(v: &[f64], dt: f64, window: f64) -> Vec<f64> {
    let half = ((window / dt) / 2.0).round() as usize;
    let mut prefix = vec![0.0; v.len() + 1];
    for (i, x) in v.iter().enumerate() {
        prefix[i + 1] = prefix[i] + x;
    }
    (0..v.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(v.len()));
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

/// The [`Peaks`] of the columns `t, fx, fy, fz, mx, my` (sampled every `dt`), of running
/// means over `window` s.
pub fn peaks(columns: &[(String, Vec<f64>)], dt: f64, window: f64) -> Peaks {
    let get = |name: &str| {
        columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| running_mean(v, dt, window))
            .unwrap_or_default()
    };
    let (fx, fy, fz, mx, my) = (get("fx"), get("fy"), get("fz"), get("mx"), get("my"));
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let abs_max = |v: &[f64]| v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    Peaks {
        fx_max: max(&fx),
        fy_max: max(&fy),
        fz_min: min(&fz),
        fz_max: max(&fz),
        mx_abs: abs_max(&mx),
        my_abs: abs_max(&my),
    }
}

/// The CFD validation's window of running means, s.
pub const VALIDATION_WINDOW: f64 = 0.05;

/// How a response compares with a reference (a CFD solution) of the same case, by the
/// validation's measures: peaks of [`VALIDATION_WINDOW`] running means ([`peaks`]) and the
/// phase of the horizontal force ([`phase`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// The plane the motion excites: `true` for roll (`a_r`), `false` for pitch (`a_p`).
    pub roll: bool,
    /// Peak horizontal force in the plane (`fy` in roll, `fx` in pitch), relative error, %.
    pub horizontal_peak_pct: f64,
    /// The lag of the model's horizontal force behind the reference's, s ([`phase`]).
    pub lag_s: f64,
    /// The correlation of the two at that lag.
    pub correlation: f64,
    /// The smallest `fz`, model minus reference, in the liquid's weight.
    pub fz_min_w: f64,
    /// The largest `fz`, model minus reference, in the liquid's weight.
    pub fz_max_w: f64,
    /// Pitch: peak `|my|`, relative error, %. Roll: the model's peak `|mx|` in % of
    /// `m a R` (a circle's wall pressure passes through the axis).
    pub moment_pct: f64,
    /// Pitch: the peak `|M_road|` of the moment about the road, `my + h fx` with `h` =
    /// [`ROAD_HEIGHT`], relative error, %; roll: 0 (not a roll measure).
    pub road_moment_pct: f64,
    /// Whether the liquid's centroid stayed inside the section at every sample.
    pub inside: bool,
}

/// The height of the tank's axis above the road in the project's vehicle, m: the lever of
/// `fx` in the moment about the road that shifts the axle loads.
pub const ROAD_HEIGHT: f64 = 2.2;

/// The largest lag the phase measure looks at, s.
pub const MAX_LAG_S: f64 = 0.2;

/// The gates of the validation (issue 36), per plane. Pitch: peak `M_road` within 10 %,
/// peak `fx` within 20 %, `fz` extremes within 0.25 W; roll: peak `fy` within 10 %, `mx`
/// below 2 % of `m a R`, `fz` within 0.05 W; both: the phase's correlation at least 0.8
/// (its lag within [`MAX_LAG_S`] by construction).
pub const PITCH_ROAD_MOMENT_GATE_PCT: f64 = 10.0;
/// See [`PITCH_ROAD_MOMENT_GATE_PCT`].
pub const PITCH_FX_GATE_PCT: f64 = 20.0;
/// See [`PITCH_ROAD_MOMENT_GATE_PCT`].
pub const PITCH_FZ_GATE_W: f64 = 0.25;
/// See [`PITCH_ROAD_MOMENT_GATE_PCT`].
pub const ROLL_FY_GATE_PCT: f64 = 10.0;
/// See [`PITCH_ROAD_MOMENT_GATE_PCT`].
pub const ROLL_MOMENT_GATE_PCT: f64 = 2.0;
/// See [`PITCH_ROAD_MOMENT_GATE_PCT`].
pub const ROLL_FZ_GATE_W: f64 = 0.05;
/// See [`PITCH_ROAD_MOMENT_GATE_PCT`].
pub const CORRELATION_GATE: f64 = 0.8;

impl Comparison {
    /// Whether every gate of the plane is met.
    pub fn passes(&self) -> bool {
        let fz = if self.roll {
            ROLL_FZ_GATE_W
        } else {
            PITCH_FZ_GATE_W
        };
        let common = self.correlation >= CORRELATION_GATE
            && self.lag_s.abs() <= MAX_LAG_S
            && self.fz_min_w.abs() <= fz
            && self.fz_max_w.abs() <= fz
            && self.inside;
        common
            && if self.roll {
                self.horizontal_peak_pct.abs() <= ROLL_FY_GATE_PCT
                    && self.moment_pct <= ROLL_MOMENT_GATE_PCT
            } else {
                self.horizontal_peak_pct.abs() <= PITCH_FX_GATE_PCT
                    && self.road_moment_pct.abs() <= PITCH_ROAD_MOMENT_GATE_PCT
            }
    }
}

/// The phase of `model` against `reference` (series sampled every `dt` from `t = 0`): the
/// lag in `[-MAX_LAG_S, MAX_LAG_S]` (a whole number of samples) that maximises the
/// correlation of the two's [`VALIDATION_WINDOW`] running means over the record after
/// `t = 0`, and that correlation. A positive lag: the model comes later.
pub fn phase(model: &[f64], reference: &[f64], dt: f64) -> (f64, f64) {
    let m = running_mean(model, dt, VALIDATION_WINDOW);
    let r = running_mean(reference, dt, VALIDATION_WINDOW);
    let n = m.len().min(r.len());
    let max_k = (MAX_LAG_S / dt).round() as isize;
    let mut best = (0.0, f64::NEG_INFINITY);
    for k in -max_k..=max_k {
        // Pairs (model at i + k, reference at i), both after t = 0.
        let lo = 1.max(1 - k) as usize;
        let hi = (n as isize).min(n as isize - k) as usize;
        if hi < lo + 2 {
            continue;
        }
        let pairs = (lo..hi).map(|i| (m[(i as isize + k) as usize], r[i]));
        let count = (hi - lo) as f64;
        let (sm, sr) = pairs
            .clone()
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
        let (mm, mr) = (sm / count, sr / count);
        let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
        for (x, y) in pairs {
            sxy += (x - mm) * (y - mr);
            sxx += (x - mm) * (x - mm);
            syy += (y - mr) * (y - mr);
        }
        let c = if sxx > 0.0 && syy > 0.0 {
            sxy / (sxx * syy).sqrt()
        } else {
            0.0
        };
        if c > best.1 {
            best = (k as f64 * dt, c);
        }
    }
    best
}

/// Compares `model` with `reference` (columns of [`RESPONSE_COLUMNS`], sampled every `dt`)
/// for a motion whose largest inputs are `a_p_max`, `a_r_max` (m/s^2) in a section of
/// half-width `half_width` and half-height `half_height` (m) and, in pitch, a compartment
/// of half-length `half_length`. The liquid's weight is the reference's `-fz` at `t = 0`.
#[allow(clippy::too_many_arguments)]
pub fn compare(
    model: &[(String, Vec<f64>)],
    reference: &[(String, Vec<f64>)],
    dt: f64,
    a_p_max: f64,
    a_r_max: f64,
    half_width: f64,
    half_height: f64,
    half_length: f64,
) -> Comparison {
    let col = |cols: &[(String, Vec<f64>)], k: &str| -> Vec<f64> {
        cols.iter()
            .find(|(n, _)| n == k)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    let weight = -col(reference, "fz").first().copied().unwrap_or(f64::NAN);
    let mass = weight / 9.81;
    let (pm, pr) = (
        peaks(model, dt, VALIDATION_WINDOW),
        peaks(reference, dt, VALIDATION_WINDOW),
    );
    let roll = a_r_max.abs() >= a_p_max.abs();
    let pct = |m: f64, r: f64| 100.0 * (m / r - 1.0);
    let (cx, cy, cz) = (col(model, "cx"), col(model, "cy"), col(model, "cz"));
    let tol = 1e-9;
    let inside = cx.iter().zip(&cy).zip(&cz).all(|((x, y), z)| {
        x.abs() <= half_length + tol && y.abs() <= half_width + tol && z.abs() <= half_height + tol
    });
    let horizontal = if roll { "fy" } else { "fx" };
    let (lag_s, correlation) = phase(&col(model, horizontal), &col(reference, horizontal), dt);
    // The moment about the road: `my + h fx`, its largest magnitude of running means.
    let road = |cols: &[(String, Vec<f64>)]| {
        let road: Vec<f64> = col(cols, "my")
            .iter()
            .zip(col(cols, "fx"))
            .map(|(my, fx)| my + ROAD_HEIGHT * fx)
            .collect();
        running_mean(&road, dt, VALIDATION_WINDOW)
            .iter()
            .map(|x| x.abs())
            .fold(0.0, f64::max)
    };
    Comparison {
        roll,
        horizontal_peak_pct: if roll {
            pct(pm.fy_max, pr.fy_max)
        } else {
            pct(pm.fx_max, pr.fx_max)
        },
        lag_s,
        correlation,
        fz_min_w: (pm.fz_min - pr.fz_min) / weight,
        fz_max_w: (pm.fz_max - pr.fz_max) / weight,
        moment_pct: if roll {
            100.0 * pm.mx_abs / (mass * a_r_max.abs() * half_height)
        } else {
            pct(pm.my_abs, pr.my_abs)
        },
        road_moment_pct: if roll {
            0.0
        } else {
            pct(road(model), road(reference))
        },
        inside,
    }
}

impl std::fmt::Display for Comparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if !self.roll {
            write!(f, "peak M_road {:+.1} %, ", self.road_moment_pct)?;
        }
        write!(
            f,
            "peak {} {:+.1} %, lag {:+.3} s at correlation {:.3}, fz extremes {:+.3} W / \
             {:+.3} W, {} {}, centroid {}: {}",
            if self.roll { "fy" } else { "fx" },
            self.horizontal_peak_pct,
            self.lag_s,
            self.correlation,
            self.fz_min_w,
            self.fz_max_w,
            if self.roll {
                "peak |mx| in % of m a R"
            } else {
                "peak |my|"
            },
            if self.roll {
                format!("{:.2} %", self.moment_pct)
            } else {
                format!("{:+.1} %", self.moment_pct)
            },
            if self.inside {
                "inside the tank"
            } else {
                "outside the tank"
            },
            if self.passes() {
                "within the validation's gates"
            } else {
                "outside the validation's gates"
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motion_file(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.csv");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    #[test]
    fn a_motion_reads_in_any_column_order() {
        let (_d, p) = motion_file("a_r,t,a_p\n0,0,0\n2,0,0\n2,3,1\n");
        let m = read_motion(&p).unwrap();
        assert_eq!(m.duration(), 3.0);
        assert_eq!(m.at(1.5, false), (0.5, 2.0));
    }

    #[test]
    fn bad_motions_name_the_row_or_column() {
        for (text, says) in [
            ("", "empty"),
            ("t,a_p,a_r\n", "no rows"),
            ("t,a_p,a_r,v\n0,0,0,0\n", "unknown column \"v\""),
            ("t,a_p\n0,0\n", "column \"a_r\" is missing"),
            ("t,a_p,a_r\n0,0,0\n1,x,0\n", "row 2, column a_p"),
            ("t,a_p,a_r\n0,0,0\n1,NaN,0\n", "row 2, column a_p"),
            ("t,a_p,a_r\n0,0,0\n2,0,0\n1,0,0\n", "row 3, column t"),
            ("t,a_p,a_r\n0,0,0\n1,0,20\n", "row 2, column a_r"),
            ("t,a_p,a_r\n0,0\n", "row 1: 2 fields"),
        ] {
            let (_d, p) = motion_file(text);
            let e = read_motion(&p).unwrap_err().to_string();
            assert!(e.contains(says) && e.contains("m.csv"), "{text:?}: {e}");
        }
    }

    #[test]
    fn running_means_peaks_and_the_phase() {
        let dt = 0.005;
        let t: Vec<f64> = (0..2000).map(|i| i as f64 * dt).collect();
        // A damped oscillation about 1, fx = 1 - cos(2 t) e^(-t / 5), its largest value
        // where tan(2 t) = -1 / 10 at its first swing.
        let signal = |delay: f64| -> Vec<f64> {
            t.iter()
                .map(|&t| {
                    let t = (t - delay).max(0.0);
                    1.0 - (2.0 * t).cos() * (-t / 5.0).exp()
                })
                .collect()
        };
        let fx = signal(0.0);
        let zeros = vec![0.0; t.len()];
        let cols = vec![
            ("t".to_string(), t.clone()),
            ("fx".to_string(), fx.clone()),
            ("fy".to_string(), zeros.clone()),
            ("fz".to_string(), zeros.clone()),
            ("mx".to_string(), zeros.clone()),
            ("my".to_string(), zeros),
        ];
        let p = peaks(&cols, dt, 0.05);
        let t_max = 0.5 * (std::f64::consts::PI - 0.1f64.atan());
        let exact = 1.0 - (2.0 * t_max).cos() * (-t_max / 5.0).exp();
        assert!((p.fx_max - exact).abs() < 1e-3, "{p:?}");
        let m = running_mean(&[1.0, 2.0, 3.0, 4.0], 1.0, 2.0);
        assert_eq!(m, vec![1.5, 2.0, 3.0, 3.5]);
        // The same signal 60 ms later: the phase finds the lag at a correlation near 1;
        // the other way round the lag is negative; beyond 0.2 s it is not found.
        let later = signal(0.06);
        let (lag, c) = phase(&later, &fx, dt);
        assert!((lag - 0.06).abs() < 1e-9 && c > 0.999, "{lag} {c}");
        let (lag, c) = phase(&fx, &later, dt);
        assert!((lag + 0.06).abs() < 1e-9 && c > 0.999, "{lag} {c}");
        let (lag, c) = phase(&signal(0.6), &fx, dt);
        assert!(lag.abs() <= MAX_LAG_S + 1e-12 && c < 0.9, "{lag} {c}");
    }
}
