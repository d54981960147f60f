//! Manoeuvres: study specs ("low", plain serde) validated into ready objects ("high") that
//! fill a run's [`InputBuffers`].
//!
//! # Study keys (`[maneuver]` table, deserialised into [`ManeuverSpec`])
//!
//! | key | kinds | meaning (default) |
//! |---|---|---|
//! | `kind` | all | `"brake-in-turn"`, `"winding-road"` or `"steady-state"` (required) |
//! | `road` | winding | built-in road name: `"paper-583m"`, `"paper-583m-tight"` (`paper-583m` when neither `road` nor `segments`) |
//! | `segments` | winding | inline road, a list of [`SegmentSpec`] |
//! | `radius_scale` | winding | multiplies every curve radius (1) |
//! | `mean_speed` / `mean_speed_kmh` | winding | constant or mean speed (30.64 km/h) |
//! | `speed_cov` | winding | COV of a random profile |
//! | `correlation_length` | winding | `l_c` of a random profile, m (50) |
//! | `v_min_fraction` | winding | floor of a random profile as a fraction of the mean (0.2) |
//! | `speed_profile` | winding | `"constant"`, `"random"` or `{ csv = ..., x = ..., x_units = ..., speed_units = ... }` (random when `speed_cov` is given, else constant) |
//! | `initial_speed` / `initial_speed_kmh` | brake | speed before braking (30 km/h) |
//! | `deceleration` | brake, steady | m/s^2: a step (3.5); a steady state's constant deceleration (0) |
//! | `radius` | brake | m (required) |
//! | `direction` | brake | `"left"` / `"right"` (left) |
//! | `lead_in` | brake | straight before the transition, m (20) |
//! | `transition` | brake | metres or `"auto"` = `v0^3/(C R)` (auto) |
//! | `brake_at` | brake | distance along the path, m, or `{ time = s }` (start of the constant-radius arc) |
//! | `duration` | brake | s (20) |
//!
//! A steady-state manoeuvre has no time history: its runs compute steady states (the static
//! rollover threshold under its deceleration), and it takes no key but `deceleration`.
//!
//! Keys of the other kind are errors. Numeric keys can also be set by a factor design through
//! [`ManeuverSpec::set_param`]; see [`ManeuverSpec::numeric_keys`].
//!
//! # Brake in turn
//!
//! Time starts at the beginning of the lead-in. The vehicle drives at `v0` until the braking
//! instant `t_b` (braking is ON at `t_b`: samples are right-continuous at jumps), then
//! decelerates at `d` until it stops at `t_b + v0/d`, after which `v = 0` and `a = 0` until
//! `duration`. `s`, `v` follow the closed form. The constant-radius arc is long enough for the
//! vehicle never to leave it. Breakpoints: roll at the ends of the transition (kinks, or the
//! curvature step when the transition is 0) and at `t_b` (kink of `v^2`); pitch at `t_b`
//! (`0 -> d`) and at the stop (`d -> 0`).
//!
//! # Winding road
//!
//! The path is driven with a speed profile from `t = 0` until the end of the road; samples at
//! `t_n = n dt` for all `t_n <= T_end`. For a constant speed `s = v t` exactly; for a profile in
//! distance the time is `t(s) = integral ds / v(s)` (5-point Gauss-Legendre per grid interval,
//! inverted by safeguarded Newton); for a trace in time `s(t)` is the closed-form integral of
//! the cubic. Breakpoints: roll at the path's curvature kinks, pitch at the profile's nodes
//! (where `a_pitch` kinks).

use std::path::Path as FsPath;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use slosh_core::batch::{lanes_compatible, run_batch_of};
use slosh_core::{Excitation, RunMetrics, SimError, Simulator};

use crate::error::{SamplerError, non_negative, positive};
use crate::inputs::InputBuffers;
pub use crate::march::LANES;
use crate::march::{march_and_simulate_lanes, march_distance_lanes};
use crate::path::{Direction, PAPER_583M, Path, SegmentSpec, TransitionSpec, builtin_road};
use crate::speed::{
    CsvTraceSpec, DEFAULT_CORRELATION_LENGTH, DEFAULT_V_MIN_FRACTION, ProfileStats, RandomProfile,
    SpeedProfile, SpeedProfileSpec, TraceAxis, read_trace,
};

mod brake;
mod inputs;
mod winding;
pub use brake::BrakeInTurn;
use inputs::with_drawn_profiles;
pub use inputs::{PathMetrics, SimulatedRun};
pub use winding::WindingRoad;

/// Largest magnitude of a manoeuvre's number (as of the plant's parameters).
pub const MAX_MAGNITUDE: f64 = 1e12;
/// Smallest magnitude of a manoeuvre's number other than 0.
pub const MIN_MAGNITUDE: f64 = 1e-12;

/// Default brake-in-turn initial speed (the paper's 30 km/h), m/s.
pub const DEFAULT_INITIAL_SPEED: f64 = 30.0 / 3.6;
/// Default deceleration (the paper's 3.5 m/s^2).
pub const DEFAULT_DECELERATION: f64 = 3.5;
/// Default lead-in straight, m.
pub const DEFAULT_LEAD_IN: f64 = 20.0;
/// Default brake-in-turn duration, s.
pub const DEFAULT_DURATION: f64 = 20.0;
/// Default winding-road speed (the paper's constant-speed case, 30.64 km/h), m/s.
pub const DEFAULT_MEAN_SPEED: f64 = 30.64 / 3.6;

/// The kind of a manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ManeuverKind {
    /// Constant deceleration on a constant-radius arc.
    BrakeInTurn,
    /// A road driven with a speed profile.
    WindingRoad,
    /// No time history: a constant deceleration and whatever lateral acceleration makes a
    /// wheel lift, the steady states of the static rollover threshold. A run computes the
    /// threshold, not a response ([`ManeuverSpec::steady_deceleration`]).
    SteadyState,
}

impl ManeuverKind {
    /// The kind as a study file names it (`brake-in-turn`, `winding-road`, `steady-state`).
    pub fn as_str(self) -> &'static str {
        match self {
            ManeuverKind::BrakeInTurn => "brake-in-turn",
            ManeuverKind::WindingRoad => "winding-road",
            ManeuverKind::SteadyState => "steady-state",
        }
    }
}

/// The largest steady deceleration of a steady-state manoeuvre, m/s^2 (1 g).
pub const MAX_STEADY_DECELERATION: f64 = 9.81;

/// `brake_at = <distance m>` or `brake_at = { time = <s> }`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum BrakeAtSpec {
    /// Distance along the path from the start of the lead-in, m.
    Distance(f64),
    /// Time from the start of the lead-in.
    Time(BrakeAtTime),
}

/// `{ time = <s> }`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BrakeAtTime {
    /// Time of braking onset, s.
    pub time: f64,
}

impl std::fmt::Display for BrakeAtSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BrakeAtSpec::Distance(d) => write!(f, "{d}"),
            BrakeAtSpec::Time(t) => write!(f, "{{ time = {} }}", t.time),
        }
    }
}

/// The `[maneuver]` table of a study, as written (see the module docs for the keys).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)] // each field is a study key documented in the module table
pub struct ManeuverSpec {
    pub kind: ManeuverKind,
    // winding-road
    pub road: Option<String>,
    pub segments: Option<Vec<SegmentSpec>>,
    pub radius_scale: Option<f64>,
    pub mean_speed: Option<f64>,
    pub mean_speed_kmh: Option<f64>,
    pub speed_cov: Option<f64>,
    pub correlation_length: Option<f64>,
    pub v_min_fraction: Option<f64>,
    pub speed_profile: Option<SpeedProfileSpec>,
    // brake-in-turn
    pub initial_speed: Option<f64>,
    pub initial_speed_kmh: Option<f64>,
    pub deceleration: Option<f64>,
    pub radius: Option<f64>,
    pub direction: Option<Direction>,
    pub lead_in: Option<f64>,
    pub transition: Option<TransitionSpec>,
    pub brake_at: Option<BrakeAtSpec>,
    pub duration: Option<f64>,
}

/// Every numeric key: the winding road's first, then the brake-in-turn's (the two
/// per-kind lists below are its halves).
const ALL_KEYS: &[&str] = &[
    "mean_speed",
    "mean_speed_kmh",
    "speed_cov",
    "correlation_length",
    "v_min_fraction",
    "radius_scale",
    "initial_speed",
    "initial_speed_kmh",
    "deceleration",
    "radius",
    "lead_in",
    "transition",
    "brake_at",
    "brake_at_time",
    "duration",
];
const WINDING_KEYS: &[&str] = ALL_KEYS.split_at(6).0;
const BRAKE_KEYS: &[&str] = ALL_KEYS.split_at(6).1;
const STEADY_KEYS: &[&str] = &["deceleration"];

fn show<T: std::fmt::Debug>(v: &T) -> String {
    format!("{v:?}")
}

impl ManeuverSpec {
    /// An empty spec of the given kind (every key at its default).
    pub fn new(kind: ManeuverKind) -> Self {
        ManeuverSpec {
            kind,
            road: None,
            segments: None,
            radius_scale: None,
            mean_speed: None,
            mean_speed_kmh: None,
            speed_cov: None,
            correlation_length: None,
            v_min_fraction: None,
            speed_profile: None,
            initial_speed: None,
            initial_speed_kmh: None,
            deceleration: None,
            radius: None,
            direction: None,
            lead_in: None,
            transition: None,
            brake_at: None,
            duration: None,
        }
    }

    /// Every numeric key of either kind that [`set_param`](Self::set_param) accepts
    /// (without the `maneuver.` prefix).
    pub fn numeric_keys() -> &'static [&'static str] {
        ALL_KEYS
    }

    /// The numeric keys of this spec's kind.
    pub fn numeric_keys_for_kind(&self) -> &'static [&'static str] {
        match self.kind {
            ManeuverKind::BrakeInTurn => BRAKE_KEYS,
            ManeuverKind::WindingRoad => WINDING_KEYS,
            ManeuverKind::SteadyState => STEADY_KEYS,
        }
    }

    /// The deceleration of a steady-state manoeuvre (`maneuver.deceleration`, default 0),
    /// validated: from 0 to [`MAX_STEADY_DECELERATION`] m/s^2, and no key of the other kinds.
    pub fn steady_deceleration(&self) -> Result<f64, SamplerError> {
        if self.kind != ManeuverKind::SteadyState {
            return Err(SamplerError::UnknownKey {
                key: "maneuver.kind".into(),
                value: self.kind.as_str().into(),
                hint: "; expected \"steady-state\"".into(),
            });
        }
        self.check_other_kinds_keys()?;
        self.check_magnitudes()?;
        let d = non_negative(
            "maneuver.deceleration",
            self.deceleration.unwrap_or(0.0),
            "m/s^2",
        )?;
        if d > MAX_STEADY_DECELERATION {
            return Err(SamplerError::InvalidValue {
                key: "maneuver.deceleration".into(),
                value: d.to_string(),
                expected: format!(
                    "a steady deceleration of at most {MAX_STEADY_DECELERATION} m/s^2 (1 g)"
                ),
            });
        }
        Ok(d)
    }

    /// Refuses a numeric key of magnitude above [`MAX_MAGNITUDE`], or other than 0 below
    /// [`MIN_MAGNITUDE`]: as the plant's parameters, products of them (a lateral
    /// acceleration `v^2 / R`, a distance over a speed) overflow or underflow past these.
    fn check_magnitudes(&self) -> Result<(), SamplerError> {
        let transition = match &self.transition {
            Some(TransitionSpec::Metres(m)) => Some(*m),
            _ => None,
        };
        let brake_at = match &self.brake_at {
            Some(BrakeAtSpec::Distance(d)) => Some(("brake_at", *d)),
            Some(BrakeAtSpec::Time(t)) => Some(("brake_at_time", t.time)),
            None => None,
        };
        let keys = [
            ("radius_scale", self.radius_scale),
            ("mean_speed", self.mean_speed),
            ("mean_speed_kmh", self.mean_speed_kmh),
            ("speed_cov", self.speed_cov),
            ("correlation_length", self.correlation_length),
            ("v_min_fraction", self.v_min_fraction),
            ("initial_speed", self.initial_speed),
            ("initial_speed_kmh", self.initial_speed_kmh),
            ("deceleration", self.deceleration),
            ("radius", self.radius),
            ("lead_in", self.lead_in),
            ("transition", transition),
            ("duration", self.duration),
        ];
        for (key, value) in keys.into_iter().chain(brake_at.map(|(k, v)| (k, Some(v)))) {
            let Some(v) = value else { continue };
            let a = v.abs();
            if a.is_finite() && (a > MAX_MAGNITUDE || (a != 0.0 && a < MIN_MAGNITUDE)) {
                return Err(SamplerError::invalid(
                    format!("maneuver.{key}"),
                    format!("{v:e}"),
                    "a magnitude from 1e-12 to 1e12, if not 0 (beyond it the run's products \
                     overflow or underflow)",
                ));
            }
        }
        Ok(())
    }

    /// Whether [`set_param`](Self::set_param) accepts `key` (with or without `maneuver.`).
    pub fn accepts_param(&self, key: &str) -> bool {
        let k = key.strip_prefix("maneuver.").unwrap_or(key);
        self.numeric_keys_for_kind().contains(&k)
    }

    /// Sets a numeric key (as a factor design does). `key` may carry the `maneuver.` prefix.
    /// Setting a speed clears its `_kmh` twin and vice versa; `transition` sets metres,
    /// `brake_at` a distance and `brake_at_time` a time. Ranges are checked by
    /// [`build`](Self::build).
    pub fn set_param(&mut self, key: &str, value: f64) -> Result<(), SamplerError> {
        let k = key.strip_prefix("maneuver.").unwrap_or(key);
        if !self.accepts_param(k) {
            return Err(SamplerError::UnknownKey {
                key: format!("maneuver.{k}"),
                value: value.to_string(),
                hint: format!(
                    "; the numeric keys of a {} manoeuvre are {}",
                    self.kind.as_str(),
                    self.numeric_keys_for_kind().join(", ")
                ),
            });
        }
        let v = Some(value);
        match k {
            "mean_speed" => (self.mean_speed, self.mean_speed_kmh) = (v, None),
            "mean_speed_kmh" => (self.mean_speed, self.mean_speed_kmh) = (None, v),
            "speed_cov" => self.speed_cov = v,
            "correlation_length" => self.correlation_length = v,
            "v_min_fraction" => self.v_min_fraction = v,
            "radius_scale" => self.radius_scale = v,
            "initial_speed" => (self.initial_speed, self.initial_speed_kmh) = (v, None),
            "initial_speed_kmh" => (self.initial_speed, self.initial_speed_kmh) = (None, v),
            "deceleration" => self.deceleration = v,
            "radius" => self.radius = v,
            "lead_in" => self.lead_in = v,
            "transition" => self.transition = Some(TransitionSpec::Metres(value)),
            "brake_at" => self.brake_at = Some(BrakeAtSpec::Distance(value)),
            "brake_at_time" => self.brake_at = Some(BrakeAtSpec::Time(BrakeAtTime { time: value })),
            "duration" => self.duration = v,
            _ => unreachable!("accepts_param listed {k}"),
        }
        Ok(())
    }

    /// Validates the spec; CSV traces are read relative to the current directory.
    pub fn build(&self) -> Result<Maneuver, SamplerError> {
        self.build_in(FsPath::new("."))
    }

    /// Validates the spec; CSV traces are read relative to `base_dir` (the study's folder).
    pub fn build_in(&self, base_dir: &FsPath) -> Result<Maneuver, SamplerError> {
        self.check_magnitudes()?;
        // Only the other kind's keys matter here: this kind's are checked when built. (Their
        // values are formatted only for the error: a random design builds a manoeuvre per
        // run.)
        let winding = [
            ("road", self.road.is_some()),
            ("segments", self.segments.is_some()),
            ("radius_scale", self.radius_scale.is_some()),
            ("mean_speed", self.mean_speed.is_some()),
            ("mean_speed_kmh", self.mean_speed_kmh.is_some()),
            ("speed_cov", self.speed_cov.is_some()),
            ("correlation_length", self.correlation_length.is_some()),
            ("v_min_fraction", self.v_min_fraction.is_some()),
            ("speed_profile", self.speed_profile.is_some()),
        ];
        let brake = [
            ("initial_speed", self.initial_speed.is_some()),
            ("initial_speed_kmh", self.initial_speed_kmh.is_some()),
            ("deceleration", self.deceleration.is_some()),
            ("radius", self.radius.is_some()),
            ("direction", self.direction.is_some()),
            ("lead_in", self.lead_in.is_some()),
            ("transition", self.transition.is_some()),
            ("brake_at", self.brake_at.is_some()),
            ("duration", self.duration.is_some()),
        ];
        let steady: Vec<(&str, bool)> = winding
            .iter()
            .chain(&brake)
            .filter(|(k, _)| *k != "deceleration")
            .copied()
            .collect();
        let other: &[(&str, bool)] = match self.kind {
            ManeuverKind::BrakeInTurn => &winding,
            ManeuverKind::WindingRoad => &brake,
            ManeuverKind::SteadyState => &steady,
        };
        if let Some((k, _)) = other.iter().find(|(_, set)| *set) {
            return Err(SamplerError::UnknownKey {
                key: format!("maneuver.{k}"),
                value: self.shown_value(k),
                hint: format!("; not a key of a {} manoeuvre", self.kind.as_str()),
            });
        }
        match self.kind {
            ManeuverKind::BrakeInTurn => self.build_brake().map(Maneuver::BrakeInTurn),
            ManeuverKind::WindingRoad => self.build_winding(base_dir).map(Maneuver::WindingRoad),
            ManeuverKind::SteadyState => Err(SamplerError::UnknownKey {
                key: "maneuver.kind".into(),
                value: "steady-state".into(),
                hint: "; a steady-state manoeuvre has no time history to build (its runs \
                       compute steady states)"
                    .into(),
            }),
        }
    }

    /// Refuses keys that belong to another kind than this spec's.
    fn check_other_kinds_keys(&self) -> Result<(), SamplerError> {
        match self.build_in(FsPath::new(".")) {
            Err(e @ SamplerError::UnknownKey { .. }) if !matches!(&e, SamplerError::UnknownKey { key, .. } if key == "maneuver.kind") => {
                Err(e)
            }
            _ => Ok(()),
        }
    }

    /// The value of the set key `key`, as an error shows it.
    fn shown_value(&self, key: &str) -> String {
        let number = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
        match key {
            "road" => self.road.as_ref().map(show).unwrap_or_default(),
            "segments" => self
                .segments
                .as_ref()
                .map(|s| format!("[{} segments]", s.len()))
                .unwrap_or_default(),
            "radius_scale" => number(self.radius_scale),
            "mean_speed" => number(self.mean_speed),
            "mean_speed_kmh" => number(self.mean_speed_kmh),
            "speed_cov" => number(self.speed_cov),
            "correlation_length" => number(self.correlation_length),
            "v_min_fraction" => number(self.v_min_fraction),
            "speed_profile" => self.speed_profile.as_ref().map(show).unwrap_or_default(),
            "initial_speed" => number(self.initial_speed),
            "initial_speed_kmh" => number(self.initial_speed_kmh),
            "deceleration" => number(self.deceleration),
            "radius" => number(self.radius),
            "direction" => self.direction.as_ref().map(show).unwrap_or_default(),
            "lead_in" => number(self.lead_in),
            "transition" => self
                .transition
                .as_ref()
                .map(|t| t.to_string())
                .unwrap_or_default(),
            "brake_at" => self
                .brake_at
                .as_ref()
                .map(|b| b.to_string())
                .unwrap_or_default(),
            "duration" => number(self.duration),
            _ => String::new(),
        }
    }

    /// A number that grows with how long a run of this manoeuvre lasts, found without
    /// building it: a brake-in-turn run's duration, s, or `(1 + cov^2) / v` for a winding
    /// road at mean speed `v` with a speed COV `cov` (s/m: for one road, about proportional
    /// to the run's length). Runs of similar lengths fill the SIMD lanes best, since the
    /// lanes of a batch step together only as far as its shortest run; a random design's
    /// runs are grouped by this key. Speeds given by a trace or not valid give 0 (the run
    /// fails on its own if the spec is not valid).
    pub fn length_key(&self) -> f64 {
        match self.kind {
            ManeuverKind::SteadyState => 0.0,
            ManeuverKind::BrakeInTurn => self.duration.unwrap_or(DEFAULT_DURATION),
            ManeuverKind::WindingRoad => {
                let speed = match (self.mean_speed, self.mean_speed_kmh) {
                    (Some(v), None) => v,
                    (None, Some(v)) => v / 3.6,
                    (None, None) => DEFAULT_MEAN_SPEED,
                    (Some(_), Some(_)) => return 0.0,
                };
                // A random profile is standardised to its mean speed and COV, so its run
                // lasts `integral ds / v`, about `(L / v) (1 + cov^2)` (the mean of
                // `1 / (1 + cov z)` over a standardised `z`): the COV matters as much as a
                // few per cent of mean speed.
                let cov = self.speed_cov.filter(|c| c.is_finite()).unwrap_or(0.0);
                if speed > 0.0 && self.speed_profile.is_none() {
                    cov.mul_add(cov, 1.0) / speed
                } else {
                    0.0
                }
            }
        }
    }

    fn build_brake(&self) -> Result<BrakeInTurn, SamplerError> {
        let v0 = speed_key(
            "maneuver.initial_speed",
            self.initial_speed,
            self.initial_speed_kmh,
            DEFAULT_INITIAL_SPEED,
        )?;
        let d = non_negative(
            "maneuver.deceleration",
            self.deceleration.unwrap_or(DEFAULT_DECELERATION),
            "m/s^2",
        )?;
        let radius = match self.radius {
            Some(r) => positive("maneuver.radius", r, "metres")?,
            None => {
                return Err(SamplerError::missing(
                    "maneuver.radius",
                    "the radius of the turn, a positive number of metres",
                ));
            }
        };
        let direction = self.direction.unwrap_or_default();
        let lead_in = non_negative(
            "maneuver.lead_in",
            self.lead_in.unwrap_or(DEFAULT_LEAD_IN),
            "metres",
        )?;
        let transition = self.transition.clone().unwrap_or_default().resolve(
            "maneuver.transition",
            radius,
            v0,
        )?;
        let duration = positive(
            "maneuver.duration",
            self.duration.unwrap_or(DEFAULT_DURATION),
            "seconds",
        )?;
        let (brake_distance, brake_time) = match self.brake_at {
            None => {
                let s = lead_in + transition;
                (s, s / v0)
            }
            Some(BrakeAtSpec::Distance(s)) => {
                let s = non_negative("maneuver.brake_at", s, "metres along the path")?;
                (s, s / v0)
            }
            Some(BrakeAtSpec::Time(BrakeAtTime { time })) => {
                let t = non_negative("maneuver.brake_at.time", time, "seconds")?;
                (v0 * t, t)
            }
        };
        // Long enough that the vehicle never leaves the arc within the run.
        let arc = v0 * duration + 1.0;
        let path = Path::lead_in_turn(lead_in, radius, direction, transition, arc);
        Ok(BrakeInTurn {
            initial_speed: v0,
            deceleration: d,
            radius,
            direction,
            lead_in,
            transition,
            brake_distance,
            brake_time,
            duration,
            path,
        })
    }

    fn build_winding(&self, base_dir: &FsPath) -> Result<WindingRoad, SamplerError> {
        let profile_name = match &self.speed_profile {
            None if self.speed_cov.is_some() => Some("random"),
            None => Some("constant"),
            Some(SpeedProfileSpec::Name(n)) if n == "constant" || n == "random" => Some(n.as_str()),
            Some(SpeedProfileSpec::Name(n)) => {
                return Err(SamplerError::invalid(
                    "maneuver.speed_profile",
                    format!("{n:?}"),
                    "\"constant\", \"random\" or { csv = \"file.csv\", ... }",
                ));
            }
            Some(SpeedProfileSpec::Csv(_)) => None,
        };
        let forbid = |keys: &[(&str, Option<f64>)], why: &str| -> Result<(), SamplerError> {
            if let Some((k, Some(v))) = keys.iter().find(|(_, v)| v.is_some()) {
                return Err(SamplerError::Conflict {
                    key: format!("maneuver.{k}"),
                    value: v.to_string(),
                    other: format!("maneuver.speed_profile = {why}"),
                });
            }
            Ok(())
        };
        let random_keys = [
            ("speed_cov", self.speed_cov),
            ("correlation_length", self.correlation_length),
            ("v_min_fraction", self.v_min_fraction),
        ];
        let profile = match profile_name {
            Some("constant") => {
                forbid(&random_keys, "\"constant\" (only random profiles take it)")?;
                SpeedProfile::Constant(speed_key(
                    "maneuver.mean_speed",
                    self.mean_speed,
                    self.mean_speed_kmh,
                    DEFAULT_MEAN_SPEED,
                )?)
            }
            Some(_) => {
                let mean = speed_key(
                    "maneuver.mean_speed",
                    self.mean_speed,
                    self.mean_speed_kmh,
                    DEFAULT_MEAN_SPEED,
                )?;
                let cov = match self.speed_cov {
                    Some(c) if c.is_finite() && c >= 0.0 => c,
                    Some(c) => {
                        return Err(SamplerError::invalid(
                            "maneuver.speed_cov",
                            c,
                            "a non-negative coefficient of variation",
                        ));
                    }
                    None => {
                        return Err(SamplerError::missing(
                            "maneuver.speed_cov",
                            "the coefficient of variation of a random speed profile",
                        ));
                    }
                };
                let lc = positive(
                    "maneuver.correlation_length",
                    self.correlation_length
                        .unwrap_or(DEFAULT_CORRELATION_LENGTH),
                    "metres",
                )?;
                let f = self.v_min_fraction.unwrap_or(DEFAULT_V_MIN_FRACTION);
                if !(f > 0.0 && f < 1.0) {
                    return Err(SamplerError::invalid(
                        "maneuver.v_min_fraction",
                        f,
                        "a fraction of the mean speed in (0, 1)",
                    ));
                }
                SpeedProfile::Random(RandomProfile {
                    mean,
                    cov,
                    correlation_length: lc,
                    v_min_fraction: f,
                })
            }
            None => {
                let Some(SpeedProfileSpec::Csv(csv)) = &self.speed_profile else {
                    unreachable!("only a CSV spec has no name")
                };
                let mut k = random_keys.to_vec();
                k.push(("mean_speed", self.mean_speed));
                k.push(("mean_speed_kmh", self.mean_speed_kmh));
                forbid(&k, "a recorded trace (the trace gives the speed)")?;
                trace_profile(csv, base_dir)?
            }
        };
        let (segments, scale, key) = match (&self.road, &self.segments) {
            (Some(name), None) => match builtin_road(name) {
                Some((s, scale)) => (s, scale, "maneuver.road"),
                None => {
                    return Err(SamplerError::invalid(
                        "maneuver.road",
                        format!("{name:?}"),
                        format!(
                            "a built-in road (\"{PAPER_583M}\", \"paper-583m-tight\") or inline `segments`"
                        ),
                    ));
                }
            },
            (None, Some(s)) => (s.clone(), 1.0, "maneuver.segments"),
            (None, None) => {
                let (s, scale) = builtin_road(PAPER_583M).expect("built-in road");
                (s, scale, "maneuver.road")
            }
            (Some(name), Some(_)) => {
                return Err(SamplerError::Conflict {
                    key: "maneuver.road".into(),
                    value: format!("{name:?}"),
                    other: "maneuver.segments (give a built-in road or inline segments)".into(),
                });
            }
        };
        let user_scale = self.radius_scale.unwrap_or(1.0);
        positive("maneuver.radius_scale", user_scale, "(a factor)")?;
        let path = Path::from_segments(
            &segments,
            profile.reference_speed(),
            scale * user_scale,
            key,
        )?;
        if let SpeedProfile::DistanceTrace(h) = &profile {
            let (first, last) = (h.x[0], *h.x.last().expect("two nodes"));
            if first > 0.0 || last < path.length() {
                return Err(SamplerError::invalid(
                    "maneuver.speed_profile",
                    format!("a distance trace over [{first}, {last}] m"),
                    format!("a trace covering the whole road, [0, {}] m", path.length()),
                ));
            }
        }
        if let SpeedProfile::TimeTrace(h) = &profile {
            let total: f64 = (0..h.x.len() - 1)
                .map(|i| h.integral_on(i, h.x[i + 1]))
                .sum();
            if total < path.length() {
                return Err(SamplerError::invalid(
                    "maneuver.speed_profile",
                    format!("a time trace covering {total} m"),
                    format!(
                        "a trace that reaches the end of the road at {} m",
                        path.length()
                    ),
                ));
            }
        }
        Ok(WindingRoad { path, profile })
    }
}

fn trace_profile(csv: &CsvTraceSpec, base_dir: &FsPath) -> Result<SpeedProfile, SamplerError> {
    let (axis, h) = read_trace(csv, base_dir)?;
    Ok(match axis {
        TraceAxis::Distance => SpeedProfile::DistanceTrace(h),
        TraceAxis::Time => SpeedProfile::TimeTrace(h),
    })
}

fn speed_key(
    key: &str,
    ms: Option<f64>,
    kmh: Option<f64>,
    default: f64,
) -> Result<f64, SamplerError> {
    match (ms, kmh) {
        (Some(v), None) => positive(key, v, "m/s"),
        (None, Some(v)) => Ok(positive(format_args!("{key}_kmh"), v, "km/h")? / 3.6),
        (None, None) => Ok(default),
        (Some(v), Some(_)) => Err(SamplerError::Conflict {
            key: key.into(),
            value: v.to_string(),
            other: format!("{key}_kmh (give one of the two)"),
        }),
    }
}

/// A validated manoeuvre.
#[derive(Debug, Clone, PartialEq)]
pub enum Maneuver {
    /// Braking in a turn.
    BrakeInTurn(BrakeInTurn),
    /// Driving a road with a speed profile.
    WindingRoad(WindingRoad),
}

impl Maneuver {
    /// Fills `out` with the run's inputs; draws from `rng` only for random speed profiles
    /// (with `speed_cov > 0`).
    pub fn generate(
        &self,
        dt: f64,
        rng: &mut ChaCha8Rng,
        out: &mut InputBuffers,
    ) -> Result<ProfileStats, SamplerError> {
        positive("dt", dt, "seconds")?;
        match self {
            Maneuver::BrakeInTurn(b) => Ok(b.generate(dt, out)),
            Maneuver::WindingRoad(w) => w.generate(dt, rng, out),
        }
    }

    /// Fills `outs[k]` with the inputs of a run drawn from `rngs[k]`, for up to [`LANES`]
    /// runs: each gets exactly what [`Maneuver::generate`] gives it, but the distance
    /// marches of random speed profiles run side by side in SIMD lanes (several times
    /// faster per run).
    pub fn generate_batch(
        &self,
        dt: f64,
        rngs: &mut [ChaCha8Rng],
        outs: &mut [InputBuffers],
    ) -> Vec<Result<ProfileStats, SamplerError>> {
        assert_eq!(rngs.len(), outs.len(), "one generator per run");
        let Some((path, r)) = self.marched_in_lanes(dt, outs.len()) else {
            return rngs
                .iter_mut()
                .zip(outs.iter_mut())
                .map(|(rng, out)| self.generate(dt, rng, out))
                .collect();
        };
        let roads = vec![(path, r); outs.len()];
        let (stats, ()) = with_drawn_profiles(&roads, rngs, outs, |_, paths, profiles, outs| {
            march_distance_lanes(paths, profiles, dt, outs)
        });
        stats
    }

    /// Generates and simulates runs, run `k` drawn from `rngs[k]` in the working buffers
    /// `outs[k]`: each result is exactly what [`Maneuver::generate`] (at the simulator's
    /// `dt`) and [`Simulator::run`] give it, but up to [`LANES`] random speed profiles are
    /// marched and simulated side by side in SIMD lanes, and their inputs are simulated as
    /// they are marched rather than written out first. Afterwards each buffer holds its
    /// run's distances `s` and breakpoints; its other samples are working space (use
    /// `generate` for a run's inputs).
    ///
    /// ```
    /// use slosh_core::{Cargo, Preset, Simulator, SolverSettings, TankerModel};
    /// use slosh_sampler::{InputBuffers, ManeuverKind, ManeuverSpec, PathMetrics, rng_from_seed};
    /// let (vehicle, tank) = Preset::PaperTable1.params();
    /// let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
    /// let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
    /// let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
    /// spec.set_param("speed_cov", 0.1)?;
    /// let road = spec.build()?;
    /// let mut rngs: Vec<_> = (1..=3).map(rng_from_seed).collect();
    /// let mut buffers = vec![InputBuffers::default(); 3];
    /// let batch = road.simulate_batch(&sim, &mut rngs, &mut buffers);
    /// // The first run again, on its own.
    /// let mut alone = InputBuffers::default();
    /// let stats = road.generate(0.005, &mut rng_from_seed(1), &mut alone)?;
    /// let metrics = sim.run(&alone.excitation(), &mut ()).unwrap();
    /// let first = batch[0].as_ref().unwrap();
    /// assert_eq!(first.stats, stats);
    /// assert_eq!(first.outcome.as_ref().unwrap(), &PathMetrics::locate(metrics, &alone));
    /// # Ok::<(), slosh_sampler::SamplerError>(())
    /// ```
    pub fn simulate_batch(
        &self,
        sim: &Simulator,
        rngs: &mut [ChaCha8Rng],
        outs: &mut [InputBuffers],
    ) -> Vec<Result<SimulatedRun, SamplerError>> {
        simulate_batch_of(&vec![(self, sim); outs.len()], rngs, outs)
    }

    /// The path and random profile of a winding road whose batches of `count` runs at
    /// `dt` are marched in lanes.
    fn marched_in_lanes(&self, dt: f64, count: usize) -> Option<(&Path, &RandomProfile)> {
        match self {
            Maneuver::WindingRoad(WindingRoad {
                path,
                profile: SpeedProfile::Random(r),
            }) if r.cov > 0.0 && dt.is_finite() && dt > 0.0 && count <= LANES => Some((path, r)),
            _ => None,
        }
    }

    /// The speed that `"auto"` transitions were computed with, m/s.
    pub fn reference_speed(&self) -> f64 {
        match self {
            Maneuver::BrakeInTurn(b) => b.initial_speed,
            Maneuver::WindingRoad(w) => w.profile.reference_speed(),
        }
    }

    /// The path driven.
    pub fn path(&self) -> &Path {
        match self {
            Maneuver::BrakeInTurn(b) => &b.path,
            Maneuver::WindingRoad(w) => &w.path,
        }
    }
}

/// Generates and simulates runs, run `k` with the manoeuvre and simulator `runs[k]`, drawn
/// from `rngs[k]` in the working buffers `outs[k]`: each result is exactly what
/// [`Maneuver::generate`] (at the simulator's `dt`) and [`Simulator::run`] give it. This is
/// [`Maneuver::simulate_batch`] for runs that do not share a manoeuvre or a plant, as in a
/// random design, where every run has its own: random speed profiles of winding roads, one
/// road or several, are marched and simulated side by side in SIMD lanes; the inputs of other
/// manoeuvres (braking in a turn, constant speeds, traces) are generated one by one and
/// simulated in lanes. Runs whose simulators cannot share lanes (another `dt` or scheme) run
/// one by one.
///
/// ```
/// use slosh_core::{Cargo, Preset, Simulator, SolverSettings, TankerModel};
/// use slosh_sampler::{
///     InputBuffers, ManeuverKind, ManeuverSpec, PathMetrics, rng_from_seed, simulate_batch_of,
/// };
/// let (vehicle, mut tank) = Preset::PaperTable1.params();
/// let mut runs = Vec::new();
/// for k in 0..3 {
///     // Each run its own fill and its own mean speed.
///     tank.fill = 0.4 + 0.1 * k as f64;
///     let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
///     let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
///     let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
///     spec.set_param("speed_cov", 0.1)?;
///     spec.set_param("mean_speed_kmh", 28.0 + 2.0 * k as f64)?;
///     runs.push((spec.build()?, sim));
/// }
/// let lanes: Vec<_> = runs.iter().map(|(m, s)| (m, s)).collect();
/// let mut rngs: Vec<_> = (1..=3).map(rng_from_seed).collect();
/// let mut buffers = vec![InputBuffers::default(); 3];
/// let batch = simulate_batch_of(&lanes, &mut rngs, &mut buffers);
/// // The last run again, on its own.
/// let (road, sim) = &runs[2];
/// let mut alone = InputBuffers::default();
/// let stats = road.generate(0.005, &mut rng_from_seed(3), &mut alone)?;
/// let metrics = sim.run(&alone.excitation(), &mut ()).unwrap();
/// let last = batch[2].as_ref().unwrap();
/// assert_eq!(last.stats, stats);
/// assert_eq!(last.outcome.as_ref().unwrap(), &PathMetrics::locate(metrics, &alone));
/// # Ok::<(), slosh_sampler::SamplerError>(())
/// ```
pub fn simulate_batch_of(
    runs: &[(&Maneuver, &Simulator)],
    rngs: &mut [ChaCha8Rng],
    outs: &mut [InputBuffers],
) -> Vec<Result<SimulatedRun, SamplerError>> {
    assert!(
        rngs.len() == outs.len() && runs.len() == outs.len(),
        "one manoeuvre, simulator and generator per run"
    );
    let sims: Vec<&Simulator> = runs.iter().map(|(_, sim)| *sim).collect();
    let marched: Option<Vec<(&Path, &RandomProfile)>> = lanes_compatible(&sims)
        .then(|| {
            runs.iter()
                .map(|(m, sim)| m.marched_in_lanes(sim.settings().dt, outs.len()))
                .collect()
        })
        .flatten();
    // Which runs' inputs were generated (`Ok` statistics), and their results in order.
    let (stats, results) = match marched {
        Some(roads) => with_drawn_profiles(&roads, rngs, outs, |drawn, paths, profiles, outs| {
            let lane_sims: Vec<&Simulator> = drawn.iter().map(|&k| sims[k]).collect();
            march_and_simulate_lanes(paths, profiles, &lane_sims, outs)
        }),
        None => {
            let stats: Vec<_> = rngs
                .iter_mut()
                .zip(outs.iter_mut())
                .zip(runs)
                .map(|((rng, out), (m, sim))| m.generate(sim.settings().dt, rng, out))
                .collect();
            let results = simulate_generated(&stats, outs, &sims);
            (stats, results)
        }
    };
    simulated_runs(stats, outs, results)
}

/// The results of the runs whose inputs were generated (`Ok` in `stats`) into `outs`, run `k`
/// by `sims[k]`, in order: simulated in SIMD lanes where the simulators can share them.
pub(crate) fn simulate_generated(
    stats: &[Result<ProfileStats, SamplerError>],
    outs: &[InputBuffers],
    sims: &[&Simulator],
) -> Vec<Result<RunMetrics, SimError>> {
    let (excitations, lane_sims): (Vec<Excitation<'_>>, Vec<&Simulator>) = outs
        .iter()
        .zip(stats)
        .zip(sims)
        .filter(|((_, st), _)| st.is_ok())
        .map(|((out, _), sim)| (out.excitation(), *sim))
        .unzip();
    run_batch_of(&lane_sims, &excitations)
}

/// Each run's statistics (its error if its inputs could not be generated) with its result
/// located on its path: `results` holds the results of the runs whose inputs were generated,
/// in order, and `outs` every run's buffers.
pub(crate) fn simulated_runs(
    stats: Vec<Result<ProfileStats, SamplerError>>,
    outs: &[InputBuffers],
    results: Vec<Result<RunMetrics, SimError>>,
) -> Vec<Result<SimulatedRun, SamplerError>> {
    let mut results = results.into_iter();
    stats
        .into_iter()
        .zip(outs)
        .map(|(stats, out)| {
            let stats = stats?;
            let outcome = results.next().expect("a result per generated run");
            Ok(SimulatedRun {
                stats,
                outcome: outcome.map(|m| PathMetrics::locate(m, out)),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests;
