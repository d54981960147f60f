//! Paths: straights and curves with clothoid transitions, and their signed curvature.
//!
//! A path is a chain of pieces along which the signed curvature `kappa(s)` (1/m, positive in a
//! left turn) is linear in the distance `s`: zero on a straight, `±1/R` on a constant-radius
//! arc, and a linear ramp on a clothoid transition. A curve is
//!
//! ```text
//! transition in (kappa 0 -> ±1/R, length Lt_in) | arc (±1/R, length L) | transition out (±1/R -> 0, Lt_out)
//! ```
//!
//! and turns the heading by `(Lt_in/2 + L + Lt_out/2) / R` (a clothoid of length `Lt` into
//! radius `R` turns by `Lt/(2R)`). A curve is given either by its constant-radius arc length
//! `L` (the transitions come on top of it) or by its total deflection angle, from which
//! `L = theta R - (Lt_in + Lt_out)/2` (an error when that is negative). A transition length is
//! metres, `0` (a curvature step) or `"auto"` = `v^3/(C R)` with `C = 0.5 m/s^3`
//! ([`COMFORT_JERK`]) and `v` the manoeuvre's reference speed.
//!
//! # The built-in `paper-583m` road
//!
//! The paper drives a 583 m winding road with four curves, the 2nd and 3rd turning opposite
//! ways, in about 70 s at 30 km/h (its constant-speed case is 30.64 km/h = 8.511 m/s,
//! 583 m / 8.511 m/s = 68.5 s); it names turns of 287 m and 325 m radius, but not the exact
//! layout. The built-in road is a documented approximation chosen to respect every one of
//! those facts and nothing more:
//!
//! | # | piece                        | radius | direction | length |
//! |---|------------------------------|--------|-----------|--------|
//! |   | straight                     |        |           | 30 m   |
//! | 1 | curve: 15 m + 70 m arc + 15 m | 325 m  | left      | 100 m  |
//! |   | straight                     |        |           | 40 m   |
//! | 2 | curve: 15 m + 70 m arc + 15 m | 287 m  | left      | 100 m  |
//! |   | straight                     |        |           | 33 m   |
//! | 3 | curve: 15 m + 70 m arc + 15 m | 287 m  | right     | 100 m  |
//! |   | straight                     |        |           | 40 m   |
//! | 4 | curve: 15 m + 70 m arc + 15 m | 325 m  | right     | 100 m  |
//! |   | straight                     |        |           | 40 m   |
//!
//! Total 583 m. The two radii the paper names are both used, the larger one at the outer
//! curves; curves 1-2 turn left and 3-4 right, so the single reversal of direction is between
//! the 2nd and 3rd curve (an S-bend in the middle), which is the one ordering fact the paper
//! gives. The transitions are a fixed 15 m (not `auto`) so that the geometry — and hence the
//! 583 m total — does not depend on the driven speed; 15 m is longer than `auto` would give at
//! 30 km/h (about 4 m), i.e. a gentle road. Heading changes are 0.26 rad (15°) for the
//! 325 m curves and 0.30 rad (17°) for the 287 m curves.
//!
//! Because the study also examines radii ten times smaller, the radii are scalable: a winding
//! road's `radius_scale` multiplies every curve radius while keeping every length (so the road
//! stays 583 m long and only the heading changes grow), and `paper-583m-tight` is the same road
//! with `radius_scale = 0.1` (28.7 m and 32.5 m, heading changes of 150° and 170°). Roads of
//! any other shape are given inline as segments.

use serde::{Deserialize, Serialize};

use crate::error::{SamplerError, non_negative, positive};

/// Comfort value `C` of the automatic transition length `v^3/(C R)`, m/s^3.
pub const COMFORT_JERK: f64 = 0.5;

/// Name of the built-in approximation of the paper's winding road.
pub const PAPER_583M: &str = "paper-583m";
/// The same road with every radius ten times smaller.
pub const PAPER_583M_TIGHT: &str = "paper-583m-tight";

/// Turn direction of a curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Counter-clockwise seen from above: positive curvature.
    #[default]
    Left,
    /// Clockwise: negative curvature.
    Right,
}

impl Direction {
    /// +1 for left, -1 for right.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Left => 1.0,
            Direction::Right => -1.0,
        }
    }
}

/// A transition length as written in a study: metres or `"auto"`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum TransitionSpec {
    /// Fixed length in metres (`0` = curvature step).
    Metres(f64),
    /// A word; only `"auto"` is accepted (checked when the path is built).
    Word(String),
}

impl Default for TransitionSpec {
    fn default() -> Self {
        TransitionSpec::Word("auto".into())
    }
}

impl std::fmt::Display for TransitionSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TransitionSpec::Metres(m) => write!(f, "{m}"),
            TransitionSpec::Word(w) => write!(f, "{w:?}"),
        }
    }
}

impl TransitionSpec {
    /// The length in metres for a curve of radius `radius` driven at `speed`; `key` (the study
    /// key, for an error) is formatted only for the error.
    pub fn resolve(
        &self,
        key: impl std::fmt::Display,
        radius: f64,
        speed: f64,
    ) -> Result<f64, SamplerError> {
        match self {
            TransitionSpec::Metres(m) => non_negative(key, *m, "metres (or \"auto\")"),
            TransitionSpec::Word(w) if w == "auto" => {
                let l = speed.powi(3) / (COMFORT_JERK * radius);
                if l.is_finite() {
                    Ok(l)
                } else {
                    Err(SamplerError::invalid(
                        key.to_string(),
                        self,
                        "a length that \"auto\" can compute (positive speed and radius)",
                    ))
                }
            }
            TransitionSpec::Word(_) => Err(SamplerError::invalid(
                key.to_string(),
                self,
                "a non-negative number of metres or \"auto\"",
            )),
        }
    }
}

/// One inline segment of a road, as written in a study:
/// `{ straight = 50.0 }` or
/// `{ radius = 287.0, direction = "left", angle_deg = 60.0, transition = "auto" }`.
///
/// A curve takes exactly one of `arc_length` (m, the constant-radius part), `angle_deg` or
/// `angle` (rad, the total deflection including the transitions); `transition` sets both
/// transitions, `transition_in` / `transition_out` override one side. Default transition:
/// `"auto"`; default direction: left.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Length of a straight, m.
    pub straight: Option<f64>,
    /// Radius of a curve, m.
    pub radius: Option<f64>,
    /// Turn direction of a curve.
    pub direction: Option<Direction>,
    /// Constant-radius arc length, m.
    pub arc_length: Option<f64>,
    /// Total deflection angle, degrees.
    pub angle_deg: Option<f64>,
    /// Total deflection angle, radians.
    pub angle: Option<f64>,
    /// Both transition lengths.
    pub transition: Option<TransitionSpec>,
    /// Entry transition length (overrides `transition`).
    pub transition_in: Option<TransitionSpec>,
    /// Exit transition length (overrides `transition`).
    pub transition_out: Option<TransitionSpec>,
}

impl SegmentSpec {
    /// A straight of `length` metres.
    pub fn straight(length: f64) -> Self {
        SegmentSpec {
            straight: Some(length),
            ..Default::default()
        }
    }

    /// A curve given by its constant-radius arc length and a fixed transition length.
    pub fn curve_arc(radius: f64, direction: Direction, arc_length: f64, transition: f64) -> Self {
        SegmentSpec {
            radius: Some(radius),
            direction: Some(direction),
            arc_length: Some(arc_length),
            transition: Some(TransitionSpec::Metres(transition)),
            ..Default::default()
        }
    }

    /// A curve given by its deflection angle (degrees) and a transition spec.
    pub fn curve_angle(
        radius: f64,
        direction: Direction,
        angle_deg: f64,
        transition: TransitionSpec,
    ) -> Self {
        SegmentSpec {
            radius: Some(radius),
            direction: Some(direction),
            angle_deg: Some(angle_deg),
            transition: Some(transition),
            ..Default::default()
        }
    }
}

/// The segments of a built-in road, or `None` for an unknown name.
pub fn builtin_road(name: &str) -> Option<(Vec<SegmentSpec>, f64)> {
    let scale = match name {
        PAPER_583M => 1.0,
        PAPER_583M_TIGHT => 0.1,
        _ => return None,
    };
    use Direction::{Left, Right};
    let segs = vec![
        SegmentSpec::straight(30.0),
        SegmentSpec::curve_arc(325.0, Left, 70.0, 15.0),
        SegmentSpec::straight(40.0),
        SegmentSpec::curve_arc(287.0, Left, 70.0, 15.0),
        SegmentSpec::straight(33.0),
        SegmentSpec::curve_arc(287.0, Right, 70.0, 15.0),
        SegmentSpec::straight(40.0),
        SegmentSpec::curve_arc(325.0, Right, 70.0, 15.0),
        SegmentSpec::straight(40.0),
    ];
    Some((segs, scale))
}

/// A piece of constant curvature slope: `kappa(s) = k0 + (k1 - k0) (s - s0) / len`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Piece {
    pub(crate) s0: f64,
    len: f64,
    pub(crate) k0: f64,
    pub(crate) k1: f64,
    /// `(k1 - k0) / len` (0 for a zero-length piece), so a look-up needs no division.
    pub(crate) slope: f64,
}

impl Piece {
    #[inline]
    pub(crate) fn end(&self) -> f64 {
        self.s0 + self.len
    }
    #[inline]
    fn kappa(&self, s: f64) -> f64 {
        // Exact end values, so that one-sided limits at a boundary are the pieces' own.
        if s >= self.end() {
            return self.k1;
        }
        if s <= self.s0 {
            return self.k0;
        }
        self.k0 + self.slope * (s - self.s0)
    }
}

/// One curve of a path, as built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveInfo {
    /// Distance where the entry transition starts, m.
    pub s_start: f64,
    /// Distance where the exit transition ends, m.
    pub s_end: f64,
    /// Radius, m.
    pub radius: f64,
    /// Turn direction.
    pub direction: Direction,
    /// Entry transition length, m.
    pub transition_in: f64,
    /// Constant-radius arc length, m.
    pub arc_length: f64,
    /// Exit transition length, m.
    pub transition_out: f64,
    /// Total (unsigned) deflection angle, rad.
    pub deflection: f64,
}

/// A validated path with O(1)-amortised curvature look-up along a forward-moving run.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    pieces: Vec<Piece>,
    length: f64,
    curves: Vec<CurveInfo>,
}

/// The study key of segment `index` of `key` (`key[index]`, or `key[index].field`): formatted
/// only for an error message, since a random design builds a road for every run.
#[derive(Clone, Copy)]
struct SegmentKey<'a> {
    key: &'a str,
    index: usize,
    field: &'static str,
}

impl std::fmt::Display for SegmentKey<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}[{}]", self.key, self.index)?;
        if !self.field.is_empty() {
            write!(f, ".{}", self.field)?;
        }
        Ok(())
    }
}

impl Path {
    /// Builds a path from segments. `key` is the study key the segments came from (for
    /// errors), `speed` the reference speed used by `"auto"` transitions and `radius_scale`
    /// multiplies every radius.
    pub fn from_segments(
        segments: &[SegmentSpec],
        speed: f64,
        radius_scale: f64,
        key: &str,
    ) -> Result<Path, SamplerError> {
        positive(
            format_args!("{key}.radius_scale"),
            radius_scale,
            "(a factor)",
        )?;
        let mut b = PathBuilder::default();
        for (i, seg) in segments.iter().enumerate() {
            // The segment's keys, formatted only for an error.
            let k = SegmentKey {
                key,
                index: i,
                field: "",
            };
            let at = |field| SegmentKey { field, ..k };
            match (seg.straight, seg.radius) {
                (Some(len), None) => {
                    let extra = [
                        ("direction", seg.direction.is_some()),
                        ("arc_length", seg.arc_length.is_some()),
                        ("angle_deg", seg.angle_deg.is_some()),
                        ("angle", seg.angle.is_some()),
                        ("transition", seg.transition.is_some()),
                        ("transition_in", seg.transition_in.is_some()),
                        ("transition_out", seg.transition_out.is_some()),
                    ];
                    if let Some((name, _)) = extra.iter().find(|(_, given)| *given) {
                        return Err(SamplerError::Conflict {
                            key: format!("{k}.straight"),
                            value: len.to_string(),
                            other: format!("{k}.{name} (a straight has only a length)"),
                        });
                    }
                    b.straight(positive(at("straight"), len, "metres")?);
                }
                (None, Some(r)) => {
                    let r = positive(at("radius"), r, "metres")? * radius_scale;
                    let dir = seg.direction.unwrap_or_default();
                    let default_t = seg.transition.clone().unwrap_or_default();
                    let t_in = seg.transition_in.as_ref().unwrap_or(&default_t);
                    let t_out = seg.transition_out.as_ref().unwrap_or(&default_t);
                    let key_in = at(if seg.transition_in.is_some() {
                        "transition_in"
                    } else {
                        "transition"
                    });
                    let key_out = at(if seg.transition_out.is_some() {
                        "transition_out"
                    } else {
                        "transition"
                    });
                    let lt_in = t_in.resolve(key_in, r, speed)?;
                    let lt_out = t_out.resolve(key_out, r, speed)?;
                    let arc = match (seg.arc_length, seg.angle_deg, seg.angle) {
                        (Some(l), None, None) => non_negative(at("arc_length"), l, "metres")?,
                        (None, Some(deg), None) => arc_from_angle(
                            at("angle_deg"),
                            deg,
                            deg.to_radians(),
                            r,
                            lt_in,
                            lt_out,
                        )?,
                        (None, None, Some(rad)) => {
                            arc_from_angle(at("angle"), rad, rad, r, lt_in, lt_out)?
                        }
                        (None, None, None) => {
                            return Err(SamplerError::missing(
                                format!("{k}.arc_length"),
                                "one of arc_length (m), angle_deg or angle (rad) for a curve",
                            ));
                        }
                        _ => {
                            return Err(SamplerError::Conflict {
                                key: format!("{k}.arc_length"),
                                value: "(one of arc_length, angle_deg, angle)".into(),
                                other: "another of them: give exactly one".into(),
                            });
                        }
                    };
                    if lt_in + arc + lt_out <= 0.0 {
                        return Err(SamplerError::invalid(
                            format!("{k}.arc_length"),
                            arc,
                            "a curve of positive total length",
                        ));
                    }
                    b.curve(r, dir, lt_in, arc, lt_out);
                }
                (Some(len), Some(r)) => {
                    return Err(SamplerError::Conflict {
                        key: format!("{k}.straight"),
                        value: len.to_string(),
                        other: format!("{k}.radius = {r} (a segment is a straight or a curve)"),
                    });
                }
                (None, None) => {
                    return Err(SamplerError::missing(
                        k.to_string(),
                        "a segment with either `straight = <m>` or `radius = <m>`",
                    ));
                }
            }
        }
        if b.s <= 0.0 {
            return Err(SamplerError::invalid(
                key,
                format!("{} segments of total length {} m", segments.len(), b.s),
                "a road of positive length",
            ));
        }
        Ok(Path {
            length: b.s,
            pieces: b.pieces,
            curves: b.curves,
        })
    }

    /// A brake-in-turn path: lead-in straight, entry transition, then a constant-radius arc of
    /// length `arc`.
    pub(crate) fn lead_in_turn(
        lead_in: f64,
        radius: f64,
        dir: Direction,
        transition: f64,
        arc: f64,
    ) -> Path {
        let mut b = PathBuilder::default();
        if lead_in > 0.0 {
            b.straight(lead_in);
        }
        b.curve(radius, dir, transition, arc, 0.0);
        Path {
            length: b.s,
            pieces: b.pieces,
            curves: b.curves,
        }
    }

    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The curves, in order.
    pub fn curves(&self) -> &[CurveInfo] {
        &self.curves
    }

    fn index_of(&self, s: f64) -> usize {
        // Right-continuous: a boundary belongs to the piece that starts there.
        let i = self.pieces.partition_point(|p| p.s0 <= s);
        i.saturating_sub(1)
    }

    /// Signed curvature at `s` (right limit at a piece boundary), 1/m. O(log n).
    pub fn kappa(&self, s: f64) -> f64 {
        self.pieces[self.index_of(s)].kappa(s)
    }

    /// Left limit of the signed curvature at `s`, 1/m.
    pub fn kappa_left(&self, s: f64) -> f64 {
        let i = self.pieces.partition_point(|p| p.s0 < s).saturating_sub(1);
        self.pieces[i].kappa(s)
    }

    /// Heading at `s` relative to the start, rad (exact integral of the curvature).
    pub fn heading(&self, s: f64) -> f64 {
        let mut h = 0.0;
        for p in &self.pieces {
            if s <= p.s0 {
                break;
            }
            let x = (s - p.s0).min(p.len);
            // Integral of a linear function over [0, x].
            h += p.k0 * x + (p.k1 - p.k0) * x * x / (2.0 * p.len);
        }
        h
    }

    /// The distances inside the path where the curvature kinks or jumps, with its left and
    /// right limits: `(s, kappa_before, kappa_after)`.
    pub fn kinks(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        // A boundary between two pieces on the same line (e.g. two straights) is no kink.
        self.pieces
            .windows(2)
            .filter(|w| {
                let slope = |p: &Piece| (p.k1 - p.k0) / p.len;
                w[0].k1 != w[1].k0 || slope(&w[0]) != slope(&w[1])
            })
            .map(|w| (w[1].s0, w[0].k1, w[1].k0))
    }

    /// A cursor for forward look-ups.
    pub fn cursor(&self) -> PathCursor<'_> {
        PathCursor { path: self, i: 0 }
    }
}

/// Curvature look-up that remembers where it was: O(1) amortised when `s` moves forward,
/// still correct (by walking back) if it does not.
#[derive(Debug, Clone)]
pub struct PathCursor<'a> {
    path: &'a Path,
    i: usize,
}

impl PathCursor<'_> {
    /// Signed curvature at `s` (right limit at a boundary), 1/m.
    #[inline]
    pub fn kappa(&mut self, s: f64) -> f64 {
        let p = &self.path.pieces;
        while self.i + 1 < p.len() && s >= p[self.i].end() {
            self.i += 1;
        }
        while self.i > 0 && s < p[self.i].s0 {
            self.i -= 1;
        }
        p[self.i].kappa(s)
    }

    /// The piece the cursor is on: its index, the piece, and the number of pieces.
    pub(crate) fn piece(&self) -> (usize, &Piece, usize) {
        let p = &self.path.pieces;
        (self.i, &p[self.i], p.len())
    }

    /// The length of the cursor's path, m.
    pub(crate) fn path_length(&self) -> f64 {
        self.path.length()
    }
}

fn arc_from_angle(
    key: impl std::fmt::Display,
    shown: f64,
    theta: f64,
    r: f64,
    lt_in: f64,
    lt_out: f64,
) -> Result<f64, SamplerError> {
    if !(theta.is_finite() && theta > 0.0) {
        return Err(SamplerError::invalid(
            key.to_string(),
            shown,
            "a positive deflection angle",
        ));
    }
    let arc = theta * r - 0.5 * (lt_in + lt_out);
    if arc < 0.0 {
        return Err(SamplerError::invalid(
            key.to_string(),
            shown,
            format!(
                "a deflection of at least the transitions' own {:.4} rad at this radius",
                0.5 * (lt_in + lt_out) / r
            ),
        ));
    }
    Ok(arc)
}

#[derive(Default)]
struct PathBuilder {
    pieces: Vec<Piece>,
    curves: Vec<CurveInfo>,
    s: f64,
}

impl PathBuilder {
    fn push(&mut self, len: f64, k0: f64, k1: f64) {
        if len > 0.0 {
            self.pieces.push(Piece {
                s0: self.s,
                len,
                k0,
                k1,
                slope: (k1 - k0) / len,
            });
            self.s += len;
        }
    }
    fn straight(&mut self, len: f64) {
        self.push(len, 0.0, 0.0);
    }
    fn curve(&mut self, r: f64, dir: Direction, lt_in: f64, arc: f64, lt_out: f64) {
        let k = dir.sign() / r;
        let s_start = self.s;
        self.push(lt_in, 0.0, k);
        self.push(arc, k, k);
        self.push(lt_out, k, 0.0);
        self.curves.push(CurveInfo {
            s_start,
            s_end: self.s,
            radius: r,
            direction: dir,
            transition_in: lt_in,
            arc_length: arc,
            transition_out: lt_out,
            deflection: (0.5 * lt_in + arc + 0.5 * lt_out) / r,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve_path(dir: Direction) -> Path {
        let segs = vec![
            SegmentSpec::straight(10.0),
            SegmentSpec::curve_angle(100.0, dir, 45.0, TransitionSpec::Metres(20.0)),
            SegmentSpec::straight(5.0),
        ];
        Path::from_segments(&segs, 10.0, 1.0, "maneuver.segments").unwrap()
    }

    #[test]
    fn curvature_is_continuous_through_transitions() {
        let p = curve_path(Direction::Left);
        let eps = 1e-9;
        for (s, before, after) in p.kinks() {
            assert_eq!(before, after, "jump at {s}");
            assert!((p.kappa(s - eps) - p.kappa(s + eps)).abs() < 1e-10);
        }
        // Sampled densely: no step bigger than slope * ds.
        let mut c = p.cursor();
        let ds = 0.01;
        let mut prev = c.kappa(0.0);
        let mut s = ds;
        while s < p.length() {
            let k = c.kappa(s);
            assert!((k - prev).abs() <= ds / (100.0 * 20.0) + 1e-15);
            prev = k;
            s += ds;
        }
    }

    #[test]
    fn heading_change_equals_deflection_and_length_adds_up() {
        let p = curve_path(Direction::Left);
        let c = p.curves()[0];
        let theta = 45f64.to_radians();
        assert!((c.deflection - theta).abs() < 1e-14);
        assert!((p.heading(p.length()) - theta).abs() < 1e-13);
        // Numerical integral of the cursor's curvature (Simpson, exact for linear pieces
        // between kinks up to the kink cells).
        let n = 200_000;
        let h = p.length() / n as f64;
        let mut cur = p.cursor();
        let mut sum = 0.0;
        for i in 0..=n {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            sum += w * cur.kappa(i as f64 * h);
        }
        assert!((sum * h / 3.0 - theta).abs() < 1e-8);
        let arc = theta * 100.0 - 20.0;
        assert!((p.length() - (10.0 + 20.0 + arc + 20.0 + 5.0)).abs() < 1e-12);
    }

    #[test]
    fn left_is_mirror_of_right() {
        let l = curve_path(Direction::Left);
        let r = curve_path(Direction::Right);
        assert_eq!(l.length(), r.length());
        for i in 0..=1000 {
            let s = l.length() * i as f64 / 1000.0;
            assert_eq!(l.kappa(s), -r.kappa(s));
            assert_eq!(l.heading(s), -r.heading(s));
        }
    }

    #[test]
    fn paper_road_geometry() {
        let (segs, scale) = builtin_road(PAPER_583M).unwrap();
        let p = Path::from_segments(&segs, 8.511, scale, "maneuver.road").unwrap();
        assert!((p.length() - 583.0).abs() < 1e-9);
        let signs: Vec<f64> = p.curves().iter().map(|c| c.direction.sign()).collect();
        assert_eq!(signs.len(), 4);
        assert_eq!(signs[1], -signs[2]);
        let radii: Vec<f64> = p.curves().iter().map(|c| c.radius).collect();
        assert!(radii.contains(&287.0) && radii.contains(&325.0));
        let (segs, scale) = builtin_road(PAPER_583M_TIGHT).unwrap();
        let t = Path::from_segments(&segs, 8.511, scale, "maneuver.road").unwrap();
        assert!((t.length() - 583.0).abs() < 1e-9);
        assert!((t.curves()[1].radius - 28.7).abs() < 1e-12);
    }

    #[test]
    fn auto_transition_and_cursor_agree_with_lookup() {
        let segs = vec![SegmentSpec::curve_angle(
            50.0,
            Direction::Right,
            90.0,
            TransitionSpec::default(),
        )];
        let p = Path::from_segments(&segs, 10.0, 1.0, "k").unwrap();
        let lt = 1000.0 / (0.5 * 50.0);
        assert!((p.curves()[0].transition_in - lt).abs() < 1e-12);
        let mut c = p.cursor();
        for i in 0..500 {
            let s = i as f64 * p.length() / 499.0;
            assert_eq!(c.kappa(s), p.kappa(s));
        }
        // Walking back still works.
        assert_eq!(c.kappa(1.0), p.kappa(1.0));
    }

    #[test]
    fn bad_segments_are_errors_naming_key_and_value() {
        let bad = [SegmentSpec::curve_arc(-5.0, Direction::Left, 10.0, 0.0)];
        let e = Path::from_segments(&bad, 10.0, 1.0, "maneuver.segments").unwrap_err();
        assert_eq!(
            e.to_string(),
            "maneuver.segments[0].radius = -5: expected a positive number of metres"
        );
        let e = Path::from_segments(&[], 10.0, 1.0, "maneuver.segments").unwrap_err();
        assert!(
            e.to_string()
                .contains("maneuver.segments = 0 segments of total length 0 m")
        );
        let bad = [SegmentSpec {
            radius: Some(10.0),
            angle_deg: Some(30.0),
            transition: Some(TransitionSpec::Word("fast".into())),
            ..Default::default()
        }];
        let e = Path::from_segments(&bad, 10.0, 1.0, "m").unwrap_err();
        assert!(e.to_string().contains("m[0].transition = \"fast\""), "{e}");
        let bad = [SegmentSpec::curve_angle(
            10.0,
            Direction::Left,
            1.0,
            TransitionSpec::Metres(20.0),
        )];
        let e = Path::from_segments(&bad, 10.0, 1.0, "m").unwrap_err();
        assert!(
            e.to_string().starts_with("m[0].angle_deg = 1: expected"),
            "{e}"
        );
    }
}
