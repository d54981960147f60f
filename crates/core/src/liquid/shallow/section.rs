//! The section's hydraulics below the roof, tabulated in the wetted area, and the slot above
//! it: what the cells' fluxes and the loads look up.

use super::TABLE;
use crate::geometry::{SectionShape, segment_centroid, segment_chord, segment_offset};

/// The section's hydraulics below the slot, tabulated in the wetted area, and the slot.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Section {
    /// Area where the slot begins (the roof of a box).
    pub(super) a_roof: f64,
    /// Height of the surface there, from the section's centre.
    pub(super) h_roof: f64,
    /// `I` and the centroid's height there.
    pub(super) i_roof: f64,
    pub(super) z_roof: f64,
    /// The slot's width.
    pub(super) slot: f64,
    pub(super) inv_da: f64,
    /// Per interval `k` of the areas `k a_roof / TABLE`: the hydraulic depth `A / T`, `I` and
    /// the centroid's height at its start and their increments across it (of a fixed length,
    /// so that the lookups need no bounds checks).
    pub(super) depths: Box<[[f64; 2]; TABLE]>,
    pub(super) moments: Box<[[f64; 2]; TABLE]>,
    pub(super) heights: Box<[[f64; 2]; TABLE]>,
}

impl Section {
    pub(super) fn new(shape: SectionShape, slot: f64) -> Self {
        let (width, height) = shape.size();
        let slot_width = slot * width;
        let (a_roof, h_roof, rows): (f64, f64, Vec<[f64; 3]>) = match shape {
            SectionShape::Rectangle { width, height } => {
                let a_roof = width * height;
                let rows = (0..=TABLE)
                    .map(|k| {
                        let a = a_roof * k as f64 / TABLE as f64;
                        let h = a / width;
                        [h, 0.5 * width * h * h, -0.5 * height + 0.5 * h]
                    })
                    .collect();
                (a_roof, 0.5 * height, rows)
            }
            SectionShape::Circle { .. } | SectionShape::Ellipse { .. } => {
                // A circle of radius R = H/2 stretched by W/H across.
                let r = 0.5 * height;
                let stretch = width / height;
                let circle = std::f64::consts::PI * r * r;
                // The slot begins where the chord is the slot's width.
                let p_roof = r * (1.0 - slot * slot).sqrt();
                let a_roof = stretch * crate::geometry::segment_area(r, p_roof);
                let rows = (0..=TABLE)
                    .map(|k| {
                        let a = a_roof * k as f64 / TABLE as f64;
                        let p = if k == TABLE {
                            p_roof
                        } else {
                            segment_offset(r, a / (stretch * circle))
                        };
                        let t = stretch * segment_chord(r, p);
                        let z = segment_centroid(r, p);
                        let depth = if k == 0 { 0.0 } else { a / t };
                        [depth, a * (p - z), z]
                    })
                    .collect();
                (a_roof, p_roof, rows)
            }
        };
        let (i_roof, z_roof) = (rows[TABLE][1], rows[TABLE][2]);
        let table = |j: usize| -> Box<[[f64; 2]; TABLE]> {
            let v: Vec<[f64; 2]> = rows
                .windows(2)
                .map(|r| [r[0][j], r[1][j] - r[0][j]])
                .collect();
            v.into_boxed_slice().try_into().expect("TABLE intervals")
        };
        Self {
            a_roof,
            h_roof,
            i_roof,
            z_roof,
            slot: slot_width,
            inv_da: TABLE as f64 / a_roof,
            depths: table(0),
            moments: table(1),
            heights: table(2),
        }
    }

    /// Whether a column of area `a` touches the roof (rises in the slot).
    pub(super) fn full(&self, a: f64) -> bool {
        a > self.a_roof
    }

    /// The table's interval of an area below the roof and the fraction into it.
    #[inline(always)]
    pub(super) fn interval(&self, a: f64) -> (usize, f64) {
        let x = a.max(0.0) * self.inv_da;
        // `x >= 0`: its truncation through `i32` (cheaper than `usize`) is the same below
        // the table's end, where the clamp takes over.
        let k = (x as i32 as usize).min(TABLE - 1);
        (k, x - k as f64)
    }

    /// The depths, the moments and the centroids' heights (from the section's centre) of
    /// the columns of areas `a` (any may be left out); the slot's area counts at the roof
    /// (it stands for liquid pressed against it). One branch a column: the table's loads
    /// are scalar (faster than gathers), the arithmetic on them runs in vector instructions
    /// apart.
    #[inline(always)]
    pub(super) fn columns(
        &self,
        a: &[f64],
        mut depth: Option<&mut [f64]>,
        mut moment: Option<&mut [f64]>,
        mut height: Option<&mut [f64]>,
    ) {
        for (i, &a) in a.iter().enumerate() {
            if a > self.a_roof {
                let e = (a - self.a_roof) / self.slot;
                if let Some(d) = depth.as_deref_mut() {
                    d[i] = a / self.slot;
                }
                if let Some(m) = moment.as_deref_mut() {
                    m[i] = self.i_roof + self.a_roof * e + 0.5 * self.slot * e * e;
                }
                if let Some(z) = height.as_deref_mut() {
                    z[i] = (self.a_roof * self.z_roof + (a - self.a_roof) * self.h_roof) / a;
                }
            } else {
                let (k, f) = self.interval(a);
                if let Some(d) = depth.as_deref_mut() {
                    d[i] = lerp(&self.depths, k, f);
                }
                if let Some(m) = moment.as_deref_mut() {
                    m[i] = lerp(&self.moments, k, f);
                }
                if let Some(z) = height.as_deref_mut() {
                    z[i] = lerp(&self.heights, k, f);
                }
            }
        }
    }
}

/// The section of `shape` and relative slot width `slot`, built once per process: a random
/// design builds a plant, and its liquids, for every run, and most share their section. A
/// small cache of the latest sections (hand-written: a few entries, compared by their bits).
pub(super) fn shared_section(shape: SectionShape, slot: f64) -> std::sync::Arc<Section> {
    use std::sync::{Arc, Mutex};
    type Key = (u8, [u64; 3]);
    static CACHE: Mutex<Vec<(Key, Arc<Section>)>> = Mutex::new(Vec::new());
    const KEEP: usize = 16;
    let (kind, (w, h)) = match shape {
        SectionShape::Circle { .. } => (0, shape.size()),
        SectionShape::Ellipse { .. } => (1, shape.size()),
        SectionShape::Rectangle { .. } => (2, shape.size()),
    };
    let key: Key = (kind, [w.to_bits(), h.to_bits(), slot.to_bits()]);
    let mut cache = CACHE
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((_, s)) = cache.iter().find(|(k, _)| *k == key) {
        return s.clone();
    }
    let section = Arc::new(Section::new(shape, slot));
    if cache.len() == KEEP {
        cache.remove(0);
    }
    cache.push((key, section.clone()));
    section
}

/// The table's value a fraction `f` into its interval `k`.
#[inline(always)]
pub(super) fn lerp(table: &[[f64; 2]; TABLE], k: usize, f: f64) -> f64 {
    let [v0, dv] = table[k];
    v0 + f * dv
}
