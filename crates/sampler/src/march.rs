//! The distance march of a speed profile given against distance: the samples `s(n dt)`
//! of `ds/dt = v(s)`, and the inputs `a_roll = v^2 kappa(s)`, `a_pitch = -v dv/ds` there.
//!
//! On one profile interval `v(s)` is a cubic, so `s(t)` has Taylor coefficients in closed
//! form. Each sample is a fifth-order Taylor step from an anchor: the node its interval
//! starts at (whose time is known exactly) or the last sample `n` with `n + 1` a multiple of
//! [`ANCHOR_EVERY`], whichever is later. Steps of at most `ANCHOR_EVERY * dt` keep the
//! residual of the time equation below 1e-11 s (a distance error below 1e-10 m; tested), and
//! because consecutive samples share an anchor rather than chaining one step on the next,
//! they are independent. The anchors follow the sample count rather than the distance from
//! the last node so that all lanes of a lane march renew theirs at the same samples: the
//! chain from anchor to anchor is then one per `ANCHOR_EVERY` samples in every lane.
//!
//! [`march_distance`] marches one run; [`march_distance_lanes`] marches up to [`LANES`]
//! runs side by side in SIMD lanes, each lane doing exactly the operations of the single
//! march, so both give the same samples to the last bit. [`march_and_simulate_lanes`]
//! marches them in the same way and hands each block of 64 samples, still in lane order, to
//! the core's lanes (`slosh_core::batch::LaneFeed`) instead of writing the inputs out. The Horner evaluations and the
//! Taylor coefficients use fused multiply-adds (`f64::mul_add`, rounded once on every
//! machine), which is the same arithmetic whether or not the CPU has FMA instructions.

use slosh_core::batch::{CacheAligned, LaneFeed, VectorUnit, lanes_compatible};
use slosh_core::{Breakpoint, Channel, Excitation, RunMetrics, SimError, Simulator};

use crate::inputs::{InputBuffers, last_index};
use crate::path::{Path, PathCursor};
use crate::speed::Hermite;

/// Runs marched together in lanes (as many as the core steps together).
pub const LANES: usize = slosh_core::batch::LANES;

/// Samples per Taylor anchor.
const ANCHOR_EVERY: usize = 4;

const GL5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// `integral_a^b ds / v(s)` on interval `i` of a distance profile (5-point Gauss-Legendre).
pub(crate) fn inv_speed_integral(p: &Hermite, i: usize, a: f64, b: f64) -> f64 {
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    GL5.iter()
        .map(|&(x, w)| w / p.eval_on(i, c + h * x).0)
        .sum::<f64>()
        * h
}

/// `v` and `dv/ds` of a cubic `c0 + c1 u + c2 u^2 + c3 u^3` at `u`.
#[inline(always)]
fn poly_eval(c: &[f64; 4], u: f64) -> (f64, f64) {
    (
        u.mul_add(u.mul_add(u.mul_add(c[3], c[2]), c[1]), c[0]),
        u.mul_add(2.0f64.mul_add(c[2], 3.0 * u * c[3]), c[1]),
    )
}

/// The Taylor coefficients of `s(t)` at `u` (distance from the interval's start) on an
/// interval where `v` is the cubic `c`: `v(u)` and `s^(k)(t0) / k!` for k = 1..=5. The
/// derivatives of `s` follow from `v` and its three non-zero derivatives `v1, v2, v3`:
/// `s' = v`, `s'' = v v1`, `s''' = v (v1^2 + v v2)`, `s'''' = v (v1^3 + 4 v v1 v2 + v^2 v3)`,
/// `s^(5) = v (v1^4 + 11 v v1^2 v2 + 4 v^2 v2^2 + 7 v^2 v1 v3)`.
#[inline(always)]
fn taylor(c: &[f64; 4], u: f64) -> (f64, [f64; 5]) {
    let (v, v1) = poly_eval(c, u);
    let v2 = (6.0 * c[3]).mul_add(u, 2.0 * c[2]);
    let v3 = 6.0 * c[3];
    let v1v1 = v1 * v1;
    let vv = v * v;
    let c4 = (7.0 * vv * v1).mul_add(
        v3,
        (4.0 * vv * v2).mul_add(v2, (11.0 * v * v1v1).mul_add(v2, v1v1 * v1v1)),
    );
    (
        v,
        [
            v,
            v * v1 * 0.5,
            v * v.mul_add(v2, v1v1) * (1.0 / 6.0),
            v * vv.mul_add(v3, (4.0 * v * v1).mul_add(v2, v1v1 * v1)) * (1.0 / 24.0),
            v * c4 * (1.0 / 120.0),
        ],
    )
}

/// `s0 + h (c0 + h (c1 + ...))`: the distance a Taylor anchor gives `h` after it.
#[inline(always)]
fn taylor_distance(s0: f64, c: &[f64; 5], h: f64) -> f64 {
    let inner = h.mul_add(h.mul_add(h.mul_add(c[4], c[3]), c[2]), c[1]);
    h.mul_add(h.mul_add(inner, c[0]), s0)
}

/// A point `(s0, t0)` of a march and the Taylor coefficients of `s(t)` there.
#[derive(Debug, Clone, Copy)]
struct TaylorAnchor {
    s0: f64,
    t0: f64,
    /// `s^(k)(t0) / k!` for k = 1..=5; `None` where the speed is not positive.
    c: Option<[f64; 5]>,
}

impl TaylorAnchor {
    /// The anchor at `u` (distance from the interval's start `x0`) and time `t0`.
    #[inline(always)]
    fn at(c: &[f64; 4], u: f64, t0: f64, x0: f64) -> Self {
        let (v, coefficients) = taylor(c, u);
        Self {
            s0: x0 + u,
            t0,
            c: (v > 0.0).then_some(coefficients),
        }
    }
}

/// The node times and monomials of a profile, and the samples' count, for a march; kept in
/// the buffers' scratch between runs.
struct Plan {
    node_t: Vec<f64>,
    poly: Vec<[f64; 4]>,
    n_last: usize,
}

impl Plan {
    /// Node times with `t(s = 0) = 0`, the profile's monomial coefficients, and the buffers
    /// sized for the samples `t_n = n dt <= T_end`, to be written in place.
    fn new(path: &Path, p: &Hermite, dt: f64, out: &mut InputBuffers) -> Self {
        let mut node_t = std::mem::take(&mut out.scratch.node_t);
        node_t.clear();
        node_t.push(0.0);
        for i in 0..p.x.len() - 1 {
            let t = node_t[i] + inv_speed_integral(p, i, p.x[i], p.x[i + 1]);
            node_t.push(t);
        }
        let t0 = time_at(p, &node_t, 0.0);
        node_t.iter_mut().for_each(|t| *t -= t0);
        let n_last = last_index(time_at(p, &node_t, path.length()), dt);
        out.prepare_overwrite(dt, n_last + 1);
        let mut poly = std::mem::take(&mut out.scratch.poly);
        poly.clear();
        poly.extend((0..p.x.len() - 1).map(|k| p.monomial(k)));
        let plan = Self {
            node_t,
            poly,
            n_last,
        };
        plan.breakpoints(path, p, out);
        plan
    }

    /// The breakpoints (the path's kinks in roll, the profile's nodes in pitch): they depend
    /// on the profile alone, so they are known before the samples are marched.
    fn breakpoints(&self, path: &Path, p: &Hermite, out: &mut InputBuffers) {
        let t_last = self.n_last as f64 * out.dt;
        for (s, kb, ka) in path.kinks() {
            let t = time_at(p, &self.node_t, s);
            if t > 0.0 && t <= t_last {
                let v = p.eval(s).0;
                out.roll_breakpoints.push(Breakpoint {
                    t,
                    before: v * v * kb,
                    after: v * v * ka,
                });
            }
        }
        let interior = 1..p.x.len() - 1;
        for (((&x, &t), &y), &dy) in p.x[interior.clone()]
            .iter()
            .zip(&self.node_t[interior.clone()])
            .zip(&p.y[interior.clone()])
            .zip(&p.dy[interior])
        {
            if x > 0.0 && t <= t_last {
                let a = -y * dy;
                out.pitch_breakpoints.push(Breakpoint {
                    t,
                    before: a,
                    after: a,
                });
            }
        }
    }

    /// Hands the scratch back to the buffers.
    fn finish(self, out: &mut InputBuffers) {
        out.scratch.node_t = self.node_t;
        out.scratch.poly = self.poly;
    }
}

/// The time at which the profile reaches `s`.
fn time_at(p: &Hermite, node_t: &[f64], s: f64) -> f64 {
    let i = p.interval(s);
    node_t[i] + inv_speed_integral(p, i, p.x[i], s)
}

/// Where one run's march stands.
struct Marcher<'a> {
    /// Profile interval of the last sample.
    i: usize,
    anchor: TaylorAnchor,
    s_prev: f64,
    cursor: PathCursor<'a>,
}

/// One sample's values.
struct Sample {
    s: f64,
    v: f64,
    a_roll: f64,
    a_pitch: f64,
}

/// A run's four sample buffers, borrowed apart from its breakpoints.
struct Samples<'o> {
    s: &'o mut [f64],
    v: &'o mut [f64],
    a_roll: &'o mut [f64],
    a_pitch: &'o mut [f64],
}

impl<'o> Samples<'o> {
    fn of(out: &'o mut InputBuffers) -> Self {
        parts(out).0
    }
}

/// `out`'s samples and its roll and pitch breakpoints, borrowed apart.
fn parts(out: &mut InputBuffers) -> (Samples<'_>, [&[Breakpoint]; 2]) {
    let InputBuffers {
        s,
        v,
        a_roll,
        a_pitch,
        roll_breakpoints,
        pitch_breakpoints,
        ..
    } = out;
    (
        Samples {
            s,
            v,
            a_roll,
            a_pitch,
        },
        [roll_breakpoints, pitch_breakpoints],
    )
}

impl<'a> Marcher<'a> {
    fn new(path: &'a Path, p: &Hermite, plan: &Plan) -> Self {
        let i = p.interval(0.0);
        Self {
            i,
            anchor: TaylorAnchor::at(&plan.poly[i], 0.0, 0.0, p.x[i]),
            s_prev: 0.0,
            cursor: path.cursor(),
        }
    }

    /// Moves to the interval of time `t`, re-anchoring at its node; true if it moved.
    #[inline(always)]
    fn enter_interval(&mut self, p: &Hermite, plan: &Plan, t: f64) -> bool {
        let mut moved = false;
        while self.i + 2 < p.x.len() && t >= plan.node_t[self.i + 1] {
            self.i += 1;
            self.anchor =
                TaylorAnchor::at(&plan.poly[self.i], 0.0, plan.node_t[self.i], p.x[self.i]);
            moved = true;
        }
        moved
    }

    /// The distance at time `t` when the anchor's Taylor step fails (no anchor, or a step
    /// out of the interval): only for a pathological profile (speed near zero on a trace).
    #[cold]
    fn solve_distance(&self, p: &Hermite, plan: &Plan, t: f64, len: f64) -> f64 {
        let i = self.i;
        let residual = |s: f64| plan.node_t[i] + inv_speed_integral(p, i, p.x[i], s) - t;
        let (a, b) = (p.x[i].max(0.0), p.x[i + 1].min(len));
        solve_increasing(a, b, self.s_prev, |s| {
            (residual(s), 1.0 / p.eval_on(i, s).0)
        })
    }

    /// Sample `n`, at `t = n dt`.
    #[inline(always)]
    fn sample(&mut self, p: &Hermite, plan: &Plan, n: usize, dt: f64, len: f64) -> Sample {
        let t = n as f64 * dt;
        self.enter_interval(p, plan, t);
        let i = self.i;
        let s = if n == 0 {
            0.0
        } else {
            self.anchor
                .c
                .map(|c| taylor_distance(self.anchor.s0, &c, t - self.anchor.t0))
                .filter(|s| *s >= p.x[i] && *s <= p.x[i + 1])
                .unwrap_or_else(|| self.solve_distance(p, plan, t, len))
                .min(len)
        };
        let (v, dvds) = poly_eval(&plan.poly[i], s - p.x[i]);
        let kappa = self.cursor.kappa(s);
        self.s_prev = s;
        if (n + 1).is_multiple_of(ANCHOR_EVERY) {
            self.anchor = TaylorAnchor::at(&plan.poly[i], s - p.x[i], t, p.x[i]);
        }
        Sample {
            s,
            v,
            a_roll: v * v * kappa,
            a_pitch: -v * dvds,
        }
    }

    /// Samples `from..=n_last` into `out`.
    /// With its `mul_add`s as FMA instructions where the CPU has them (the same results as
    /// the C library's `fma`, which the baseline build calls, only faster).
    fn march(&mut self, p: &Hermite, plan: &Plan, from: usize, dt: f64, out: &mut Samples<'_>) {
        slosh_core::dispatch::fused(
            #[inline(always)]
            || self.march_here(p, plan, from, dt, out),
        )
    }

    #[inline(always)]
    fn march_here(
        &mut self,
        p: &Hermite,
        plan: &Plan,
        from: usize,
        dt: f64,
        out: &mut Samples<'_>,
    ) {
        let len = self.cursor.path_length();
        let samples = out.s[from..].iter_mut().zip(out.v[from..].iter_mut()).zip(
            out.a_roll[from..]
                .iter_mut()
                .zip(out.a_pitch[from..].iter_mut()),
        );
        for (k, ((s, v), (a_roll, a_pitch))) in samples.enumerate() {
            let x = self.sample(p, plan, from + k, dt, len);
            (*s, *v, *a_roll, *a_pitch) = (x.s, x.v, x.a_roll, x.a_pitch);
        }
    }
}

/// Marches one run of `path` driven with the distance profile `p`.
pub(crate) fn march_distance(path: &Path, p: &Hermite, dt: f64, out: &mut InputBuffers) {
    let plan = Plan::new(path, p, dt, out);
    Marcher::new(path, p, &plan).march(p, &plan, 0, dt, &mut Samples::of(out));
    plan.finish(out);
}

/// `[f(0), f(1), ..]`: one operation over all lanes.
#[inline(always)]
fn lanes<const L: usize>(f: impl FnMut(usize) -> f64) -> [f64; L] {
    std::array::from_fn(f)
}

/// Whether `f` holds for any lane, tested for all lanes at once (a short-circuiting `any`
/// would test them one by one): the lanes' results are gathered as the bits of one mask,
/// which is how the vector unit's compares give them.
#[inline(always)]
fn any<const L: usize>(f: impl Fn(usize) -> bool) -> bool {
    let mut mask = 0u64;
    for l in 0..L {
        mask |= u64::from(f(l)) << l;
    }
    mask != 0
}

/// The hot state of every lane's march, by lane (flags as 0/1, so that every field has the
/// width of the values and the loop over lanes vectorises), each field a row of lanes on a
/// cache line of its own.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct LaneMarch<const L: usize> {
    /// The anchor: `t0`, `s0` and its coefficients, NaN where it has none (the speed is not
    /// positive there): the Taylor step then gives NaN, which fails the window's test.
    t0: [f64; L],
    s0: [f64; L],
    c: [[f64; L]; 5],
    s_prev: [f64; L],
    /// The profile interval: its ends, the time of the node that ends it (infinity for the
    /// last), and its cubic.
    x0: [f64; L],
    x1: [f64; L],
    next_node_t: [f64; L],
    poly: [[f64; L]; 4],
    /// The path piece: its ends and curvature, and the distances outside which the cursor
    /// moves to another piece.
    piece_s0: [f64; L],
    piece_end: [f64; L],
    piece_k0: [f64; L],
    piece_k1: [f64; L],
    piece_slope: [f64; L],
    move_above: [f64; L],
    move_below: [f64; L],
    /// The distances a sample's Taylor step may give for the sample to take the fast path:
    /// inside the profile interval (`x0 <= s <= x1`, else the step failed) and inside the
    /// path piece (`move_below <= s < move_above`, else the cursor moves). One test of every
    /// lane against this window replaces the two tests, and a lane outside it takes both.
    window_lo: [f64; L],
    window_hi: [f64; L],
}

impl<const L: usize> LaneMarch<L> {
    /// Every lane loaded from its marcher.
    fn new(marchers: &[Marcher<'_>; L], profiles: &[&Hermite; L], plans: &[&Plan; L]) -> Self {
        let mut state = Self {
            t0: [0.0; L],
            s0: [0.0; L],
            c: [[0.0; L]; 5],
            s_prev: [0.0; L],
            x0: [0.0; L],
            x1: [0.0; L],
            next_node_t: [0.0; L],
            poly: [[0.0; L]; 4],
            piece_s0: [0.0; L],
            piece_end: [0.0; L],
            piece_k0: [0.0; L],
            piece_k1: [0.0; L],
            piece_slope: [0.0; L],
            move_above: [0.0; L],
            move_below: [0.0; L],
            window_lo: [0.0; L],
            window_hi: [0.0; L],
        };
        for (l, m) in marchers.iter().enumerate() {
            state.load_interval(l, m, profiles[l], plans[l]);
            state.load_anchor(l, m);
            state.load_piece(l, m);
        }
        state
    }

    /// Loads lane `l`'s interval from its marcher.
    fn load_interval(&mut self, l: usize, m: &Marcher<'_>, p: &Hermite, plan: &Plan) {
        let i = m.i;
        self.x0[l] = p.x[i];
        self.x1[l] = p.x[i + 1];
        self.next_node_t[l] = if i + 2 < p.x.len() {
            plan.node_t[i + 1]
        } else {
            f64::INFINITY
        };
        for (k, coefficient) in plan.poly[i].iter().enumerate() {
            self.poly[k][l] = *coefficient;
        }
        self.update_window(l);
    }

    /// Lane `l`'s window from its interval and path piece: `s < move_above` is
    /// `s <= move_above.next_down()`, so both ends of the window are inclusive.
    fn update_window(&mut self, l: usize) {
        self.window_lo[l] = self.x0[l].max(self.move_below[l]);
        self.window_hi[l] = self.x1[l].min(self.move_above[l].next_down());
    }

    /// Loads lane `l`'s anchor from its marcher.
    fn load_anchor(&mut self, l: usize, m: &Marcher<'_>) {
        self.t0[l] = m.anchor.t0;
        self.s0[l] = m.anchor.s0;
        let c = m.anchor.c.unwrap_or([f64::NAN; 5]);
        for (k, coefficient) in c.iter().enumerate() {
            self.c[k][l] = *coefficient;
        }
        self.s_prev[l] = m.s_prev;
    }

    /// Loads lane `l`'s path piece from its marcher's cursor.
    fn load_piece(&mut self, l: usize, m: &Marcher<'_>) {
        let (index, piece, count) = m.cursor.piece();
        self.piece_s0[l] = piece.s0;
        self.piece_end[l] = piece.end();
        self.piece_k0[l] = piece.k0;
        self.piece_k1[l] = piece.k1;
        self.piece_slope[l] = piece.slope;
        // The cursor's own tests: forward while `i + 1 < count && s >= end`, back while
        // `i > 0 && s < s0`.
        self.move_above[l] = if index + 1 < count {
            piece.end()
        } else {
            f64::INFINITY
        };
        self.move_below[l] = if index > 0 {
            piece.s0
        } else {
            f64::NEG_INFINITY
        };
        self.update_window(l);
    }

    /// Hands lane `l`'s anchor and last sample back to its marcher.
    fn store(&self, l: usize, m: &mut Marcher<'_>) {
        m.anchor = TaylorAnchor {
            s0: self.s0[l],
            t0: self.t0[l],
            c: (!self.c[0][l].is_nan()).then(|| std::array::from_fn(|k| self.c[k][l])),
        };
        m.s_prev = self.s_prev[l];
    }
}

/// Samples staged in lane order before they leave a lane march.
const STAGED: usize = 64;

/// A block of samples in lane order: `staged[k][j][l]` is sample `j` of the block in lane
/// `l` of output `k` (`s`, `v`, `a_roll`, `a_pitch`), each row on a cache line of its own.
type Staged<const L: usize> = CacheAligned<[[[f64; L]; STAGED]; 4]>;

/// Where a lane march's samples go, a staged block at a time.
trait LaneSink<const L: usize> {
    /// Takes the first `count` rows of `staged`, samples `first..first + count`.
    fn take(&mut self, staged: &Staged<L>, first: usize, count: usize);
}

/// Writes `rows[..count]`, lane by lane, to `buffers[l][first..first + count]`: the lanes'
/// buffers may lie a multiple of the page size apart, and writing all of them sample by
/// sample would make them compete for the same cache sets.
#[inline(always)]
fn write_lanes<const L: usize>(
    buffers: &mut [&mut [f64]; L],
    rows: &[[f64; L]; STAGED],
    first: usize,
    count: usize,
) {
    for (l, buffer) in buffers.iter_mut().enumerate() {
        for (value, row) in buffer[first..first + count].iter_mut().zip(rows) {
            *value = row[l];
        }
    }
}

/// Each lane's four sample buffers over the joint samples (`s`, `v`, `a_roll`, `a_pitch`,
/// by lane), written in full.
struct WriteAll<'o, const L: usize> {
    buffers: [[&'o mut [f64]; L]; 4],
}

impl<const L: usize> LaneSink<L> for WriteAll<'_, L> {
    // Inlined into each vector unit's march, so that the transposition is compiled for it.
    #[inline(always)]
    fn take(&mut self, staged: &Staged<L>, first: usize, count: usize) {
        for (buffers, rows) in self.buffers.iter_mut().zip(staged.iter()) {
            write_lanes(buffers, rows, first, count);
        }
    }
}

/// The simulation of the lanes, fed the inputs as they are marched; only the distances are
/// written out (the metrics' distances are looked up in them).
struct Simulate<'f, 's, 'a, 'o> {
    feed: &'f mut LaneFeed<'s, 'a>,
    s: [&'o mut [f64]; LANES],
    /// The last inputs taken, `[a_roll, a_pitch]` by lane: the first step past the joint
    /// samples starts from them.
    last: [[f64; LANES]; 2],
}

impl LaneSink<LANES> for Simulate<'_, '_, '_, '_> {
    #[inline(always)]
    fn take(&mut self, staged: &Staged<LANES>, first: usize, count: usize) {
        write_lanes(&mut self.s, &staged[0], first, count);
        let [_, _, roll, pitch] = &staged.0;
        self.feed.feed(&roll[..count], &pitch[..count]);
        self.last = [roll[count - 1], pitch[count - 1]];
    }
}

/// The runs of a lane march, lane by lane.
struct LaneRuns<'r, 'a, const L: usize> {
    profiles: [&'r Hermite; L],
    plans: [&'r Plan; L],
    marchers: &'r mut [Marcher<'a>; L],
    dt: f64,
    /// Each lane's path length (the lanes of a random design may drive different roads).
    len: [f64; L],
}

/// Samples `0..samples` of every lane: [`Marcher::sample`] lane by lane, with the node
/// crossings, failed Taylor steps and path-piece changes (a few per hundred samples) done by
/// each lane's own marcher.
// Each lane loop reads and writes several arrays at the lane's index.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn march_lanes<const L: usize, S: LaneSink<L>>(
    runs: &mut LaneRuns<'_, '_, L>,
    state: &mut LaneMarch<L>,
    out: &mut S,
    samples: usize,
) {
    let (dt, len) = (runs.dt, runs.len);
    let mut staged: Staged<L> = CacheAligned([[[0.0; L]; STAGED]; 4]);
    // `n` as a float, counted rather than converted at every sample (exact below 2^53).
    let mut sample_number = -1.0;
    for n in 0..samples {
        sample_number += 1.0;
        let t = sample_number * dt;
        if any::<L>(|l| t >= state.next_node_t[l]) {
            for l in 0..L {
                // Only a lane at or past its next node moves (`enter_interval`'s own test);
                // the others' marchers are brought up to date at the end of the march.
                if t < state.next_node_t[l] {
                    continue;
                }
                let m = &mut runs.marchers[l];
                state.store(l, m);
                if m.enter_interval(runs.profiles[l], runs.plans[l], t) {
                    state.load_interval(l, m, runs.profiles[l], runs.plans[l]);
                    state.load_anchor(l, m);
                }
            }
        }
        let mut s: [f64; L] = [0.0; L];
        // Whether a lane may have left its path piece: at the first sample, and where a lane
        // left its window (inside it, a sample is inside the piece, clamped to the road's end
        // or not).
        let mut check_piece = n == 0;
        if n > 0 {
            s = lanes(|l| {
                let c = std::array::from_fn(|k| state.c[k][l]);
                taylor_distance(state.s0[l], &c, t - state.t0[l])
            });
            // `&` rather than `&&` throughout: tests of every lane at once, without branches.
            let inside = |l: usize, s: &[f64; L], lo: &[f64; L], hi: &[f64; L]| {
                (s[l] >= lo[l]) & (s[l] <= hi[l])
            };
            if any::<L>(|l| !inside(l, &s, &state.window_lo, &state.window_hi)) {
                for l in 0..L {
                    // A step that failed: NaN (no coefficients) or outside the interval.
                    if !inside(l, &s, &state.x0, &state.x1) {
                        let m = &mut runs.marchers[l];
                        m.s_prev = state.s_prev[l];
                        s[l] = m.solve_distance(runs.profiles[l], runs.plans[l], t, len[l]);
                    }
                }
                check_piece = true;
            }
            s = lanes(|l| s[l].min(len[l]));
        }
        if check_piece && any::<L>(|l| (s[l] >= state.move_above[l]) | (s[l] < state.move_below[l]))
        {
            for (l, m) in runs.marchers.iter_mut().enumerate() {
                m.cursor.kappa(s[l]);
                state.load_piece(l, m);
            }
        }
        // The piece's curvature, as `Piece::kappa` computes it (the past-the-end test first),
        // as selections rather than branches.
        let kappa: [f64; L] = lanes(|l| {
            let inside = state.piece_k0[l] + state.piece_slope[l] * (s[l] - state.piece_s0[l]);
            let before = if s[l] <= state.piece_s0[l] {
                state.piece_k0[l]
            } else {
                inside
            };
            if s[l] >= state.piece_end[l] {
                state.piece_k1[l]
            } else {
                before
            }
        });
        let u: [f64; L] = lanes(|l| s[l] - state.x0[l]);
        let mut v = [0.0; L];
        let mut a_pitch = [0.0; L];
        for l in 0..L {
            let poly = std::array::from_fn(|k| state.poly[k][l]);
            let (value, dvds) = poly_eval(&poly, u[l]);
            v[l] = value;
            a_pitch[l] = -value * dvds;
        }
        let a_roll: [f64; L] = lanes(|l| v[l] * v[l] * kappa[l]);
        state.s_prev = s;
        if (n + 1).is_multiple_of(ANCHOR_EVERY) {
            // Every lane re-anchors at this sample (the same test as the single march's).
            for l in 0..L {
                let poly = std::array::from_fn(|k| state.poly[k][l]);
                let (speed, c) = taylor(&poly, u[l]);
                state.t0[l] = t;
                state.s0[l] = state.x0[l] + u[l];
                for (k, coefficient) in c.iter().enumerate() {
                    state.c[k][l] = *coefficient;
                }
                // No coefficients where the speed is not positive (the single march's
                // `None`): NaN makes the next Taylor step fail.
                state.c[0][l] = if speed > 0.0 { c[0] } else { f64::NAN };
            }
        }
        let row = n % STAGED;
        for (staged, values) in staged.iter_mut().zip([s, v, a_roll, a_pitch]) {
            staged[row] = values;
        }
        if row == STAGED - 1 || n + 1 == samples {
            out.take(&staged, n + 1 - (row + 1), row + 1);
        }
    }
}

/// [`march_lanes`] compiled for the widest vector unit this CPU has; the samples do not
/// depend on which one runs (each computes the same operations, and `mul_add` is a fused
/// multiply-add in every variant: an instruction, or the C library's `fma`).
fn march_lanes_dispatch<S: LaneSink<LANES>>(
    runs: &mut LaneRuns<'_, '_, LANES>,
    state: &mut LaneMarch<LANES>,
    out: &mut S,
    samples: usize,
) {
    VectorUnit::detect().run(
        #[inline(always)]
        || march_lanes(runs, state, out, samples),
    )
}

/// Marches samples `0..joint` of every lane into `sink`, lane `l` driving `paths[l]` with
/// `profiles[l]` (spare lanes repeat the last run), and returns the real lanes' marchers,
/// each where its lane's march stands after them.
fn march_joint<'a, S: LaneSink<LANES>>(
    paths: &[&'a Path],
    profiles: &[&Hermite],
    plans: &[Plan],
    dt: f64,
    joint: usize,
    sink: &mut S,
) -> [Marcher<'a>; LANES] {
    let count = profiles.len();
    let lane = |l: usize| l.min(count - 1);
    let lane_profiles: [&Hermite; LANES] = std::array::from_fn(|l| profiles[lane(l)]);
    let lane_plans: [&Plan; LANES] = std::array::from_fn(|l| &plans[lane(l)]);
    let lane_paths: [&Path; LANES] = std::array::from_fn(|l| paths[lane(l)]);
    let mut marchers: [Marcher<'_>; LANES] =
        std::array::from_fn(|l| Marcher::new(lane_paths[l], lane_profiles[l], lane_plans[l]));
    let mut state = LaneMarch::new(&marchers, &lane_profiles, &lane_plans);
    let mut runs = LaneRuns {
        profiles: lane_profiles,
        plans: lane_plans,
        marchers: &mut marchers,
        dt,
        len: lane_paths.map(Path::length),
    };
    march_lanes_dispatch(&mut runs, &mut state, sink, joint);
    for (l, m) in marchers.iter_mut().enumerate() {
        state.store(l, m);
    }
    marchers
}

/// The plans of `profiles` on `paths` (their buffers sized and their breakpoints set) and
/// the number of samples they all have.
fn plans(
    paths: &[&Path],
    profiles: &[&Hermite],
    dt: f64,
    outs: &mut [&mut InputBuffers],
) -> (Vec<Plan>, usize) {
    let plans: Vec<Plan> = profiles
        .iter()
        .zip(paths)
        .zip(outs.iter_mut())
        .map(|((p, path), out)| Plan::new(path, p, dt, out))
        .collect();
    let joint = plans.iter().map(|p| p.n_last + 1).min().expect("runs");
    (plans, joint)
}

/// Slices of `len` for the spare lanes past `count` runs, which repeat the last run.
fn spare(count: usize, len: usize) -> Vec<Vec<f64>> {
    (count..LANES).map(|_| vec![0.0; len]).collect()
}

/// One slice per lane.
fn by_lane<'o>(slices: impl Iterator<Item = &'o mut [f64]>) -> [&'o mut [f64]; LANES] {
    <[&mut [f64]; LANES]>::try_from(slices.collect::<Vec<_>>())
        .unwrap_or_else(|_| unreachable!("a slice per lane"))
}

/// Marches up to [`LANES`] runs, run `k` driving `paths[k]` with `profiles[k]` into
/// `outs[k]`, with exactly the samples and breakpoints that [`march_distance`] gives each.
pub(crate) fn march_distance_lanes(
    paths: &[&Path],
    profiles: &[&Hermite],
    dt: f64,
    outs: &mut [&mut InputBuffers],
) {
    let count = profiles.len();
    assert!(
        count <= LANES && outs.len() == count && paths.len() == count,
        "at most {LANES} runs, one path and one buffer each"
    );
    if count < 2 {
        for ((p, path), out) in profiles.iter().zip(paths).zip(outs.iter_mut()) {
            march_distance(path, p, dt, out);
        }
        return;
    }
    let (plans, joint) = plans(paths, profiles, dt, outs);
    let mut spares: [Vec<Vec<f64>>; 4] = std::array::from_fn(|_| spare(count, joint));
    let mut parts: Vec<Samples<'_>> = outs.iter_mut().map(|out| Samples::of(out)).collect();
    let mut marchers = {
        let mut slices: [Vec<&mut [f64]>; 4] = Default::default();
        for samples in parts.iter_mut() {
            let Samples {
                s,
                v,
                a_roll,
                a_pitch,
            } = samples;
            for (list, buffer) in slices.iter_mut().zip([s, v, a_roll, a_pitch]) {
                list.push(&mut buffer[..joint]);
            }
        }
        for (list, spare) in slices.iter_mut().zip(spares.iter_mut()) {
            list.extend(spare.iter_mut().map(|b| &mut b[..]));
        }
        let buffers = slices.map(|list| by_lane(list.into_iter()));
        march_joint(
            paths,
            profiles,
            &plans,
            dt,
            joint,
            &mut WriteAll { buffers },
        )
    };
    // Each run's samples past the shortest run's end.
    for (l, (p, samples)) in profiles.iter().zip(parts.iter_mut()).enumerate() {
        marchers[l].march(p, &plans[l], joint, dt, samples);
    }
    for (plan, out) in plans.into_iter().zip(outs.iter_mut()) {
        plan.finish(out);
    }
}

/// Marches up to [`LANES`] runs as [`march_distance_lanes`] does and simulates run `k` with
/// `sims[k]` in lanes as their samples are marched, so that the inputs are used while they
/// are still in the cache and only the distances are written out. Each result is the one
/// `sims[k].run` gives the run's inputs, to the bit. Afterwards each buffer holds its run's
/// distances and breakpoints; its other samples are working space. The runs' simulators
/// must share their step (`dt`).
pub(crate) fn march_and_simulate_lanes(
    paths: &[&Path],
    profiles: &[&Hermite],
    sims: &[&Simulator],
    outs: &mut [&mut InputBuffers],
) -> Vec<Result<RunMetrics, SimError>> {
    let count = profiles.len();
    assert!(
        count <= LANES && outs.len() == count && paths.len() == count && sims.len() == count,
        "at most {LANES} runs, one path, simulator and buffer each"
    );
    let dt = sims[0].settings().dt;
    assert!(
        sims.iter()
            .all(|s| s.settings().dt.to_bits() == dt.to_bits()),
        "the lanes share their step"
    );
    let alone = |k: usize, out: &mut InputBuffers| {
        march_distance(paths[k], profiles[k], dt, out);
        sims[k].run(&out.excitation(), &mut ())
    };
    if count < 2 {
        return outs
            .iter_mut()
            .enumerate()
            .map(|(k, out)| alone(k, out))
            .collect();
    }
    // Marched together, simulated one by one: for simulators that cannot share lanes, or (below) inputs
    // that cannot go in lanes.
    let apart = |outs: &mut [&mut InputBuffers]| -> Vec<Result<RunMetrics, SimError>> {
        march_distance_lanes(paths, profiles, dt, outs);
        outs.iter()
            .zip(sims)
            .map(|(out, sim)| sim.run(&out.excitation(), &mut ()))
            .collect()
    };
    if !lanes_compatible(sims) {
        return apart(outs);
    }
    let (plans, joint) = plans(paths, profiles, dt, outs);
    let mut parts: Vec<(Samples<'_>, [&[Breakpoint]; 2])> =
        outs.iter_mut().map(|out| parts(out)).collect();
    let lane = |l: usize| l.min(count - 1);
    let breakpoints = std::array::from_fn(|l| parts[lane(l)].1);
    let lane_sims = std::array::from_fn(|l| sims[lane(l)]);
    let Some(mut feed) = LaneFeed::new(lane_sims, breakpoints, joint) else {
        // Breakpoints that are not finite or not in time order (`run` reports them).
        drop(parts);
        for (plan, out) in plans.into_iter().zip(outs.iter_mut()) {
            plan.finish(out);
        }
        return apart(outs);
    };
    let mut spare_s = spare(count, joint);
    let s = by_lane(
        parts
            .iter_mut()
            .map(|(samples, _)| &mut samples.s[..joint])
            .chain(spare_s.iter_mut().map(|b| &mut b[..])),
    );
    let mut sink = Simulate {
        feed: &mut feed,
        s,
        last: [[0.0; LANES]; 2],
    };
    let mut marchers = march_joint(paths, profiles, &plans, dt, joint, &mut sink);
    let [last_roll, last_pitch] = sink.last;
    // Each run's samples past the shortest run's end, stepped by the single-run loop from
    // the last joint sample on.
    let mut results = Vec::with_capacity(count);
    for (l, (samples, [roll, pitch])) in parts.iter_mut().enumerate() {
        marchers[l].march(profiles[l], &plans[l], joint, dt, samples);
        samples.a_roll[joint - 1] = last_roll[l];
        samples.a_pitch[joint - 1] = last_pitch[l];
        let exc = Excitation {
            dt,
            roll: Channel {
                samples: samples.a_roll,
                breakpoints: roll,
            },
            pitch: Channel {
                samples: samples.a_pitch,
                breakpoints: pitch,
            },
        };
        results.push(feed.finish_lane(l, &exc));
    }
    drop(parts);
    // A lane that diverged or has a sample that is not finite is rerun alone for its error.
    plans
        .into_iter()
        .zip(outs.iter_mut())
        .zip(results)
        .enumerate()
        .map(|(k, ((plan, out), result))| {
            plan.finish(out);
            result.unwrap_or_else(|| alone(k, out))
        })
        .collect()
}

/// Root of an increasing `f` on `[lo, hi]` with `f(lo) <= 0 <= f(hi)`, by Newton steps
/// that fall back to bisection whenever they would leave the bracket.
pub(crate) fn solve_increasing(
    mut lo: f64,
    mut hi: f64,
    guess: f64,
    f: impl Fn(f64) -> (f64, f64),
) -> f64 {
    let mut x = guess.clamp(lo, hi);
    for _ in 0..200 {
        let (fx, dfx) = f(x);
        if fx == 0.0 {
            return x;
        }
        if fx > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let mut next = if dfx > 0.0 { x - fx / dfx } else { f64::NAN };
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - x).abs() <= 4.0 * f64::EPSILON * x.abs().max(1.0)
            || hi - lo <= f64::EPSILON * x.abs().max(1.0)
        {
            return next;
        }
        x = next;
    }
    x
}
