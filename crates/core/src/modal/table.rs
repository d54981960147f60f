//! The modes of one geometry tabulated over the fill, for studies that vary the fill per run.
//!
//! The solve costs milliseconds; a study may have 10^5 fills. Each of the six quantities
//! (`ln(lambda b)`, `m_1 / m_l` and `z_1 lambda` of both planes, `b` the half height) is an
//! analytic function of the equivalent circle's half segment angle `beta` on (0, pi), singular
//! only at the empty and the full tank. On `beta` in `[beta(f_lo), beta(f_hi)]` a Chebyshev
//! interpolant therefore converges geometrically; [`NODES`] nodes keep it well within 1e-6 of the
//! direct solve (`tests/modal.rs`). The logarithm keeps the frequency's relative error
//! uniform where `lambda` falls toward the empty tank, and `z_1 lambda = z_1 / r_1` stays
//! bounded where `z_1` of a long tank grows without bound at low fill (and is exactly 0 for
//! the lateral mode of a circle). Outside the table's fill range the modes are solved
//! directly.
//!
//! [`fill_table`] keeps one table per geometry for the life of the process, shared through
//! an `Arc`, so that every configuration of a study with the same section reuses it.

use super::{ModalError, ModalFill, ModalGeometry, ModalPlane, solve};
use crate::error::in_open_unit;
use crate::segment::segment_angle;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Chebyshev nodes per quantity.
pub const NODES: usize = 24;

/// Fills covered by the table; others are solved directly.
pub const FILL_RANGE: (f64, f64) = (0.01, 0.99);

/// The modes of one geometry over the fill (build once, share; see the module's doc).
///
/// ```
/// use slosh_core::modal::{FillTable, ModalGeometry, solve};
/// let geometry = ModalGeometry::new(2.4, 2.0, false, 6.6)?;
/// let table = FillTable::new(geometry)?;
/// let (fast, direct) = (table.at(0.63)?, solve(&geometry, 0.63)?);
/// assert!((fast.pitch.lambda / direct.pitch.lambda - 1.0).abs() < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FillTable {
    geometry: ModalGeometry,
    /// `beta` at the ends of the fill range.
    beta: (f64, f64),
    /// Chebyshev coefficients of the six quantities.
    coefficients: [[f64; NODES]; 6],
}

impl FillTable {
    /// Solves the modes at the [`NODES`] Chebyshev nodes (well under a second; the nodes are
    /// solved on the calling pool's threads, see `solve_nodes`).
    pub fn new(geometry: ModalGeometry) -> Result<Self, ModalError> {
        let beta = (
            segment_angle(FILL_RANGE.0) / 2.0,
            segment_angle(FILL_RANGE.1) / 2.0,
        );
        let b = geometry.half_height;
        let fills: [f64; NODES] = std::array::from_fn(|j| {
            let beta_j = 0.5 * (beta.0 + beta.1) + 0.5 * (beta.1 - beta.0) * node(j);
            (2.0 * beta_j - (2.0 * beta_j).sin()) / (2.0 * std::f64::consts::PI)
        });
        let mut values = [[0.0; NODES]; 6];
        for (j, modes) in solve_nodes(&geometry, &fills).into_iter().enumerate() {
            let modes = modes?;
            for (k, mode) in [modes.roll, modes.pitch].iter().enumerate() {
                values[3 * k][j] = (mode.lambda * b).ln();
                values[3 * k + 1][j] = mode.mass_fraction;
                values[3 * k + 2][j] = mode.hinge_height * mode.lambda;
            }
        }
        let coefficients = values.map(|v| {
            std::array::from_fn(|k| {
                let sum: f64 = (0..NODES)
                    .map(|j| {
                        v[j] * (std::f64::consts::PI * k as f64 * (j as f64 + 0.5) / NODES as f64)
                            .cos()
                    })
                    .sum();
                let c = 2.0 * sum / NODES as f64;
                if k == 0 { c / 2.0 } else { c }
            })
        });
        Ok(Self {
            geometry,
            beta,
            coefficients,
        })
    }

    /// The geometry tabulated.
    pub fn geometry(&self) -> &ModalGeometry {
        &self.geometry
    }

    /// The modes at `fill`: interpolated inside [`FILL_RANGE`], solved directly outside it.
    #[inline]
    pub fn at(&self, fill: f64) -> Result<ModalFill, ModalError> {
        in_open_unit("tank.fill", fill)?;
        if !(FILL_RANGE.0..=FILL_RANGE.1).contains(&fill) {
            return solve(&self.geometry, fill);
        }
        let liquid = self.geometry.liquid(fill)?;
        let (lo, hi) = self.beta;
        let x = ((2.0 * liquid.half_angle - lo - hi) / (hi - lo)).clamp(-1.0, 1.0);
        let b = self.geometry.half_height;
        let plane = |k: usize| {
            let lambda = clenshaw(&self.coefficients[3 * k], x).exp() / b;
            ModalPlane {
                lambda,
                mass_fraction: clenshaw(&self.coefficients[3 * k + 1], x),
                hinge_height: clenshaw(&self.coefficients[3 * k + 2], x) / lambda,
            }
        };
        Ok(ModalFill {
            liquid,
            roll: plane(0),
            pitch: plane(1),
        })
    }
}

/// The modes at each of `fills`, in order, solved on as many threads as the calling rayon
/// pool has (`slosh run --threads N`; outside a pool, the global pool's, one per core).
/// Each solve is independent and deterministic, so the results do not depend on the split.
///
/// Scoped OS threads rather than rayon's own jobs: a table is built on first use, often
/// inside a rayon worker of `slosh run` while other workers wait for the same table in
/// [`fill_table`]; a rayon join there could run, on the building thread, another job that
/// waits for this very table. The waiting workers leave their cores idle, which these
/// threads take.
fn solve_nodes(geometry: &ModalGeometry, fills: &[f64]) -> Vec<Result<ModalFill, ModalError>> {
    let threads = rayon::current_num_threads().min(fills.len());
    if threads <= 1 {
        return fills.iter().map(|&f| solve(geometry, f)).collect();
    }
    // Thread t solves nodes t, t + threads, ...: neighbouring nodes cost about the same.
    let strided: Vec<Vec<(usize, Result<ModalFill, ModalError>)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || {
                    (t..fills.len())
                        .step_by(threads)
                        .map(|j| (j, solve(geometry, fills[j])))
                        .collect()
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    let mut solved: Vec<_> = strided.into_iter().flatten().collect();
    solved.sort_by_key(|(j, _)| *j);
    solved.into_iter().map(|(_, m)| m).collect()
}

/// Chebyshev node `j` (first kind) on [-1, 1].
fn node(j: usize) -> f64 {
    (std::f64::consts::PI * (j as f64 + 0.5) / NODES as f64).cos()
}

#[inline]
fn clenshaw(c: &[f64; NODES], x: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    for &ck in c.iter().skip(1).rev() {
        let b0 = 2.0 * x * b1 - b2 + ck;
        b2 = b1;
        b1 = b0;
    }
    x * b1 - b2 + c[0]
}

/// Key of the process-wide cache: the geometry's values, bit for bit.
type Key = (u64, u64, bool, u64);

/// The table of `geometry`, built on first use and shared afterwards (thread-safe; a
/// geometry being built by one thread is built once, others wait for it).
///
/// ```
/// use slosh_core::modal::{ModalGeometry, fill_table};
/// let geometry = ModalGeometry::new(2.4, 2.4, true, 3.3)?;
/// let (first, again) = (fill_table(&geometry)?, fill_table(&geometry)?);
/// assert!(std::sync::Arc::ptr_eq(&first, &again));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn fill_table(geometry: &ModalGeometry) -> Result<Arc<FillTable>, ModalError> {
    type Slot = Arc<OnceLock<Result<Arc<FillTable>, ModalError>>>;
    static CACHE: OnceLock<Mutex<HashMap<Key, Slot>>> = OnceLock::new();
    let key = (
        geometry.half_width.to_bits(),
        geometry.half_height.to_bits(),
        geometry.baffle,
        geometry.compartment_length.to_bits(),
    );
    let slot = {
        let mut map = CACHE
            .get_or_init(Default::default)
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        map.entry(key).or_default().clone()
    };
    // Built outside the map's lock, so that other geometries are not held up.
    slot.get_or_init(|| FillTable::new(*geometry).map(Arc::new))
        .clone()
}
