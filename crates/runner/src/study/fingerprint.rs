//! The study fingerprint: a hash of everything that determines a study's runs, so that
//! `--resume`, shards and `merge` refuse to mix the results of two studies.
//!
//! It hashes a canonical text of the resolved study ([`canonical_text`]): one `key = value`
//! line per setting, sorted by key, with the study file's own dotted keys (`tank.fill`,
//! `maneuver.radius`, `design.factor.1.levels`, ...) and the values as resolved (defaults
//! filled in). Nothing in it comes from a Rust type's name or `Debug` form, so renaming or
//! restructuring the types that hold a study leaves every fingerprint as it was; only a
//! change of what the runs compute should change it.
//!
//! The text and its hash are versioned: a fingerprint reads `v<format>-<sha256 hex>`
//! ([`FINGERPRINT_FORMAT`]). Folders written before the format was versioned carry a bare
//! hex digest, format 1 (the hash of `Debug` text), which this build cannot recompute:
//! [`check_format`] refuses them by name rather than calling them another study.
//!
//! A key added to a later format enters the text only where it is set away from the value
//! that reproduces the earlier runs, so adding a setting does not change the fingerprints of
//! the studies that do not use it.
//!
//! ```
//! use slosh_runner::study::fingerprint::{format_of, FINGERPRINT_FORMAT};
//! assert_eq!(format_of(&format!("v{FINGERPRINT_FORMAT}-{}", "0".repeat(64))), Some(FINGERPRINT_FORMAT));
//! assert_eq!(format_of(&"ab".repeat(32)), Some(1));
//! assert_eq!(format_of("not a fingerprint"), None);
//! ```

use super::{RunConfig, Study, config};
use crate::error::UsageError;
use sha2::{Digest, Sha256};
use slosh_sampler::{DesignSpec, Distribution};
use std::collections::BTreeMap;
use std::fmt::Display;

/// The format of the fingerprints this build writes and accepts.
pub const FINGERPRINT_FORMAT: u32 = 2;

/// The canonical text's lines, sorted by key.
#[derive(Default)]
struct Canonical(BTreeMap<String, String>);

impl Canonical {
    fn put(&mut self, key: impl Into<String>, value: impl Display) {
        let key = key.into();
        let previous = self.0.insert(key.clone(), value.to_string());
        assert!(previous.is_none(), "canonical key {key} written twice");
    }

    /// A number, in Rust's shortest round-trip decimal (exact, and never in exponent form).
    fn num(&mut self, key: impl Into<String>, value: f64) {
        self.put(key, value);
    }

    fn nums(&mut self, key: impl Into<String>, values: &[f64]) {
        let shown: Vec<String> = values.iter().map(f64::to_string).collect();
        self.put(key, format!("[{}]", shown.join(", ")));
    }

    /// A name, quoted (so that `"1"` and `1` differ).
    fn name(&mut self, key: impl Into<String>, value: &str) {
        self.put(key, format!("{value:?}"));
    }

    /// A JSON value flattened to one line per leaf, by its path of keys (`a.b`) and indices
    /// (`a.0`); nulls (keys not given) are left out.
    fn json(&mut self, prefix: &str, value: &serde_json::Value) {
        use serde_json::Value;
        match value {
            Value::Null => {}
            Value::Bool(b) => self.put(prefix, b),
            Value::Number(n) => match n.as_f64() {
                // Integers and floats alike as the float they stand for: `2` and `2.0` in a
                // study file are the same setting.
                Some(x) => self.num(prefix, x),
                None => self.put(prefix, n),
            },
            Value::String(s) => self.name(prefix, s),
            Value::Array(items) => {
                self.put(format!("{prefix}.len"), items.len());
                for (i, item) in items.iter().enumerate() {
                    self.json(&format!("{prefix}.{i}"), item);
                }
            }
            Value::Object(map) => {
                for (k, v) in map {
                    self.json(&format!("{prefix}.{k}"), v);
                }
            }
        }
    }

    fn text(&self) -> String {
        let mut text = format!("slosh study fingerprint, format {FINGERPRINT_FORMAT}\n");
        for (k, v) in &self.0 {
            text.push_str(k);
            text.push_str(" = ");
            text.push_str(v);
            text.push('\n');
        }
        text
    }
}

/// The base configuration, by the study's own keys.
fn put_config(c: &mut Canonical, base: &RunConfig) {
    let mut vehicle = base.vehicle;
    for key in config::VEHICLE_KEYS {
        let value = *config::vehicle_field(&mut vehicle, key).expect("a vehicle key");
        c.num(format!("vehicle.{key}"), value);
    }
    let t = &base.tank;
    c.num("tank.diameter", base.section.diameter);
    c.num("tank.length", t.length);
    c.num("tank.center_height", t.center_height);
    c.num("tank.density", t.density);
    c.num("tank.fill", t.fill);
    if t.has_compartment_fills() {
        // Every compartment a factor may reach: the fills past the last compartment that
        // holds one of its own are the tank's fill (see `TankParams::set_compartment_fill`).
        let fills: Vec<f64> = (0..config::MAX_COMPARTMENTS as usize)
            .map(|i| t.fill_of(i))
            .collect();
        let used = fills
            .iter()
            .rposition(|f| *f != t.fill)
            .map_or(0, |i| i + 1);
        c.nums("tank.fills", &fills[..used]);
    }
    c.num("tank.slosh_damping_ratio", t.slosh_damping_ratio);
    let o = &t.overrides;
    for (key, value) in [
        ("tank.liquid_mass", o.liquid_mass),
        ("tank.cg_depth", o.cg_depth),
        ("tank.pendulum_length_roll", o.pendulum_length_roll),
        ("tank.pendulum_length_pitch", o.pendulum_length_pitch),
    ] {
        if let Some(v) = value {
            c.num(key, v);
        }
    }
    c.name("tank.slosh_model", t.slosh_model.as_str());
    c.name("tank.section", base.section.name());
    if let Some(w) = base.section.width {
        c.num("tank.width", w);
    }
    if let Some(h) = base.section.height {
        c.num("tank.height", h);
    }
    c.put("tank.longitudinal_baffle", t.longitudinal_baffle);
    c.put("tank.compartments", t.compartments);
    c.name(
        "tank.cargo",
        match base.cargo {
            slosh_core::Cargo::Sloshing => "sloshing",
            slosh_core::Cargo::Rigid => "rigid",
        },
    );
    let s = &base.solver;
    c.name("solver.scheme", s.scheme.as_str());
    c.num("solver.dt", s.dt);
    c.num("solver.rk4_max_step", s.rk4_max_step);
    c.put("solver.split_kinks", s.split_kinks);
    // The linear pendulums, as every study ran before the liquids could be chosen, add no
    // key: those studies keep their fingerprints.
    if !s.liquids.is_linear() {
        c.name("liquid.roll", s.liquids.roll.as_str());
        c.name("liquid.pitch", s.liquids.pitch.as_str());
        c.num("solver.liquid_step", s.liquid_step);
        c.num("solver.shallow_step", s.shallow_step);
        c.num("solver.shallow_cells", s.shallow_cells as f64);
    }
    let maneuver = serde_json::to_value(&base.maneuver).expect("a manoeuvre serialises");
    c.json("maneuver", &maneuver);
}

fn put_distributions(c: &mut Canonical, factors: &[(String, Distribution)]) {
    c.put("design.factors", factors.len());
    for (i, (key, dist)) in factors.iter().enumerate() {
        c.name(format!("design.factor.{}.key", i + 1), key);
        // As a study writes it: `{ uniform = [lo, hi] }`.
        c.put(format!("design.factor.{}.distribution", i + 1), dist);
    }
}

fn put_design(c: &mut Canonical, spec: &DesignSpec) {
    match spec {
        DesignSpec::Single => c.name("design.method", "single"),
        DesignSpec::Grid(factors) => {
            c.name("design.method", "grid");
            c.put("design.factors", factors.len());
            for (i, (key, values)) in factors.iter().enumerate() {
                c.name(format!("design.factor.{}.key", i + 1), key);
                // As a study writes it: `[a, b]`, `{ linspace = [a, b, n] }`.
                c.put(format!("design.factor.{}.levels", i + 1), values);
            }
        }
        DesignSpec::Random {
            method,
            samples,
            factors,
        } => {
            c.name(
                "design.method",
                match method {
                    slosh_sampler::Method::Mc => "mc",
                    slosh_sampler::Method::Lhs => "lhs",
                    slosh_sampler::Method::Sobol => "sobol",
                },
            );
            c.put("design.samples", samples);
            put_distributions(c, factors);
        }
        DesignSpec::Saltelli(s) => {
            c.name("design.method", "saltelli");
            c.put("design.samples", s.samples);
            c.put("design.second_order", s.second_order);
            c.put("design.scrambles", s.scrambles);
            put_distributions(c, &s.factors);
        }
        DesignSpec::Morris(m) => {
            c.name("design.method", "morris");
            c.put("design.trajectories", m.trajectories);
            c.put("design.levels", m.levels);
            put_distributions(c, &m.factors);
        }
        DesignSpec::Points(rows) => {
            c.name("design.method", "points");
            c.put("design.rows", rows.len());
            c.put("design.factors", rows.factors().len());
            for (i, key) in rows.factors().iter().enumerate() {
                c.name(format!("design.factor.{}.key", i + 1), key);
            }
            c.put("design.seeds", rows.has_seeds());
            // The values as the runs read them (the table's bytes are hashed too, with the
            // other input files): every value's and seed's bits, row by row.
            let mut h = Sha256::new();
            for row in 0..rows.len() {
                for v in rows.row(row) {
                    h.update(v.to_bits().to_le_bytes());
                }
                if let Some(seed) = rows.seed(row) {
                    h.update(seed.to_le_bytes());
                }
            }
            c.put("design.values_sha256", hex(&h.finalize()));
        }
    }
}

/// The canonical text of a study: what its fingerprint hashes (see the module docs).
pub fn canonical_text(study: &Study) -> String {
    let mut c = Canonical::default();
    put_config(&mut c, &study.base);
    put_design(&mut c, &study.design_spec);
    for (i, factor) in study.factors.iter().enumerate() {
        c.name(format!("factor.{}.key", i + 1), &factor.key);
        if let Some(labels) = &factor.labels {
            let quoted: Vec<String> = labels.iter().map(|l| format!("{l:?}")).collect();
            c.put(format!("factor.{}.levels", i + 1), quoted.join(", "));
        }
    }
    for (name, digest) in &study.input_digests {
        c.put(format!("input.{name}.sha256"), digest);
    }
    c.put("seed", study.seed);
    c.put("design.replicates", study.design.replicates());
    c.put("output.chunk_size", study.output.chunk_size);
    c.name("generator", slosh_sampler::GENERATOR_NAME);
    if let Some(s) = &study.subset {
        c.name("subset.metric", &s.metric);
        c.num("subset.threshold", s.threshold);
        c.put("subset.samples_per_level", s.settings.samples_per_level);
        c.num("subset.p0", s.settings.p0);
        c.put("subset.max_levels", s.settings.max_levels);
        c.put("subset.factors", s.factors.len());
        for (i, (key, dist)) in s.factors.iter().enumerate() {
            c.name(format!("subset.factor.{}.key", i + 1), key);
            c.put(format!("subset.factor.{}.distribution", i + 1), dist);
        }
    }
    c.text()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The fingerprint of a study: `v<format>-` and the SHA-256 of its canonical text.
pub fn fingerprint(study: &Study) -> String {
    let digest = Sha256::digest(canonical_text(study).as_bytes());
    format!("v{FINGERPRINT_FORMAT}-{}", hex(&digest))
}

/// The format of a fingerprint: its `v<n>-` prefix, 1 for the bare digests written before
/// fingerprints carried one, `None` for a text that is no fingerprint.
pub fn format_of(fingerprint: &str) -> Option<u32> {
    let is_digest = |s: &str| s.len() == 64 && s.bytes().all(|b| b.is_ascii_hexdigit());
    if is_digest(fingerprint) {
        return Some(1);
    }
    let (version, digest) = fingerprint.strip_prefix('v')?.split_once('-')?;
    let version: u32 = version.parse().ok()?;
    (version >= 2 && is_digest(digest)).then_some(version)
}

/// Refuses a fingerprint (of a results folder's manifest, part or saved state, named by
/// `what`) written in another format than this build's: the study may be the same, but this
/// build cannot tell, so it neither mixes nor overwrites that folder's results.
pub fn check_format(fingerprint: &str, what: impl Display) -> Result<(), UsageError> {
    match format_of(fingerprint) {
        Some(FINGERPRINT_FORMAT) => Ok(()),
        Some(found) => Err(UsageError(format!(
            "{what} carries a study fingerprint of format {found}, and this slosh {} writes \
             and compares format {FINGERPRINT_FORMAT}: it cannot tell whether the folder holds \
             this study's runs. Run the study again into a new --out (its results are kept as \
             they are), or resume or merge it with the slosh that wrote it",
            env!("CARGO_PKG_VERSION")
        ))),
        None => Err(UsageError(format!(
            "{what} carries {fingerprint:?}, which is not a study fingerprint: the folder was \
             edited or written by something else; choose another --out"
        ))),
    }
}
