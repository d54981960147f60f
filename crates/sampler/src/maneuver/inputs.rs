//! A run's inputs marched along its path, and where on the path its metrics fall.

use rand_chacha::ChaCha8Rng;
use slosh_core::{Breakpoint, RunMetrics, SimError};

use crate::error::SamplerError;
use crate::inputs::{InputBuffers, last_index};
use crate::march::solve_increasing;
use crate::path::Path;
use crate::speed::{Hermite, ProfileStats, RandomProfile};

/// A run's metrics, with the distances along the path at which its LLTR peaked and a wheel
/// first lifted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathMetrics {
    /// The run's metrics.
    pub metrics: RunMetrics,
    /// Distance at the LLTR peak, m.
    pub s_peak: f64,
    /// Distance at the first wheel lift, m, if a wheel lifted.
    pub s_lift: Option<f64>,
}

impl PathMetrics {
    /// `metrics` of the run whose inputs (whose distances, at least) are in `inputs`.
    pub fn locate(metrics: RunMetrics, inputs: &InputBuffers) -> Self {
        Self {
            metrics,
            s_peak: inputs.s[metrics.peak_index],
            s_lift: metrics.wheel_lift.map(|lift| inputs.s[lift.index]),
        }
    }
}

/// One run of [`Maneuver::simulate_batch`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedRun {
    /// The statistics of its speed profile.
    pub stats: ProfileStats,
    /// Its metrics, or the simulation's error.
    pub outcome: Result<PathMetrics, SimError>,
}

pub(super) fn march_constant(path: &Path, v: f64, dt: f64, out: &mut InputBuffers) {
    let len = path.length();
    let n_last = last_index(len / v, dt);
    out.reset(dt, n_last + 1);
    let mut cur = path.cursor();
    for n in 0..=n_last {
        let s = (v * (n as f64 * dt)).min(len);
        out.push(s, v, v * v * cur.kappa(s), 0.0);
    }
    let t_last = n_last as f64 * dt;
    for (s, kb, ka) in path.kinks() {
        let t = s / v;
        if t > 0.0 && t <= t_last {
            out.roll_breakpoints.push(Breakpoint {
                t,
                before: v * v * kb,
                after: v * v * ka,
            });
        }
    }
}

pub(super) fn march_time(
    path: &Path,
    p: &Hermite,
    dt: f64,
    out: &mut InputBuffers,
) -> Result<(), SamplerError> {
    let len = path.length();
    let mut node_s = std::mem::take(&mut out.scratch.node_t);
    node_s.clear();
    node_s.push(0.0);
    for i in 0..p.x.len() - 1 {
        let s = node_s[i] + p.integral_on(i, p.x[i + 1]);
        node_s.push(s);
    }
    let total = *node_s.last().expect("two nodes");
    if total < len {
        out.scratch.node_t = node_s;
        return Err(SamplerError::invalid(
            "maneuver.speed_profile",
            format!("a time trace covering {total} m"),
            format!("a trace that reaches the end of the road at {len} m"),
        ));
    }
    // Time at which the vehicle reaches distance `target`.
    let time_at = |target: f64| -> f64 {
        let i = node_s
            .partition_point(|&s| s < target)
            .clamp(1, node_s.len() - 1)
            - 1;
        solve_increasing(p.x[i], p.x[i + 1], p.x[i], |t| {
            (node_s[i] + p.integral_on(i, t) - target, p.eval_on(i, t).0)
        })
    };
    let t_end = time_at(len);
    let n_last = last_index(t_end, dt);
    out.reset(dt, n_last + 1);
    let mut cur = path.cursor();
    let mut i = 0;
    for n in 0..=n_last {
        let t = n as f64 * dt;
        while i + 2 < p.x.len() && t >= p.x[i + 1] {
            i += 1;
        }
        let s = (node_s[i] + p.integral_on(i, t)).min(len);
        let (v, dvdt) = p.eval_on(i, t);
        out.push(s, v, v * v * cur.kappa(s), -dvdt);
    }
    let t_last = n_last as f64 * dt;
    for (s, kb, ka) in path.kinks() {
        let t = time_at(s);
        if t > 0.0 && t <= t_last {
            let v = p.eval(t).0;
            out.roll_breakpoints.push(Breakpoint {
                t,
                before: v * v * kb,
                after: v * v * ka,
            });
        }
    }
    for k in 1..p.x.len() - 1 {
        if p.x[k] <= t_last {
            let a = -p.dy[k];
            out.pitch_breakpoints.push(Breakpoint {
                t: p.x[k],
                before: a,
                after: a,
            });
        }
    }
    out.scratch.node_t = node_s;
    Ok(())
}

/// Draws run `k`'s random profile `roads[k].1` from its generator `rngs[k]` (into its
/// buffer's scratch, to be kept for the next run) and hands those drawn, with their paths
/// and buffers and their indices in `roads`, to `march`; returns every run's statistics, and
/// what `march` returned.
pub(super) fn with_drawn_profiles<T>(
    roads: &[(&Path, &RandomProfile)],
    rngs: &mut [ChaCha8Rng],
    outs: &mut [InputBuffers],
    march: impl FnOnce(&[usize], &[&Path], &[&Hermite], &mut [&mut InputBuffers]) -> T,
) -> (Vec<Result<ProfileStats, SamplerError>>, T) {
    let mut profiles: Vec<Hermite> = outs
        .iter_mut()
        .map(|out| std::mem::take(&mut out.scratch.profile))
        .collect();
    let stats: Vec<Result<ProfileStats, SamplerError>> = rngs
        .iter_mut()
        .zip(profiles.iter_mut())
        .zip(roads)
        .map(|((rng, profile), (path, r))| r.draw(path.length(), rng, profile))
        .collect();
    let marched = {
        let drawn: Vec<usize> = (0..stats.len()).filter(|&k| stats[k].is_ok()).collect();
        let lane_paths: Vec<&Path> = drawn.iter().map(|&k| roads[k].0).collect();
        let lane_profiles: Vec<&Hermite> = drawn.iter().map(|&k| &profiles[k]).collect();
        let mut lane_outs: Vec<&mut InputBuffers> = outs
            .iter_mut()
            .zip(&stats)
            .filter(|(_, st)| st.is_ok())
            .map(|(out, _)| out)
            .collect();
        march(&drawn, &lane_paths, &lane_profiles, &mut lane_outs)
    };
    for (out, profile) in outs.iter_mut().zip(profiles) {
        out.scratch.profile = profile;
    }
    (stats, marched)
}
