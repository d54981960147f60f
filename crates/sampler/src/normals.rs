//! A run's randomness as a fixed-length vector `u` of independent standard normals, and the
//! deterministic map from `u` to the run's inputs.
//!
//! Rare-event methods (subset simulation, [`crate::analysis::subset`]) move through the space
//! of a run's random inputs with Markov chains, so they need those inputs written as
//! independent standard normals. [`NormalInputs`] fixes the layout of `u` for a study's
//! manoeuvre and random factors:
//!
//! ```text
//! u = [ speed-process noise (2 per grid node) | one normal per random factor ]
//! ```
//!
//! * **Speed-process noise**: the white noise that drives the Matérn-3/2 (second-order
//!   Gauss–Markov) process of a random speed profile, two normals per grid node in the order
//!   [`RandomProfile::draw`] draws them ([`RandomProfile::profile_from_normals`]). Present
//!   when the manoeuvre has a random profile with `speed_cov > 0`.
//! * **Factor normals**: factor `j`'s value is `F_j^{-1}(Phi(u_j))`, with `F_j` its
//!   distribution ([`FactorDistribution::from_standard_normal`]).
//!
//! The noise comes first so that, in a study without random factors, `u` drawn from a run's
//! stream with [`draw_normals`] is the very noise that [`Maneuver::generate`] draws for that
//! run: the inputs of plain Monte-Carlo runs keep their bits, and [`NormalInputs::generate`]
//! on that `u` reproduces them (tested).
//!
//! # The speed floor is the support
//!
//! Plain Monte Carlo redraws a profile that dips under `v_min` from the same run stream; the
//! profile it keeps is therefore distributed as the Gaussian noise conditioned on the floor
//! event `{min v >= v_min}`. In the `u` formulation that event is the support of `u`:
//! [`NormalInputs::in_support`] says whether a `u` lies in it, and a sampler that rejects
//! every `u` outside it (the first draw of subset simulation is redrawn from the same stream,
//! exactly like Monte Carlo; a chain step that leaves the support is rejected) samples the
//! same conditioned law.
//!
//! # Factors that change the speed grid
//!
//! The process grid has spacing at most `l_c / 10` over the road, so a factor such as
//! `maneuver.correlation_length`, `maneuver.radius_scale` or `maneuver.mean_speed` (through
//! `"auto"` transitions) may change the number of nodes from run to run. The noise block is
//! sized for the largest grid found with every factor's normal at `0` and at `±`
//! [`FACTOR_PROBE`] one at a time; a run that needs fewer nodes uses the first normals of the
//! block (the rest drive nothing), and a run that needs more is an error that names the
//! nodes needed.
//!
//! ```
//! use rand::Rng;
//! use slosh_sampler::normals::{NormalInputs, draw_normals};
//! use slosh_sampler::{Distribution, InputBuffers, ManeuverKind, ManeuverSpec, rng_from_seed,
//!                     run_seed};
//!
//! let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
//! spec.set_param("speed_cov", 0.1)?;
//! let factors = vec![("tank.fill".to_string(), Distribution::Uniform { lo: 0.4, hi: 0.8 })];
//! let inputs = NormalInputs::new(&spec, std::path::Path::new("."), &factors)?;
//! assert_eq!(inputs.len(), inputs.profile_len() + 1);
//!
//! let mut u = Vec::new();
//! draw_normals(&mut rng_from_seed(run_seed(7, 0)), inputs.len(), &mut u);
//! let fill = inputs.factor_values(&u)[0];
//! assert!((0.4..=0.8).contains(&fill));
//! if inputs.in_support(&u)? {
//!     let mut buf = InputBuffers::default();
//!     let stats = inputs.generate(&u, 0.01, &mut buf)?;
//!     assert!((stats.speed_cov - 0.1).abs() < 1e-12);
//! }
//! # Ok::<(), slosh_sampler::SamplerError>(())
//! ```

use std::path::{Path as FsPath, PathBuf};

use rand::Rng;
use rand_distr::StandardNormal;

use crate::design::{Distribution, FactorDistribution};
use crate::error::SamplerError;
use crate::inputs::InputBuffers;
use crate::maneuver::{
    Maneuver, ManeuverSpec, SimulatedRun, WindingRoad, simulate_generated, simulated_runs,
};
use crate::march::{LANES, march_and_simulate_lanes};
use crate::normal;
use crate::path::Path;
use crate::seed::rng_from_seed;
use crate::speed::{Hermite, ProfileStats, RandomProfile, SpeedProfile};
use slosh_core::Simulator;
use slosh_core::batch::lanes_compatible;

/// The factor normal (in standard deviations) at which [`NormalInputs::new`] probes each
/// factor for the size of the speed grid.
pub const FACTOR_PROBE: f64 = 6.0;

/// The standard normal CDF `Phi(x)`, to about 1e-15 relative.
pub fn std_normal_cdf(x: f64) -> f64 {
    normal::cdf(x)
}

/// The standard normal quantile `Phi^{-1}(p)` (Wichura's AS 241), `p` in (0, 1); the ends
/// give `-inf` and `+inf`.
pub fn std_normal_quantile(p: f64) -> f64 {
    normal::inv_cdf(p)
}

/// Replaces `out` with the next `len` standard normals of `rng`, drawn the way every sampler
/// of this crate draws them (`rand_distr::StandardNormal`).
pub fn draw_normals<R: Rng + ?Sized>(rng: &mut R, len: usize, out: &mut Vec<f64>) {
    out.clear();
    out.extend((0..len).map(|_| -> f64 { rng.sample(StandardNormal) }));
}

/// The standard-normal layout of a study's random inputs (see the module docs): the
/// manoeuvre's speed-process noise, then one normal per random factor.
#[derive(Debug, Clone)]
pub struct NormalInputs {
    spec: ManeuverSpec,
    base_dir: PathBuf,
    /// The manoeuvre without factors applied, used as is when no factor is a manoeuvre key.
    base: Maneuver,
    profile_len: usize,
    names: Vec<String>,
    dists: Vec<FactorDistribution>,
    /// Whether factor `j` is a manoeuvre key (applied to the spec) or another study key.
    applies: Vec<bool>,
}

impl NormalInputs {
    /// The layout for runs of `spec` (CSV traces read relative to `base_dir`) with the random
    /// `factors` (dotted study keys and their distributions, as in `[design.factors]`; keys
    /// the manoeuvre accepts are applied to it, the others are only mapped to values).
    ///
    /// An error if a factor's distribution is invalid, a manoeuvre factor is rejected at its
    /// median or probe values, or nothing is random: no random speed profile (with
    /// `speed_cov > 0`) and no random factor.
    pub fn new(
        spec: &ManeuverSpec,
        base_dir: &FsPath,
        factors: &[(String, Distribution)],
    ) -> Result<NormalInputs, SamplerError> {
        let dists = factors
            .iter()
            .map(|(k, d)| FactorDistribution::new(d, &format!("design.factors.\"{k}\"")))
            .collect::<Result<Vec<_>, _>>()?;
        let applies = factors
            .iter()
            .map(|(k, _)| k.starts_with("maneuver.") && spec.accepts_param(k))
            .collect();
        let mut inputs = NormalInputs {
            spec: spec.clone(),
            base_dir: base_dir.to_path_buf(),
            base: spec.build_in(base_dir)?,
            profile_len: 0,
            names: factors.iter().map(|(k, _)| k.clone()).collect(),
            dists,
            applies,
        };
        // Size the noise block from the manoeuvre at the factors' medians and probes.
        let k = inputs.dists.len();
        let mut probe = vec![0.0; k];
        let mut len = noise_len(&inputs.maneuver_at(&probe)?);
        for j in 0..k {
            if !inputs.applies[j] {
                continue;
            }
            for side in [-FACTOR_PROBE, FACTOR_PROBE] {
                probe[j] = side;
                len = len.max(noise_len(&inputs.maneuver_at(&probe)?));
            }
            probe[j] = 0.0;
        }
        inputs.profile_len = len;
        if inputs.is_empty() {
            return Err(SamplerError::invalid(
                "design.method",
                "\"subset\"",
                "a study with random inputs: a random speed profile (maneuver.speed_profile = \
                 \"random\" with speed_cov > 0) or at least one random factor",
            ));
        }
        Ok(inputs)
    }

    /// Length of `u`: [`profile_len`](Self::profile_len) plus one per factor.
    pub fn len(&self) -> usize {
        self.profile_len + self.dists.len()
    }

    /// Whether `u` is empty (never, for a layout that [`NormalInputs::new`] accepted).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of speed-process normals at the start of `u` (0 without a random profile).
    pub fn profile_len(&self) -> usize {
        self.profile_len
    }

    /// The factor keys, in the order of their normals (after the speed-process noise).
    pub fn factor_names(&self) -> &[String] {
        &self.names
    }

    /// The speed-process part of `u`.
    ///
    /// # Panics
    /// If `u.len() != self.len()` (as every method taking `u` does).
    pub fn profile_normals<'a>(&self, u: &'a [f64]) -> &'a [f64] {
        self.check_len(u);
        &u[..self.profile_len]
    }

    /// The factor values of `u`, in the order of [`factor_names`](Self::factor_names).
    pub fn factor_values(&self, u: &[f64]) -> Vec<f64> {
        self.check_len(u);
        self.dists
            .iter()
            .zip(&u[self.profile_len..])
            .map(|(d, &x)| d.from_standard_normal(x))
            .collect()
    }

    /// The run's manoeuvre: the spec with the manoeuvre factors of `u` applied, validated.
    pub fn maneuver(&self, u: &[f64]) -> Result<Maneuver, SamplerError> {
        self.check_len(u);
        self.maneuver_at(&u[self.profile_len..])
    }

    fn maneuver_at(&self, factor_normals: &[f64]) -> Result<Maneuver, SamplerError> {
        if !self.applies.iter().any(|&a| a) {
            return Ok(self.base.clone());
        }
        let mut spec = self.spec.clone();
        for (j, &x) in factor_normals.iter().enumerate() {
            if self.applies[j] {
                spec.set_param(&self.names[j], self.dists[j].from_standard_normal(x))?;
            }
        }
        spec.build_in(&self.base_dir)
    }

    /// Maps the speed-process noise of `u` onto the run's profile, into `out`.
    fn profile_of(
        &self,
        maneuver: &Maneuver,
        u: &[f64],
        out: &mut Hermite,
    ) -> Result<Profiled, SamplerError> {
        let Some((road, r)) = random_profile(maneuver) else {
            return Ok(Profiled::NotRandom);
        };
        let need = r.noise_len(road);
        if need > self.profile_len {
            return Err(SamplerError::invalid(
                "design.factors",
                format!("{:?} = {:?}", self.names, self.factor_values(u)),
                format!(
                    "factor values whose speed grid fits the {} noise normals sized at the \
                     factors' medians and +-{FACTOR_PROBE} sd (this run needs {need})",
                    self.profile_len
                ),
            ));
        }
        Ok(match r.profile_from_normals(road, &u[..need], out) {
            Some(stats) => Profiled::Inside(stats),
            None => Profiled::Outside(r.v_min()),
        })
    }

    /// Whether `u` lies in the support: its speed profile (if random) stays at or above
    /// `v_min`. `Err` when the run's manoeuvre cannot be built (a factor value the manoeuvre
    /// rejects) or needs more noise than the layout holds.
    pub fn in_support(&self, u: &[f64]) -> Result<bool, SamplerError> {
        let m = self.maneuver(u)?;
        let mut prof = Hermite::default();
        Ok(!matches!(
            self.profile_of(&m, u, &mut prof)?,
            Profiled::Outside(_)
        ))
    }

    /// Fills `out` with the inputs of the run whose randomness is `u`, at sample interval
    /// `dt`, on the manoeuvre [`maneuver`](Self::maneuver) gives. For a `u` drawn with
    /// [`draw_normals`] from a run's stream, in a study without factors and inside the
    /// support, this is bit for bit what [`Maneuver::generate`] gives that stream. A `u`
    /// outside the support gives [`SamplerError::OutsideSupport`].
    pub fn generate(
        &self,
        u: &[f64],
        dt: f64,
        out: &mut InputBuffers,
    ) -> Result<ProfileStats, SamplerError> {
        let m = self.maneuver(u)?;
        self.generate_on(&m, u, dt, out)
    }

    /// Like [`generate`](Self::generate) on a manoeuvre the caller built with
    /// [`maneuver`](Self::maneuver) for this `u` (to build it once per run).
    pub fn generate_on(
        &self,
        maneuver: &Maneuver,
        u: &[f64],
        dt: f64,
        out: &mut InputBuffers,
    ) -> Result<ProfileStats, SamplerError> {
        self.check_len(u);
        // A manoeuvre without a random profile draws nothing from its generator.
        let mut unused = rng_from_seed(0);
        let mut prof = Hermite::default();
        match self.profile_of(maneuver, u, &mut prof)? {
            Profiled::NotRandom => maneuver.generate(dt, &mut unused, out),
            Profiled::Outside(v_min) => Err(SamplerError::OutsideSupport {
                v_min,
                min_speed: prof.min_value(),
            }),
            Profiled::Inside(stats) => {
                // March the mapped profile exactly as a drawn one is marched: a winding road
                // driven along a distance trace takes the same path through the marcher.
                let Maneuver::WindingRoad(w) = maneuver else {
                    unreachable!("random profiles belong to winding roads")
                };
                let traced = Maneuver::WindingRoad(WindingRoad {
                    path: w.path.clone(),
                    profile: SpeedProfile::DistanceTrace(prof),
                });
                traced.generate(dt, &mut unused, out).map(|_| stats)
            }
        }
    }

    /// Generates and simulates the runs whose randomness is `us[k]`, in the working buffers
    /// `outs[k]`, on a manoeuvre that [`maneuver`](Self::maneuver) gives for every one of
    /// them (a layout without manoeuvre factors, or runs that share their values): see
    /// [`simulate_batch_of`](Self::simulate_batch_of), of which this is the case of one
    /// manoeuvre and one simulator for all the runs.
    ///
    /// # Panics
    /// If `us` and `outs` differ in length, hold more than [`LANES`] runs, or a `u` has
    /// another length than [`len`](Self::len).
    pub fn simulate_batch(
        &self,
        maneuver: &Maneuver,
        us: &[&[f64]],
        sim: &Simulator,
        outs: &mut [InputBuffers],
    ) -> Vec<Result<SimulatedRun, SamplerError>> {
        self.simulate_batch_of(&vec![(maneuver, sim); us.len()], us, outs)
    }

    /// Generates and simulates the runs whose randomness is `us[k]`, run `k` on the
    /// manoeuvre and simulator `runs[k]` (the manoeuvre that [`maneuver`](Self::maneuver)
    /// gives for `us[k]`, the plant of its factor values), in the working buffers `outs[k]`.
    /// Each result is exactly what [`generate_on`](Self::generate_on) (at the simulator's
    /// `dt`) and [`Simulator::run`] give it, but up to [`LANES`] random profiles, on one road
    /// or several, are marched and simulated side by side in SIMD lanes, each lane with its
    /// own plant, as [`simulate_batch_of`](crate::simulate_batch_of) does for drawn profiles.
    /// Runs without a random profile, or whose simulators cannot share lanes, are generated
    /// one by one (and simulated in lanes where they can be). A `u` outside the support gives
    /// [`SamplerError::OutsideSupport`].
    ///
    /// # Panics
    /// If `runs`, `us` and `outs` differ in length, hold more than [`LANES`] runs, or a `u`
    /// has another length than [`len`](Self::len).
    pub fn simulate_batch_of(
        &self,
        runs: &[(&Maneuver, &Simulator)],
        us: &[&[f64]],
        outs: &mut [InputBuffers],
    ) -> Vec<Result<SimulatedRun, SamplerError>> {
        assert!(
            us.len() == outs.len() && runs.len() == outs.len(),
            "one manoeuvre, simulator and buffer per run"
        );
        assert!(us.len() <= LANES, "at most {LANES} runs in a batch");
        for u in us {
            self.check_len(u);
        }
        let sims: Vec<&Simulator> = runs.iter().map(|(_, sim)| *sim).collect();
        let marched =
            lanes_compatible(&sims) && runs.iter().all(|(m, _)| random_profile(m).is_some());
        if !marched {
            let stats: Vec<_> = us
                .iter()
                .zip(outs.iter_mut())
                .zip(runs)
                .map(|((u, out), (m, sim))| self.generate_on(m, u, sim.settings().dt, out))
                .collect();
            let results = simulate_generated(&stats, outs, &sims);
            return simulated_runs(stats, outs, results);
        }
        let mut profiles: Vec<Hermite> = outs
            .iter_mut()
            .map(|out| std::mem::take(&mut out.scratch.profile))
            .collect();
        let stats: Vec<Result<ProfileStats, SamplerError>> = us
            .iter()
            .zip(runs)
            .zip(profiles.iter_mut())
            .map(|((u, (m, _)), prof)| match self.profile_of(m, u, prof)? {
                Profiled::Inside(stats) => Ok(stats),
                Profiled::Outside(v_min) => Err(SamplerError::OutsideSupport {
                    v_min,
                    min_speed: prof.min_value(),
                }),
                Profiled::NotRandom => unreachable!("every run has a random profile"),
            })
            .collect();
        let results = {
            let lanes = (0..runs.len()).filter(|&k| stats[k].is_ok());
            let lane_paths: Vec<&Path> = lanes.clone().map(|k| runs[k].0.path()).collect();
            let lane_profiles: Vec<&Hermite> = lanes.clone().map(|k| &profiles[k]).collect();
            let lane_sims: Vec<&Simulator> = lanes.map(|k| sims[k]).collect();
            let mut lane_outs: Vec<&mut InputBuffers> = outs
                .iter_mut()
                .zip(&stats)
                .filter(|(_, st)| st.is_ok())
                .map(|(out, _)| out)
                .collect();
            march_and_simulate_lanes(&lane_paths, &lane_profiles, &lane_sims, &mut lane_outs)
        };
        for (out, profile) in outs.iter_mut().zip(profiles) {
            out.scratch.profile = profile;
        }
        simulated_runs(stats, outs, results)
    }

    fn check_len(&self, u: &[f64]) {
        assert_eq!(
            u.len(),
            self.len(),
            "u has {} normals; this study's layout has {}",
            u.len(),
            self.len()
        );
    }
}

/// What the speed-process noise of a `u` gives on a run's manoeuvre.
enum Profiled {
    /// The manoeuvre has no random profile (or one of COV 0): the noise drives nothing.
    NotRandom,
    /// The profile dips under this floor, m/s: `u` is outside the support.
    Outside(f64),
    /// The profile is valid, with these grid statistics.
    Inside(ProfileStats),
}

/// The road length and random profile of a manoeuvre driven with a random profile of
/// positive COV.
fn random_profile(m: &Maneuver) -> Option<(f64, &RandomProfile)> {
    match m {
        Maneuver::WindingRoad(WindingRoad {
            path,
            profile: SpeedProfile::Random(r),
        }) if r.cov > 0.0 => Some((path.length(), r)),
        _ => None,
    }
}

fn noise_len(m: &Maneuver) -> usize {
    random_profile(m).map_or(0, |(road, r)| r.noise_len(road))
}
