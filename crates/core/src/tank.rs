//! From tank geometry to the equivalent slosh pendulum (paper eqs. 5 and 6).
//!
//! The liquid in a horizontal circular tank is replaced, in each plane, by a simple pendulum
//! whose natural frequency is that of the free surface's first sloshing mode. The frequency
//! comes from the rectangular-tank formula `2 L_f f = sqrt((g / kappa) tanh(kappa H))`,
//! `kappa = pi / L_f`, applied with an equivalent depth: in the roll plane the cross-section
//! is a circular segment (`L_f` = free-surface width, `H_e = A / L_f`), in the pitch plane the
//! longitudinal section is a rectangle (`L_f` = tank length, `H_e` = depth).

use crate::error::{ParamError, Plane, in_magnitude, in_open_unit, non_negative, positive, shown};
use crate::geometry::SectionShape;
use crate::modal::{EquivalentPlane, ModalError, ModalGeometry, fill_table};
use crate::segment::{angle_minus_sine, segment_angle};
use std::f64::consts::PI;

pub use crate::vehicle::GRAVITY;

/// The study key of compartment `i`'s fill (from 0): `tank.fill_1`, `tank.fill_2`, ...
pub fn fill_key(i: usize) -> String {
    format!("tank.fill_{}", i + 1)
}

/// Explicit values that replace the geometric ones (e.g. the paper's rounded Table 1).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LiquidOverrides {
    /// Liquid mass, kg.
    pub liquid_mass: Option<f64>,
    /// Depth of the liquid's centre of gravity below the free surface, m.
    pub cg_depth: Option<f64>,
    /// Roll-plane pendulum length, m.
    pub pendulum_length_roll: Option<f64>,
    /// Pitch-plane pendulum length, m.
    pub pendulum_length_pitch: Option<f64>,
}

/// How the liquid's motion is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum SloshModel {
    /// The paper's pendulum: the whole liquid mass on a pendulum from the equivalent
    /// rectangular tank (circular section only). Reproduces the paper.
    #[default]
    Paper,
    /// The tank's own first sloshing mode in each plane ([`crate::modal`]): a pendulum of
    /// the sloshing mass and a fixed mass. For new work.
    Modal,
    /// The liquid with the exact geometry of its compartments at any tilt
    /// ([`crate::geometry`], [`crate::statics`]): any section, a fill per compartment.
    Geometric,
}

impl SloshModel {
    /// The names accepted by [`SloshModel::from_name`].
    pub const NAMES: [&'static str; 3] = ["paper", "modal", "geometric"];

    /// `"paper"`, `"modal"` or `"geometric"`.
    pub fn as_str(self) -> &'static str {
        match self {
            SloshModel::Paper => "paper",
            SloshModel::Modal => "modal",
            SloshModel::Geometric => "geometric",
        }
    }

    /// Parses a model name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "paper" => Some(SloshModel::Paper),
            "modal" => Some(SloshModel::Modal),
            "geometric" => Some(SloshModel::Geometric),
            _ => None,
        }
    }
}

/// The most compartments a tank may be divided into.
pub const MAX_COMPARTMENTS: usize = 100;

/// A fill per compartment, from the front, when they differ; otherwise every compartment
/// holds [`TankParams::fill`]. Held inline (the tank stays `Copy`).
#[derive(Clone, Copy, PartialEq)]
pub struct CompartmentFills {
    values: [f64; MAX_COMPARTMENTS],
    /// Whether `values` hold the fills (else they follow `fill`).
    given: bool,
}

impl Default for CompartmentFills {
    fn default() -> Self {
        Self {
            values: [0.0; MAX_COMPARTMENTS],
            given: false,
        }
    }
}

impl std::fmt::Debug for CompartmentFills {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.given {
            let used = self
                .values
                .iter()
                .rposition(|v| *v != 0.0)
                .map_or(0, |i| i + 1);
            f.debug_list().entries(&self.values[..used]).finish()
        } else {
            f.write_str("(all at tank.fill)")
        }
    }
}

impl std::hash::Hash for CompartmentFills {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.given.hash(state);
        if self.given {
            for v in &self.values {
                v.to_bits().hash(state);
            }
        }
    }
}

/// A horizontal tank and its liquid.
///
/// | field | default | unit |
/// |---|---|---|
/// | `section` | a circle of 2.4 m | m |
/// | `length` | 6.6 | m |
/// | `center_height` (tank axis above the ground) | 2.2 | m |
/// | `density` | 1000 (water) | kg/m^3 |
/// | `fill` (volume fraction) | 0.5 | – |
/// | `slosh_damping_ratio` | 0.02 | – |
/// | `slosh_model` | `Paper` | – |
/// | `longitudinal_baffle` | `false` | – |
/// | `compartments` (equal, by transverse bulkheads) | 1 | – |
///
/// ```
/// use slosh_core::tank::{SloshModel, TankParams, GRAVITY};
/// use slosh_core::SectionShape;
/// let tank = TankParams {
///     slosh_model: SloshModel::Modal,
///     section: SectionShape::Ellipse { width: 2.6, height: 2.0 },
///     compartments: 2,
///     ..TankParams::default()
/// };
/// let p = tank.slosh(GRAVITY)?;
/// assert!(p.roll.sloshing_mass < p.liquid_mass && p.roll.fixed_mass > 0.0);
/// # Ok::<(), slosh_core::ParamError>(())
/// ```
#[derive(Clone, Copy, PartialEq)]
pub struct TankParams {
    /// The inner cross-section (a circle of diameter `D` in the paper).
    pub section: SectionShape,
    /// Inner length `l_t`, m.
    pub length: f64,
    /// Height of the tank's axis above the ground, m.
    pub center_height: f64,
    /// Liquid density, kg/m^3.
    pub density: f64,
    /// Volume fill fraction, strictly between 0 and 1.
    pub fill: f64,
    /// Damping ratio of the slosh mode, acting on the liquid's motion relative to the tank.
    pub slosh_damping_ratio: f64,
    /// Explicit values that replace the geometric ones (paper model only).
    pub overrides: LiquidOverrides,
    /// The slosh model.
    pub slosh_model: SloshModel,
    /// A full-height central longitudinal baffle (modal model only).
    pub longitudinal_baffle: bool,
    /// Number of equal compartments along the tank (modal and geometric models; at least 1).
    pub compartments: u32,
    /// A fill per compartment (geometric model), when they differ.
    pub fills: CompartmentFills,
}

/// As a derived `Debug` would print it, but with `fills` only when the compartments hold
/// fills of their own (a hundred numbers otherwise repeated in every message).
impl std::fmt::Debug for TankParams {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("TankParams");
        d.field("section", &self.section)
            .field("length", &self.length)
            .field("center_height", &self.center_height)
            .field("density", &self.density)
            .field("fill", &self.fill)
            .field("slosh_damping_ratio", &self.slosh_damping_ratio)
            .field("overrides", &self.overrides)
            .field("slosh_model", &self.slosh_model)
            .field("longitudinal_baffle", &self.longitudinal_baffle)
            .field("compartments", &self.compartments);
        if self.fills.given {
            d.field("fills", &self.fills);
        }
        d.finish()
    }
}

impl Default for TankParams {
    fn default() -> Self {
        Self {
            section: SectionShape::Circle { diameter: 2.4 },
            length: 6.6,
            center_height: 2.2,
            density: 1000.0,
            fill: 0.5,
            slosh_damping_ratio: 0.02,
            overrides: LiquidOverrides::default(),
            slosh_model: SloshModel::Paper,
            longitudinal_baffle: false,
            compartments: 1,
            fills: CompartmentFills::default(),
        }
    }
}

/// The slosh pendulum and liquid properties derived from a tank (after overrides).
///
/// `roll` and `pitch` give each plane's equivalent model (heights above the tank axis): in
/// the paper's model the sloshing mass is the liquid mass, the hinge `r_p` above the CG and
/// the fixed mass 0 (at the CG).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SloshParameters {
    /// The slosh model these come from.
    #[serde(serialize_with = "model_name")]
    pub model: SloshModel,
    /// Height of the tank section `H` (the diameter of a circle), m.
    pub section_height: f64,
    /// Roll-plane equivalent model.
    pub roll: EquivalentPlane,
    /// Pitch-plane equivalent model.
    pub pitch: EquivalentPlane,
    /// Liquid depth `h`, m.
    pub depth: f64,
    /// Free-surface width `L_f`, m.
    pub free_surface_width: f64,
    /// Cross-section area of the liquid, m^2.
    pub liquid_area: f64,
    /// Liquid mass `m_l`, kg.
    pub liquid_mass: f64,
    /// Depth of the liquid's centre of gravity below the free surface, m.
    pub cg_depth: f64,
    /// Height of the liquid's centre of gravity above the ground `h_l`, m.
    pub cg_height: f64,
    /// Roll-plane slosh frequency, Hz.
    pub roll_frequency: f64,
    /// Roll-plane pendulum length `r_p`, m.
    pub roll_pendulum_length: f64,
    /// Pitch-plane slosh frequency, Hz.
    pub pitch_frequency: f64,
    /// Pitch-plane pendulum length `r_p`, m.
    pub pitch_pendulum_length: f64,
}

fn model_name<S: serde::Serializer>(m: &SloshModel, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(m.as_str())
}

/// First-mode frequency (Hz) of a free surface of length `free_length` over depth `depth`.
pub fn rectangular_slosh_frequency(free_length: f64, depth: f64, gravity: f64) -> f64 {
    let kappa = PI / free_length;
    ((gravity / kappa) * (kappa * depth).tanh()).sqrt() / (2.0 * free_length)
}

/// Length of the simple pendulum with natural frequency `frequency` (Hz).
pub fn pendulum_length(frequency: f64, gravity: f64) -> f64 {
    gravity / (2.0 * PI * frequency).powi(2)
}

fn pendulum_frequency(length: f64, gravity: f64) -> f64 {
    (gravity / length).sqrt() / (2.0 * PI)
}

impl TankParams {
    /// Checks every field; the error names the parameter (`tank.<field>`).
    pub fn validate(&self) -> Result<(), ParamError> {
        let diameter = match self.section {
            SectionShape::Circle { diameter } => Some(diameter),
            SectionShape::Ellipse { .. } | SectionShape::Rectangle { .. } => None,
        };
        if let Some(d) = diameter {
            in_magnitude("tank.diameter", d)?;
        }
        for (field, value) in [
            ("tank.length", self.length),
            ("tank.center_height", self.center_height),
            ("tank.density", self.density),
            ("tank.fill", self.fill),
            ("tank.slosh_damping_ratio", self.slosh_damping_ratio),
        ] {
            in_magnitude(field, value)?;
        }
        if let Some(d) = diameter {
            positive("tank.diameter", d)?;
        }
        positive("tank.length", self.length)?;
        positive("tank.density", self.density)?;
        if self.slosh_model == SloshModel::Geometric {
            // An empty compartment (0) is a delivery's last state.
            if !(self.fill.is_finite() && (0.0..1.0).contains(&self.fill)) {
                return Err(ParamError::new(
                    "tank.fill",
                    self.fill,
                    "a number in [0, 1)",
                ));
            }
        } else {
            in_open_unit("tank.fill", self.fill)?;
        }
        non_negative("tank.slosh_damping_ratio", self.slosh_damping_ratio)?;
        if self.slosh_damping_ratio >= 1.0 {
            return Err(ParamError::new(
                "tank.slosh_damping_ratio",
                self.slosh_damping_ratio,
                "a damping ratio in [0, 1)",
            ));
        }
        let c = positive("tank.center_height", self.center_height)?;
        let half_height = self.section_size().1 / 2.0;
        if c < half_height {
            return Err(ParamError::new(
                "tank.center_height",
                c,
                format!(
                    "at least half the tank's section height ({half_height} m): the tank cannot \
                     reach below the ground"
                ),
            ));
        }
        let o = &self.overrides;
        for (field, v) in [
            ("tank.liquid_mass", o.liquid_mass),
            ("tank.pendulum_length_roll", o.pendulum_length_roll),
            ("tank.pendulum_length_pitch", o.pendulum_length_pitch),
        ] {
            if let Some(v) = v {
                positive(field, v)?;
                in_magnitude(field, v)?;
            }
        }
        if let Some(d) = o.cg_depth {
            non_negative("tank.cg_depth", d)?;
            in_magnitude("tank.cg_depth", d)?;
        }
        if self.compartments == 0 {
            return Err(ParamError::new(
                "tank.compartments",
                0.0,
                "at least 1 compartment",
            ));
        }
        if self.compartments as usize > MAX_COMPARTMENTS {
            return Err(ParamError::new(
                "tank.compartments",
                self.compartments as f64,
                format!("at most {MAX_COMPARTMENTS} compartments"),
            ));
        }
        if let SectionShape::Ellipse { width, height } | SectionShape::Rectangle { width, height } =
            self.section
        {
            positive("tank.width", width)?;
            positive("tank.height", height)?;
            in_magnitude("tank.width", width)?;
            in_magnitude("tank.height", height)?;
        }
        if self.fills.given {
            for i in 0..self.compartments as usize {
                let f = self.fills.values[i];
                if !(f.is_finite() && (0.0..1.0).contains(&f)) {
                    return Err(ParamError::new(fill_key(i), f, "a number in [0, 1)"));
                }
                in_magnitude(&fill_key(i), f)?;
            }
            if self.slosh_model != SloshModel::Geometric
                && let Some(i) = (1..self.compartments as usize)
                    .find(|&i| self.fills.values[i] != self.fills.values[0])
            {
                return Err(ParamError::new(
                    fill_key(i),
                    self.fills.values[i],
                    format!(
                        "the fill of the other compartments ({}) with the {} slosh model; \
                         unequal fills need the geometric model (tank.slosh_model = \
                         \"geometric\")",
                        self.fills.values[0],
                        self.slosh_model.as_str()
                    ),
                ));
            }
        }
        if let SectionShape::Rectangle { width, .. } = self.section
            && self.slosh_model != SloshModel::Geometric
        {
            return Err(ParamError::new(
                "tank.section",
                width,
                "the geometric slosh model (tank.slosh_model = \"geometric\") for a \
                 rectangular section",
            ));
        }
        match self.slosh_model {
            SloshModel::Paper => {
                let modal_only = "the modal slosh model (tank.slosh_model = \"modal\"): the \
                                  paper's pendulum is for one circular compartment";
                if let SectionShape::Ellipse { width, .. } = self.section {
                    return Err(ParamError::new("tank.section", width, modal_only));
                }
                if self.longitudinal_baffle {
                    return Err(ParamError::new("tank.longitudinal_baffle", 1.0, modal_only));
                }
                if self.compartments != 1 {
                    return Err(ParamError::new(
                        "tank.compartments",
                        self.compartments as f64,
                        format!("1 with the paper's model; more need {modal_only}"),
                    ));
                }
            }
            SloshModel::Modal | SloshModel::Geometric => {
                if self.slosh_model == SloshModel::Geometric && self.longitudinal_baffle {
                    return Err(ParamError::new(
                        "tank.longitudinal_baffle",
                        1.0,
                        "no longitudinal baffle with the geometric model (its compartments are \
                         transverse; use tank.slosh_model = \"modal\" for a baffle)",
                    ));
                }
                for (field, v) in [
                    ("tank.liquid_mass", o.liquid_mass),
                    ("tank.cg_depth", o.cg_depth),
                    ("tank.pendulum_length_roll", o.pendulum_length_roll),
                    ("tank.pendulum_length_pitch", o.pendulum_length_pitch),
                ] {
                    if let Some(v) = v {
                        return Err(ParamError::new(
                            field,
                            v,
                            format!(
                                "no override with the {} slosh model, which takes the \
                                 liquid's mass, centre of gravity and motion from the tank's \
                                 geometry (use tank.slosh_model = \"paper\" for explicit \
                                 values)",
                                self.slosh_model.as_str()
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Section width and height, m.
    pub fn section_size(&self) -> (f64, f64) {
        self.section.size()
    }

    /// The fill of compartment `i` (from the front, from 0).
    pub fn fill_of(&self, i: usize) -> f64 {
        if self.fills.given {
            self.fills.values[i]
        } else {
            self.fill
        }
    }

    /// Every compartment's fill, from the front.
    pub fn compartment_fills(&self) -> Vec<f64> {
        (0..self.compartments as usize)
            .map(|i| self.fill_of(i))
            .collect()
    }

    /// Whether the compartments hold fills of their own (set by [`Self::set_compartment_fill`]).
    pub fn has_compartment_fills(&self) -> bool {
        self.fills.given
    }

    /// Sets every compartment's fill.
    pub fn set_fill(&mut self, fill: f64) {
        self.fill = fill;
        self.fills = CompartmentFills::default();
    }

    /// Sets compartment `i`'s fill (from 0; below [`MAX_COMPARTMENTS`]); the others keep
    /// theirs.
    pub fn set_compartment_fill(&mut self, i: usize, fill: f64) {
        if !self.fills.given {
            self.fills.values = [self.fill; MAX_COMPARTMENTS];
            self.fills.given = true;
        }
        self.fills.values[i] = fill;
    }

    /// The modal model's geometry of this tank (section, baffle, compartment length).
    pub fn modal_geometry(&self) -> Result<ModalGeometry, ParamError> {
        let (width, height) = self.section_size();
        ModalGeometry::new(
            width,
            height,
            self.longitudinal_baffle,
            self.length / self.compartments as f64,
        )
    }

    fn modal_slosh(&self, gravity: f64) -> Result<SloshParameters, ParamError> {
        let geometry = self.modal_geometry()?;
        let modes = fill_table(&geometry)
            .and_then(|t| t.at(self.fill))
            .map_err(|e| match e {
                ModalError::Param(p) => p,
                // The modes are computed over a table of fills: a degenerate section fails at
                // one of its nodes, whatever the tank's own fill. The section is at fault then,
                // by its smaller side (the node's fill is not the user's).
                ModalError::NoMode { plane, fill } if fill != self.fill => {
                    let (width, height) = self.section_size();
                    let (field, value) = match self.section {
                        SectionShape::Circle { diameter } => ("tank.diameter", diameter),
                        SectionShape::Ellipse { .. } | SectionShape::Rectangle { .. }
                            if width < height =>
                        {
                            ("tank.width", width)
                        }
                        SectionShape::Ellipse { .. } | SectionShape::Rectangle { .. } => {
                            ("tank.height", height)
                        }
                    };
                    ParamError::new(
                        field,
                        value,
                        format!(
                            "a section whose sloshing modes can be computed: the {} m x {} m \
                             section has no first {plane} sloshing mode (too flat or too \
                             narrow for the modal model)",
                            shown(width),
                            shown(height)
                        ),
                    )
                }
                other => ParamError::new(
                    "tank.fill",
                    self.fill,
                    format!("a fill at which the section has sloshing modes ({other})"),
                ),
            })?;
        let liquid = &modes.liquid;
        let liquid_mass = self.density * liquid.area * self.length;
        let cg_height = self.center_height + liquid.cg_height;
        Ok(SloshParameters {
            model: SloshModel::Modal,
            section_height: geometry.height(),
            roll: modes.equivalent(Plane::Roll, liquid_mass),
            pitch: modes.equivalent(Plane::Pitch, liquid_mass),
            depth: liquid.depth,
            free_surface_width: liquid.free_surface_width,
            liquid_area: liquid.area,
            liquid_mass,
            cg_depth: liquid.surface_height - liquid.cg_height,
            cg_height,
            roll_frequency: modes.roll.frequency(gravity),
            roll_pendulum_length: modes.roll.pendulum_length(),
            pitch_frequency: modes.pitch.frequency(gravity),
            pitch_pendulum_length: modes.pitch.pendulum_length(),
        })
    }

    /// The slosh pendulum of this tank, with any overrides applied.
    ///
    /// ```
    /// use slosh_core::tank::{TankParams, GRAVITY};
    /// let p = TankParams::default().slosh(GRAVITY).unwrap();
    /// assert!((p.roll_frequency - 0.5238).abs() < 1e-4);
    /// assert!((p.pitch_pendulum_length - 4.0695).abs() < 1e-4);
    /// ```
    pub fn slosh(&self, gravity: f64) -> Result<SloshParameters, ParamError> {
        self.validate()?;
        positive("vehicle.gravity", gravity)?;
        if self.slosh_model == SloshModel::Geometric {
            return Err(ParamError::new(
                "tank.slosh_model",
                f64::NAN,
                "a pendulum model (\"paper\" or \"modal\"): the geometric liquid has no \
                 pendulum; its statics come from TankParams::geometric_tanker",
            ));
        }
        if self.slosh_model == SloshModel::Modal {
            return self.modal_slosh(gravity);
        }
        // The paper's pendulum is for a circle (`validate` refuses the other sections): its
        // height is the diameter.
        let diameter = self.section.size().1;
        let r = diameter / 2.0;
        let alpha = segment_angle(self.fill);
        let half = alpha / 2.0;
        let depth = if alpha < 1e-2 {
            // `1 - cos` cancels for a sliver; its half-angle form does not.
            2.0 * r * (half / 2.0).sin().powi(2)
        } else {
            r * (1.0 - half.cos())
        };
        let free_surface_width = 2.0 * r * half.sin();
        let liquid_area = r * r * angle_minus_sine(alpha) / 2.0;
        // Centroid of the segment below the tank's axis, minus the surface's offset from it.
        let geometric_cg_depth = if alpha < 1e-2 {
            // A sliver is a parabolic segment, its centroid 2/5 of its depth below the chord
            // (the difference below would cancel to nothing).
            0.4 * depth
        } else {
            let centroid_below_axis = 4.0 * r * half.sin().powi(3) / (3.0 * (alpha - alpha.sin()));
            centroid_below_axis - (r - depth)
        };

        let o = &self.overrides;
        let liquid_mass = o
            .liquid_mass
            .unwrap_or(self.density * liquid_area * self.length);
        let cg_depth = o.cg_depth.unwrap_or(geometric_cg_depth);
        let cg_height = self.center_height - r + depth - cg_depth;

        let (roll_frequency, roll_pendulum_length) = match o.pendulum_length_roll {
            Some(l) => (pendulum_frequency(l, gravity), l),
            None => {
                let f = rectangular_slosh_frequency(
                    free_surface_width,
                    liquid_area / free_surface_width,
                    gravity,
                );
                (f, pendulum_length(f, gravity))
            }
        };
        let (pitch_frequency, pitch_pendulum_length) = match o.pendulum_length_pitch {
            Some(l) => (pendulum_frequency(l, gravity), l),
            None => {
                let f = rectangular_slosh_frequency(self.length, depth, gravity);
                (f, pendulum_length(f, gravity))
            }
        };
        let paper = |pendulum_length: f64| EquivalentPlane {
            sloshing_mass: liquid_mass,
            pendulum_length,
            hinge_height: cg_height + pendulum_length - self.center_height,
            fixed_mass: 0.0,
            fixed_mass_height: cg_height - self.center_height,
        };
        Ok(SloshParameters {
            model: SloshModel::Paper,
            section_height: diameter,
            roll: paper(roll_pendulum_length),
            pitch: paper(pitch_pendulum_length),
            depth,
            free_surface_width,
            liquid_area,
            liquid_mass,
            cg_depth,
            cg_height,
            roll_frequency,
            roll_pendulum_length,
            pitch_frequency,
            pitch_pendulum_length,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    #[test]
    fn check_values_of_the_half_full_default_tank() {
        let p = TankParams::default().slosh(GRAVITY).unwrap();
        // Four significant digits, as docs/model.md lists them.
        assert!(
            close(p.roll_frequency, 0.5238, 1e-4),
            "{}",
            p.roll_frequency
        );
        assert!(close(p.roll_pendulum_length, 0.9055, 1e-4));
        assert!(
            close(p.pitch_frequency, 0.2471, 2e-4),
            "{}",
            p.pitch_frequency
        );
        assert!(close(p.pitch_pendulum_length, 4.0695, 1e-4));
        assert!(close(p.liquid_mass, 14929.0, 1e-4), "{}", p.liquid_mass);
        assert!(close(p.cg_depth, 0.5093, 1e-4));
        assert!(close(p.cg_height, 1.6907, 1e-4));
        assert!(close(p.depth, 1.2, 1e-12));
        assert!(close(p.free_surface_width, 2.4, 1e-12));
    }

    #[test]
    fn slivers_of_liquid_keep_their_centroid_inside_the_liquid() {
        // Below the smallest magnitude a fill is refused, by its key.
        for fill in [1e-300, 1e-30, 5e-324] {
            let tank = TankParams {
                fill,
                ..TankParams::default()
            };
            assert_eq!(tank.slosh(GRAVITY).unwrap_err().field, "tank.fill");
        }
        for fill in [1e-12, 1e-9, 2e-9, 1e-8, 1e-7] {
            let tank = TankParams {
                fill,
                ..TankParams::default()
            };
            let p = tank.slosh(GRAVITY).unwrap();
            assert!(
                p.cg_depth > 0.0 && p.cg_depth < p.depth,
                "fill {fill}: cg depth {} of depth {}",
                p.cg_depth,
                p.depth
            );
            // The area of the segment is the fill asked for.
            let r = tank.section.size().1 / 2.0;
            let alpha = segment_angle(fill);
            let area = r * r * angle_minus_sine(alpha) / 2.0;
            assert!(close(area / (PI * r * r), fill, 1e-9), "fill {fill}");
        }
    }

    #[test]
    fn half_full_segment_centroid_is_four_r_over_three_pi() {
        let p = TankParams::default().slosh(GRAVITY).unwrap();
        assert!(close(p.cg_depth, 4.0 * 1.2 / (3.0 * PI), 1e-12));
    }

    #[test]
    fn monotone_and_finite_over_fill() {
        let mut last: Option<SloshParameters> = None;
        for i in 1..=19 {
            let fill = 0.05 * i as f64;
            let t = TankParams {
                fill,
                ..TankParams::default()
            };
            let p = t.slosh(GRAVITY).unwrap();
            for v in [
                p.depth,
                p.liquid_mass,
                p.cg_depth,
                p.cg_height,
                p.roll_frequency,
                p.roll_pendulum_length,
                p.pitch_frequency,
                p.pitch_pendulum_length,
            ] {
                assert!(v.is_finite() && v > 0.0, "fill {fill}: {p:?}");
            }
            // Area matches the requested fill.
            assert!(close(p.liquid_area, fill * PI * 1.44, 1e-12));
            if let Some(q) = last {
                assert!(p.depth > q.depth);
                assert!(p.liquid_mass > q.liquid_mass);
                assert!(p.cg_height > q.cg_height, "liquid CG rises with fill");
                assert!(
                    p.pitch_frequency > q.pitch_frequency,
                    "deeper liquid, faster surge"
                );
                assert!(p.cg_depth > q.cg_depth, "deeper liquid, deeper centroid");
            }
            last = Some(p);
        }
    }

    #[test]
    fn roll_frequency_rises_with_fill_above_half() {
        // The free surface narrows above half fill while the liquid deepens.
        let f = |fill| {
            TankParams {
                fill,
                ..TankParams::default()
            }
            .slosh(GRAVITY)
            .unwrap()
            .roll_frequency
        };
        assert!(f(0.6) > f(0.5) && f(0.9) > f(0.6));
    }

    #[test]
    fn overrides_replace_geometry() {
        let t = TankParams {
            overrides: LiquidOverrides {
                liquid_mass: Some(15000.0),
                cg_depth: Some(0.5),
                pendulum_length_roll: Some(0.9),
                pendulum_length_pitch: Some(4.06),
            },
            ..TankParams::default()
        };
        let p = t.slosh(GRAVITY).unwrap();
        assert_eq!(p.liquid_mass, 15000.0);
        assert_eq!(p.cg_depth, 0.5);
        assert_eq!(p.roll_pendulum_length, 0.9);
        assert!(close(
            pendulum_length(p.roll_frequency, GRAVITY),
            0.9,
            1e-12
        ));
        assert!(close(p.cg_height, 1.7, 1e-12));
    }

    #[test]
    fn bad_fill_names_the_parameter() {
        for fill in [0.0, 1.0, -0.1, 1.5, f64::NAN, f64::INFINITY] {
            let e = TankParams {
                fill,
                ..TankParams::default()
            }
            .slosh(GRAVITY)
            .unwrap_err();
            assert_eq!(e.field, "tank.fill");
            assert!(e.to_string().contains("tank.fill"), "{e}");
        }
        let e = TankParams {
            section: SectionShape::Circle { diameter: -2.0 },
            ..TankParams::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "tank.diameter");
    }
}
