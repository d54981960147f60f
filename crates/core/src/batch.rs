//! Many runs of one simulator at once, stepped side by side in SIMD lanes.
//!
//! A single run is a chain of dependent steps, so one core spends most of each step waiting
//! for the last one. A [`LaneFeed`] steps [`LANES`] runs together instead, in
//! structure-of-arrays form (state component `c` of lane `l` is `y[c][l]`): every arithmetic
//! operation of a step then applies to all lanes at once, and the compiler vectorises it.
//! The feed takes the runs' samples block by block, in lane order, as a producer computes
//! them (the sampler's lane march feeds it while its samples are still in the cache);
//! [`Simulator::run_batch`] feeds it from whole input histories.
//!
//! Each lane performs exactly the operations of [`Simulator::run`], in the same order (the
//! step's fused multiply-adds included), so a batched run's metrics equal the single run's
//! to the last bit, whatever CPU features the loop is compiled for. The hot loop is
//! compiled three times (AVX-512 with FMA, AVX2 with FMA, and the target's baseline) and
//! picked at run time; the release build itself targets baseline x86-64. `std::simd` would
//! express the lanes directly but is not stable; fixed-size arrays in `#[inline(always)]`
//! loops vectorise just as well.
//!
//! One plane's step in every lane is a `LaneKernel` (`batch/kernel.rs`): the exact step over
//! all lanes at once where every lane has the linear pendulum with an exact stepper, and any
//! other plane lane by lane, each lane by its own single run's plane
//! ([`crate::coupled::PlaneDynamics`]: the lagged scheme, RK4, the bounded pendulum, shallow
//! water). The lanes still share the inputs' gathering and the metrics, and a new liquid
//! model shares them with no code of its own; a faster kernel for it is one more
//! implementor.
//!
//! Only what is rare leaves the lanes: a step at which a breakpoint sets an input's value,
//! or one inside it that a plane reads ([`crate::coupled::PlaneDynamics::splits`]), is taken
//! lane by lane by each lane's single-run step; those steps are found from the breakpoints
//! alone, before the samples arrive.
//! Each run's samples past the shortest run's end are finished by [`Simulator::run`]'s own
//! loop, and a lane that diverged or has a sample that is not finite is rerun on its own for
//! its error.

use crate::coupled::PlaneModel;
use crate::error::SimError;
use crate::input::{Breakpoint, Excitation};
use crate::plant::{Inputs, SteppedPlant};
use crate::run::{RunInProgress, RunMetrics, Simulator, WheelLift, check_breakpoints};
use crate::stepper::StepInput;

mod kernel;
mod metrics;
mod overrides;
use kernel::{ExactLanes, ExactOfOrder, LaneKernel, PlaneKernel, PlaneLanes};
use metrics::{LaneLoads, LaneMetrics};
use overrides::{Override, overrides};

/// Runs stepped together by [`Simulator::run_batch`].
pub const LANES: usize = 8;

pub use crate::dispatch::CacheAligned;
pub use crate::dispatch::VectorUnit;

/// Steps per block of the fast loop: [`Simulator::run_batch`] gathers each block's inputs into
/// lane order first (2 x 64 x 8 values, 8 KiB), and the feed steps a block between overrides
/// in one loop.
const BLOCK: usize = 64;

/// Everything the lanes need, lane by lane: both planes' kernels (each with what the
/// metrics read of its plane) and the load model.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct LanePlant<'s, const L: usize> {
    roll: PlaneKernel<'s, L>,
    pitch: PlaneKernel<'s, L>,
    loads: LaneLoads<L>,
    /// The lanes' shared sample step, s.
    dt: f64,
}

impl<'s, const L: usize> LanePlant<'s, L> {
    /// The plant of lane `l` from `sims[l]` (which share their step, [`lanes_compatible`]).
    fn of(sims: [&'s Simulator; L]) -> Self {
        let planes = |plane: fn(&Simulator) -> &PlaneModel| sims.map(plane);
        Self {
            roll: PlaneKernel::of(planes(|s| &s.vehicle.roll)),
            pitch: PlaneKernel::of(planes(|s| &s.vehicle.pitch)),
            loads: LaneLoads::of(sims),
            dt: sims[0].settings.dt,
        }
    }
}

/// The lanes' states and metrics, each row on a cache line of its own (the loop loads and
/// stores them at every step).
#[derive(Clone)]
#[repr(C, align(64))]
struct LaneState<const L: usize> {
    roll: PlaneLanes<L>,
    pitch: PlaneLanes<L>,
    metrics: LaneMetrics<L>,
}

/// Steps `0..steps` of a block; step `j` takes every lane from sample `first + j` to
/// `first + j + 1`, with its roll input linear from the row before `roll_in[j]` to
/// `roll_in[j]` (the samples, in lane order; the row before `roll_in[0]` is `before[0]`) and
/// its pitch input likewise. The planes' kernels are picked once for the block: the exact
/// step with its first-order term known when compiled where both planes have it (the planes
/// share their scheme, [`lanes_compatible`]), each plane's own lanes otherwise.
#[inline(always)]
fn advance_block<const L: usize>(
    plant: &LanePlant<'_, L>,
    state: &mut LaneState<L>,
    before: [[f64; L]; 2],
    roll_in: &[[f64; L]],
    pitch_in: &[[f64; L]],
    first: usize,
    steps: usize,
) {
    use PlaneKernel::Exact;
    let block = (before, roll_in, pitch_in, first, steps);
    match (&plant.roll, &plant.pitch) {
        (
            Exact {
                lanes: r,
                observed: ro,
                ..
            },
            Exact {
                lanes: p,
                observed: po,
                ..
            },
        ) if r.first_order == p.first_order => {
            if r.first_order {
                let kernels = (
                    ExactOfOrder::<L, true>(r, ro),
                    ExactOfOrder::<L, true>(p, po),
                );
                advance_block_with(&kernels.0, &kernels.1, plant, state, block)
            } else {
                let kernels = (
                    ExactOfOrder::<L, false>(r, ro),
                    ExactOfOrder::<L, false>(p, po),
                );
                advance_block_with(&kernels.0, &kernels.1, plant, state, block)
            }
        }
        (r, p) => advance_block_with(r, p, plant, state, block),
    }
}

/// A block of [`advance_block`]: `(before, roll_in, pitch_in, first, steps)`.
type Block<'i, const L: usize> = ([[f64; L]; 2], &'i [[f64; L]], &'i [[f64; L]], usize, usize);

/// [`advance_block`] with the roll kernel `roll` and the pitch kernel `pitch`. The step's
/// first row is carried from one step to the next in registers, so the block's rows are read
/// where the producer left them, not copied first.
#[inline(always)]
fn advance_block_with<const L: usize>(
    roll: &impl LaneKernel<L>,
    pitch: &impl LaneKernel<L>,
    plant: &LanePlant<'_, L>,
    state: &mut LaneState<L>,
    ([mut roll_start, mut pitch_start], roll_in, pitch_in, first, steps): Block<'_, L>,
) {
    // One bounds check for the block rather than two per step and plane.
    let (roll_in, pitch_in) = (&roll_in[..steps], &pitch_in[..steps]);
    // The sample index as a float, counted rather than converted at every step (exact below
    // 2^53).
    let mut index = first as f64;
    for (j, (roll_end, pitch_end)) in roll_in.iter().zip(pitch_in).enumerate() {
        // The step's time as the single run computes it (an exact step does not read it).
        let t0 = (first + j) as f64 * plant.dt;
        roll.step(&mut state.roll, t0, &roll_start, roll_end);
        pitch.step(&mut state.pitch, t0, &pitch_start, pitch_end);
        index += 1.0;
        let seen = (roll.seen(&state.roll), pitch.seen(&state.pitch));
        state.metrics.add(&plant.loads, index, &seen.0, &seen.1);
        (roll_start, pitch_start) = (*roll_end, *pitch_end);
    }
}

/// The bare recurrence `y = Phi y + G1 a + G2 (a' - a)` of both planes for [`LANES`] runs
/// over inputs already in lane order (`roll[n][l]`: sample `n` of run `l`), compiled as the
/// batched runs are: what no batched run can beat, since it leaves out the inputs, loads,
/// LLTR and metrics. Returns the final states (`[roll; pitch]`, by component and lane).
/// Panics for the lagged and RK4 schemes, which have no exact step, and for other liquids
/// than the linear pendulum.
///
/// ```
/// use slosh_core::batch::{LANES, recurrence_bound};
/// use slosh_core::{Cargo, Preset, Simulator, SolverSettings, TankerModel};
/// let (vehicle, tank) = Preset::Default.params();
/// let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
/// let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
/// let roll = vec![[1.0; LANES]; 2001];
/// let pitch = vec![[0.0; LANES]; 2001];
/// let [roll_state, _] = recurrence_bound(&sim, &roll, &pitch);
/// assert!(roll_state[2][0] > 0.0); // the chassis leans out of the turn
/// ```
pub fn recurrence_bound(
    sim: &Simulator,
    roll: &[[f64; LANES]],
    pitch: &[[f64; LANES]],
) -> [[[f64; LANES]; 4]; 2] {
    let kernel = |plane: &PlaneModel| {
        let PlaneModel::Exact(plane) = plane else {
            panic!("the linear pendulum");
        };
        ExactLanes::of([&plane.stepper; LANES]).expect("an exact scheme")
    };
    let kernels = [kernel(&sim.vehicle.roll), kernel(&sim.vehicle.pitch)];
    let unit = match VectorUnit::detect() {
        VectorUnit::Avx512 => VectorUnit::Avx512,
        _ => VectorUnit::Baseline,
    };
    unit.run(
        #[inline(always)]
        || recurrence(&kernels, roll, pitch),
    )
}

#[inline(always)]
fn recurrence(
    [roll_kernel, pitch_kernel]: &[ExactLanes<LANES>; 2],
    roll: &[[f64; LANES]],
    pitch: &[[f64; LANES]],
) -> [[[f64; LANES]; 4]; 2] {
    // The states on cache lines of their own, as the batched runs' are. Kept in memory (by
    // `black_box`), they also put this frame, and the slots the compiler spills vector
    // registers to, on cache-line boundaries, as the batched runs' frames are.
    let mut y = CacheAligned([[[0.0; LANES]; 4]; 2]);
    std::hint::black_box(&mut y);
    for n in 0..roll.len().min(pitch.len()).saturating_sub(1) {
        roll_kernel.step(&mut y[0], &roll[n], &roll[n + 1]);
        pitch_kernel.step(&mut y[1], &pitch[n], &pitch[n + 1]);
    }
    y.0
}

/// [`LANES`] runs of one simulator stepped together as their samples arrive, in blocks of
/// consecutive samples in lane order (`roll[n][l]`: sample `n` of the block in lane `l`). A
/// producer that computes the samples in lane order feeds them while they are still in the
/// cache, without writing them out first; [`Simulator::run_batch`] feeds it from whole
/// input histories. Every lane's metrics equal [`Simulator::run`]'s to the last bit.
///
/// Built by [`Simulator::lane_feed`] from each lane's breakpoints (which are walked ahead
/// of the samples), fed the samples every lane has ([`LaneFeed::feed`]), then finished lane
/// by lane on each run's whole input history ([`LaneFeed::finish_lane`]). Every lane is
/// stepped: with fewer runs than lanes, fill the spare lanes with copies of a run and
/// leave them unfinished.
///
/// ```
/// use slosh_core::batch::LANES;
/// use slosh_core::{Cargo, Channel, Excitation, Preset, Simulator, SolverSettings, TankerModel};
/// let (vehicle, tank) = Preset::Default.params();
/// let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
/// let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
/// // Lane l turns at 0.2 (l + 1) m/s^2 for 4 s; no breakpoints.
/// let rolls: Vec<Vec<f64>> = (0..LANES).map(|l| vec![0.2 * (l + 1) as f64; 801]).collect();
/// let pitch = vec![0.0; 801];
/// let mut feed = sim.lane_feed([[&[][..], &[][..]]; LANES], 801).unwrap();
/// for block in (0..801).step_by(100) {
///     let rows = block..(block + 100).min(801);
///     let roll: Vec<[f64; LANES]> = rows.clone().map(|n| std::array::from_fn(|l| rolls[l][n])).collect();
///     let pitch_rows = vec![[0.0; LANES]; rows.len()];
///     feed.feed(&roll, &pitch_rows);
/// }
/// for (l, roll) in rolls.iter().enumerate() {
///     let exc = Excitation { dt: 0.005, roll: Channel::smooth(roll), pitch: Channel::smooth(&pitch) };
///     assert_eq!(feed.finish_lane(l, &exc).unwrap(), sim.run(&exc, &mut ()));
/// }
/// ```
pub struct LaneFeed<'s, 'a> {
    /// Each lane's simulator (the same one in every lane of a grid's batch).
    sims: [&'s Simulator; LANES],
    plant: LanePlant<'s, LANES>,
    /// Each lane's cursors over its breakpoints and metrics (the lanes hold the states);
    /// `None` once the lane is finished.
    runs: [Option<RunInProgress<'a, ()>>; LANES],
    overrides: [Vec<Override<'a>>; LANES],
    /// Each lane's next override, and the first step any of them is at.
    next: [usize; LANES],
    override_at: usize,
    state: LaneState<LANES>,
    /// The sum of each lane's samples fed so far: finite while they are all finite, and
    /// infinite or NaN from the first that is not on (a sum that vectorises, unlike a test).
    /// Finite samples whose sum overflows only send the lane to be rerun alone, which tests
    /// its samples one by one.
    samples_sum: [f64; LANES],
    /// The vector unit the lanes' blocks are stepped on.
    unit: VectorUnit,
    /// Samples fed so far, and how many every lane will be fed.
    fed: usize,
    samples: usize,
    /// The last roll and pitch samples fed (`[roll, pitch]`, by lane): the next block's
    /// first step starts from them.
    last: [[f64; LANES]; 2],
}

/// A step's samples at its start and its end, by lane.
type StepSamples = ([f64; LANES], [f64; LANES]);

impl Simulator {
    /// [`LANES`] runs of this simulator to be fed `samples` samples each (the shortest
    /// run's count), lane `l` with the roll and pitch breakpoints `breakpoints[l]`: the
    /// [`LaneFeed::new`] of this simulator in every lane.
    pub fn lane_feed<'a>(
        &self,
        breakpoints: [[&'a [Breakpoint]; 2]; LANES],
        samples: usize,
    ) -> Option<LaneFeed<'_, 'a>> {
        LaneFeed::new([self; LANES], breakpoints, samples)
    }
}

/// Whether runs of `sims` can share the lanes of one [`LaneFeed`]: all have the same step
/// and the same scheme (a lane's step must be its single run's, and the lanes share their
/// sample times). Any liquids can: a plane whose lanes are not all exact linear pendulums
/// is stepped lane by lane.
pub fn lanes_compatible(sims: &[&Simulator]) -> bool {
    let Some(first) = sims.first() else {
        return false;
    };
    let same = |s: &Simulator| {
        s.settings.dt.to_bits() == first.settings.dt.to_bits()
            && s.settings.scheme == first.settings.scheme
    };
    sims.iter().all(|s| same(s))
}

impl<'s, 'a> LaneFeed<'s, 'a> {
    /// [`LANES`] runs to be fed `samples` samples each (the shortest run's count), lane `l`
    /// simulated by `sims[l]` with the roll and pitch breakpoints `breakpoints[l]`. The
    /// lanes' simulators may all differ (each run of a random design has its own plant), as
    /// long as [`lanes_compatible`] holds. `None` where the runs cannot be stepped in
    /// lanes: simulators that are not compatible, no samples, or breakpoints that are not
    /// finite and in time order (which [`Simulator::run`] reports).
    pub fn new(
        sims: [&'s Simulator; LANES],
        breakpoints: [[&'a [Breakpoint]; 2]; LANES],
        samples: usize,
    ) -> Option<Self> {
        if !lanes_compatible(&sims)
            || samples == 0
            || !breakpoints
                .iter()
                .flatten()
                .all(|b| check_breakpoints(b).is_ok())
        {
            return None;
        }
        let plant = LanePlant::of(sims);
        let steps = samples - 1;
        // The initial states follow from the first samples, when they arrive.
        let dt = sims[0].settings.dt;
        let mut runs: [RunInProgress<'a, ()>; LANES] =
            std::array::from_fn(|l| RunInProgress::without_state(breakpoints[l], dt));
        let overrides: [Vec<Override<'a>>; LANES] =
            std::array::from_fn(|l| overrides(sims[l], &mut runs[l], steps));
        let runs = runs.map(Some);
        let mut feed = LaneFeed {
            sims,
            plant,
            runs,
            overrides,
            next: [0; LANES],
            override_at: usize::MAX,
            state: LaneState {
                roll: plant.roll.lanes(Vec::new()),
                pitch: plant.pitch.lanes(Vec::new()),
                metrics: LaneMetrics::new(),
            },
            samples_sum: [0.0; LANES],
            unit: VectorUnit::detect(),
            fed: 0,
            samples,
            last: [[0.0; LANES]; 2],
        };
        feed.override_at = feed.next_override();
        Some(feed)
    }
}

impl<'a> LaneFeed<'_, 'a> {
    /// Takes every lane over its next samples: `roll[k][l]` and `pitch[k][l]` are sample
    /// `fed + k` of lane `l`, where `fed` counts the samples fed before. Panics past the
    /// count given to [`Simulator::lane_feed`].
    pub fn feed(&mut self, roll: &[[f64; LANES]], pitch: &[[f64; LANES]]) {
        assert!(
            roll.len() == pitch.len() && self.fed + roll.len() <= self.samples,
            "as many roll as pitch samples, and no more than the lanes were built for"
        );
        let (mut roll, mut pitch) = (roll, pitch);
        if self.fed == 0 && !roll.is_empty() {
            self.begin(&roll[0], &pitch[0]);
            (roll, pitch) = (&roll[1..], &pitch[1..]);
        }
        for (roll, pitch) in roll.chunks(BLOCK).zip(pitch.chunks(BLOCK)) {
            self.feed_block(roll, pitch);
        }
    }

    /// The first samples: every lane starts in equilibrium with them, as `run` does.
    fn begin(&mut self, roll: &[f64; LANES], pitch: &[f64; LANES]) {
        let (mut roll_states, mut pitch_states) = (Vec::new(), Vec::new());
        for (l, sim) in self.sims.iter().enumerate() {
            let (r, p) = sim.vehicle.rest(Inputs {
                roll: roll[l],
                pitch: pitch[l],
            });
            roll_states.push(r);
            pitch_states.push(p);
        }
        let state = &mut self.state;
        state.roll = self.plant.roll.lanes(roll_states);
        state.pitch = self.plant.pitch.lanes(pitch_states);
        let seen = (
            self.plant.roll.seen(&state.roll),
            self.plant.pitch.seen(&state.pitch),
        );
        state.metrics.add(&self.plant.loads, 0.0, &seen.0, &seen.1);
        // `run` tests the bounds after each step, not at the initial state.
        state.metrics.theta_abs_max = [0.0; LANES];
        state.metrics.phi_abs_max = [0.0; LANES];
        for l in 0..LANES {
            self.samples_sum[l] += roll[l] + pitch[l];
        }
        self.last = [*roll, *pitch];
        self.fed = 1;
    }

    /// Up to [`BLOCK`] samples after the first, on the widest vector unit this CPU has (all
    /// give the same bits: each computes the same operations, and `mul_add` is a fused
    /// multiply-add in every variant, an instruction or the C library's `fma`).
    fn feed_block(&mut self, roll: &[[f64; LANES]], pitch: &[[f64; LANES]]) {
        self.unit.run(
            #[inline(always)]
            || self.feed_block_here(roll, pitch),
        )
    }

    /// [`Self::feed_block`]: plain steps in blocks, override steps one by one.
    #[inline(always)]
    fn feed_block_here(&mut self, roll: &[[f64; LANES]], pitch: &[[f64; LANES]]) {
        // A cache-line aligned local puts this frame, and the slots the compiler spills
        // vector registers to, on cache-line boundaries: a spill across two lines costs a
        // split load or store at every step, and where the frame fell used to depend on the
        // call depth (docs/performance.md, "Why two threads used to give 1.74x").
        let mut align_frame = CacheAligned([0.0; LANES]);
        std::hint::black_box(&mut align_frame);
        let count = roll.len();
        let pitch = &pitch[..count];
        for (r, p) in roll.iter().zip(pitch) {
            for l in 0..LANES {
                self.samples_sum[l] += r[l] + p[l];
            }
        }
        // Step `first + j` goes from the row before `roll[j]` (`self.last` for `j = 0`) to
        // `roll[j]`.
        let first = self.fed - 1;
        let end = first + count;
        let row_before = |j: usize, last: [f64; LANES], rows: &[[f64; LANES]]| {
            if j == 0 { last } else { rows[j - 1] }
        };
        let mut i = first;
        while i < end {
            let stop = end.min(self.override_at);
            let j = i - first;
            let before = [
                row_before(j, self.last[0], roll),
                row_before(j, self.last[1], pitch),
            ];
            if stop > i {
                advance_block(
                    &self.plant,
                    &mut self.state,
                    before,
                    &roll[j..],
                    &pitch[j..],
                    i,
                    stop - i,
                );
                i = stop;
            } else {
                self.override_step(i, (before[0], roll[j]), (before[1], pitch[j]));
                i += 1;
            }
        }
        self.last = [roll[count - 1], pitch[count - 1]];
        self.fed += count;
    }

    /// Step `i`, from the samples `roll_samples` and `pitch_samples` (at its start and its
    /// end, by lane), at which some lane has an override: every lane steps alone by its
    /// single run's step, with the input its breakpoints make (breakpoints inside the step
    /// and all). Rare, so kept out of the blocks' loop (and compiled for the baseline).
    #[inline(never)]
    fn override_step(&mut self, i: usize, roll_samples: StepSamples, pitch_samples: StepSamples) {
        let t0 = i as f64 * self.plant.dt;
        let plain = |(start, end): StepSamples, l: usize| StepInput {
            t0,
            start: start[l],
            end: end[l],
            interior: &[],
        };
        for l in 0..LANES {
            let (roll, pitch) = match self.overrides[l].get(self.next[l]).filter(|o| o.step == i) {
                Some(o) => {
                    self.next[l] += 1;
                    (
                        o.roll.input(roll_samples.0[l], roll_samples.1[l]),
                        o.pitch.input(pitch_samples.0[l], pitch_samples.1[l]),
                    )
                }
                None => (plain(roll_samples, l), plain(pitch_samples, l)),
            };
            self.plant.roll.step_lane(&mut self.state.roll, l, &roll);
            self.plant.pitch.step_lane(&mut self.state.pitch, l, &pitch);
        }
        let state = &mut self.state;
        let seen = (
            self.plant.roll.seen(&state.roll),
            self.plant.pitch.seen(&state.pitch),
        );
        state
            .metrics
            .add(&self.plant.loads, (i + 1) as f64, &seen.0, &seen.1);
        self.override_at = self.next_override();
    }

    /// The first step at which some lane has an override left.
    fn next_override(&self) -> usize {
        (0..LANES)
            .filter_map(|l| self.overrides[l].get(self.next[l]).map(|o| o.step))
            .fold(usize::MAX, usize::min)
    }

    /// Lane `l`'s metrics, once every lane has been fed its samples: the samples of `exc`
    /// (the lane's whole input history, with the breakpoints the lane was built with) past
    /// those fed are stepped by the single-run loop. `None` where the lane must be rerun
    /// alone with [`Simulator::run`] for the error it reports: the lane diverged, or one of
    /// its samples is not finite. Panics if called twice for a lane, or before every sample
    /// was fed.
    pub fn finish_lane(
        &mut self,
        l: usize,
        exc: &Excitation<'_>,
    ) -> Option<Result<RunMetrics, SimError>> {
        let run = self.runs[l]
            .take()
            .filter(|_| self.fed == self.samples)
            .expect("a lane is finished once, after all its samples were fed");
        let (roll, pitch) = (exc.roll.samples, exc.pitch.samples);
        let n = roll.len();
        assert!(
            pitch.len() == n && n >= self.samples,
            "the whole input history"
        );
        let tails_finite = [roll, pitch]
            .iter()
            .all(|samples| samples[self.samples..].iter().all(|v| v.is_finite()));
        let (m, state) = (&self.state.metrics, &self.state);
        if !m.in_bounds(l)
            || !state.roll.finite(l)
            || !state.pitch.finite(l)
            || !self.samples_sum[l].is_finite()
            || !tails_finite
        {
            return None;
        }
        let mut run = run.map_state(|()| {
            (
                self.plant.roll.state(&state.roll, l),
                self.plant.pitch.state(&state.pitch, l),
            )
        });
        let sim = self.sims[l];
        let dt = sim.settings.dt;
        let acc = &mut run.acc;
        acc.front_max = m.front_max[l];
        acc.rear_max = m.rear_max[l];
        (acc.best, acc.peak_index, acc.peak_axle) = m.peak(l);
        acc.sum_front = m.sum_front[l];
        acc.sum_rear = m.sum_rear[l];
        acc.sum_max = m.sum_max[l];
        acc.lift = m.first_lift(l).map(|(index, axle)| WheelLift {
            index,
            time: index as f64 * dt,
            axle,
        });
        acc.slosh_roll = m.slosh_roll[l];
        acc.slosh_pitch = m.slosh_pitch[l];
        acc.front_half_min = m.front_half_min[l];
        acc.rear_half_min = m.rear_half_min[l];
        let tail = self.samples - 1..n - 1;
        Some(sim.finish_run(run, exc, tail, &mut ()))
    }
}

impl Simulator {
    /// Runs many input histories, [`LANES`] at a time, each with exactly the metrics (to
    /// the bit) and the errors that [`Simulator::run`] gives it. Use this rather than a loop
    /// of `run` when there are many runs of one configuration and only their metrics are
    /// needed: with the exact schemes it is several times faster per run.
    ///
    /// ```
    /// use slosh_core::{Cargo, Channel, Excitation, Preset, Simulator, SolverSettings, TankerModel};
    /// let (vehicle, tank) = Preset::Default.params();
    /// let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
    /// let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
    /// let pitch = vec![0.0; 801];
    /// let rolls: Vec<Vec<f64>> = (1..=10).map(|k| vec![0.2 * k as f64; 801]).collect();
    /// let excitations: Vec<Excitation> = rolls
    ///     .iter()
    ///     .map(|r| Excitation { dt: 0.005, roll: Channel::smooth(r), pitch: Channel::smooth(&pitch) })
    ///     .collect();
    /// let batch = sim.run_batch(&excitations);
    /// for (exc, metrics) in excitations.iter().zip(&batch) {
    ///     assert_eq!(metrics, &sim.run(exc, &mut ()));
    /// }
    /// ```
    pub fn run_batch(&self, excitations: &[Excitation<'_>]) -> Vec<Result<RunMetrics, SimError>> {
        run_batch_of(&vec![self; excitations.len()], excitations)
    }
}

/// Runs many input histories, run `k` with its own simulator `sims[k]` (each run of a random
/// design has a plant of its own), [`LANES`] at a time: each gets exactly the metrics (to the
/// bit) and the errors that `sims[k].run` gives it. A group of runs whose simulators are not
/// [`lanes_compatible`] (another step or scheme) runs one by one.
///
/// ```
/// use slosh_core::batch::run_batch_of;
/// use slosh_core::{Cargo, Channel, Excitation, Preset, Simulator, SolverSettings, TankerModel};
/// let (vehicle, mut tank) = Preset::Default.params();
/// // Five fills, one plant each.
/// let sims: Vec<Simulator> = (1..=5)
///     .map(|k| {
///         tank.fill = 0.15 * k as f64;
///         let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
///         Simulator::new(&model, SolverSettings::default()).unwrap()
///     })
///     .collect();
/// let (roll, pitch) = (vec![1.5; 801], vec![0.0; 801]);
/// let exc = Excitation { dt: 0.005, roll: Channel::smooth(&roll), pitch: Channel::smooth(&pitch) };
/// let plants: Vec<&Simulator> = sims.iter().collect();
/// let batch = run_batch_of(&plants, &vec![exc; 5]);
/// for (sim, metrics) in sims.iter().zip(&batch) {
///     assert_eq!(metrics, &sim.run(&exc, &mut ()));
/// }
/// ```
pub fn run_batch_of(
    sims: &[&Simulator],
    excitations: &[Excitation<'_>],
) -> Vec<Result<RunMetrics, SimError>> {
    assert_eq!(sims.len(), excitations.len(), "one simulator per run");
    let mut results = Vec::with_capacity(excitations.len());
    for (sims, group) in sims.chunks(LANES).zip(excitations.chunks(LANES)) {
        let lanes = (group.len() >= 2
            && lanes_compatible(sims)
            && group
                .iter()
                .zip(sims)
                .all(|(e, sim)| sim.check_shape(e).is_ok()))
        .then(|| run_lanes(sims, group))
        .flatten();
        match lanes {
            Some(lanes) => results.extend(lanes),
            None => results.extend(group.iter().zip(sims).map(|(e, sim)| sim.run(e, &mut ()))),
        }
    }
    results
}

/// Runs `group` (2 to [`LANES`] excitations of valid shape, run `k` with `sims[k]`) in lanes,
/// fed from their samples; a short group fills its spare lanes with copies of its last run,
/// whose results are dropped. `None` where the runs cannot share the lanes.
fn run_lanes(
    sims: &[&Simulator],
    group: &[Excitation<'_>],
) -> Option<Vec<Result<RunMetrics, SimError>>> {
    let last = group.len() - 1;
    let lane = |l: usize| &group[l.min(last)];
    let breakpoints =
        std::array::from_fn(|l| [lane(l).roll.breakpoints, lane(l).pitch.breakpoints]);
    let joint = (0..LANES)
        .map(|l| lane(l).roll.samples.len())
        .min()
        .expect("lanes");
    let mut feed = LaneFeed::new(
        std::array::from_fn(|l| sims[l.min(last)]),
        breakpoints,
        joint,
    )?;
    let mut roll = CacheAligned([[0.0; LANES]; BLOCK]);
    let mut pitch = CacheAligned([[0.0; LANES]; BLOCK]);
    for first in (0..joint).step_by(BLOCK) {
        let count = BLOCK.min(joint - first);
        // Lane by lane, so that each lane's samples are read in one sweep (the lanes'
        // buffers may lie a multiple of the page size apart, and reading all of them
        // row by row would then compete for the same cache sets).
        for l in 0..LANES {
            let rows = first..first + count;
            let (roll_samples, pitch_samples) = (
                &lane(l).roll.samples[rows.clone()],
                &lane(l).pitch.samples[rows],
            );
            for (row, (r, p)) in roll
                .iter_mut()
                .zip(pitch.iter_mut())
                .zip(roll_samples.iter().zip(pitch_samples))
            {
                (row.0[l], row.1[l]) = (*r, *p);
            }
        }
        feed.feed(&roll[..count], &pitch[..count]);
    }
    Some(
        group
            .iter()
            .zip(sims)
            .enumerate()
            .map(|(l, (exc, sim))| {
                feed.finish_lane(l, exc)
                    .unwrap_or_else(|| sim.run(exc, &mut ()))
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests;
