//! The report's numbers and its text.

use super::{Answer, VARIANTS, answers};
use crate::budget::round_sig;
use crate::study::Study;
use anyhow::{Context, Result, anyhow};
use slosh_core::statics::Liquid;
use std::fmt::Write as _;

/// Runs at LLTR this close to 1 sit at 1 (a wheel lifted).
const AT_ONE: f64 = 1.0 - 1e-12;

/// The report counts the cells with an axle unloaded from this radius on, m.
const UNLOAD_RADIUS: f64 = 100.0;

/// Everything the report states.
pub(crate) struct Report {
    pub(crate) radii: Vec<f64>,
    pub(crate) fills: Vec<f64>,
    /// Per variant of [`VARIANTS`], sloshing cargo: `[fill][radius]`.
    pub(crate) grids: Vec<Vec<Vec<Answer>>>,
    /// Rigid cargo: `[fill][radius]`.
    pub(crate) rigid: Vec<Vec<Answer>>,
    /// Per variant: runs at LLTR 1, runs with an axle unloaded, runs.
    brake: Vec<(usize, usize, usize)>,
    /// Per fill: the exact static rollover threshold with the liquid at rest in its tilted
    /// tank and frozen, g.
    srt: Vec<(f64, f64)>,
    /// The braking study's deceleration range.
    deceleration: (f64, f64),
}

fn index_of(study: &Study, key: &str) -> Result<usize> {
    study
        .factors
        .iter()
        .position(|f| f.key == key)
        .ok_or_else(|| anyhow!("{}: no factor {key}", study.path.display()))
}

impl Report {
    pub(crate) fn compute(
        radius: &Study,
        brake: &Study,
        brake_runs: u64,
        threads: usize,
    ) -> Result<Self> {
        let (ri, fi, ci) = (
            index_of(radius, "maneuver.radius")?,
            index_of(radius, "tank.fill")?,
            index_of(radius, "tank.cargo")?,
        );
        let chosen = answers(radius, &VARIANTS[0], u64::MAX, threads)?;
        let levels = |i: usize| -> Vec<f64> {
            let mut v: Vec<f64> = chosen.iter().map(|(f, _)| f[i]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let (radii, fills) = (levels(ri), levels(fi));
        let place = |factors: &[f64]| -> Option<(usize, usize)> {
            let r = radii.iter().position(|&v| v == factors[ri])?;
            let f = fills.iter().position(|&v| v == factors[fi])?;
            Some((f, r))
        };
        let empty = Answer {
            lltr_max: f64::NAN,
            axle_unload: false,
            axle_load_min_front: f64::NAN,
            axle_load_min_rear: f64::NAN,
        };
        let mut grids = Vec::new();
        let mut rigid = vec![vec![empty; radii.len()]; fills.len()];
        for (k, variant) in VARIANTS.iter().enumerate() {
            let mut grid = vec![vec![empty; radii.len()]; fills.len()];
            let runs = if k == 0 {
                chosen.clone()
            } else {
                answers(radius, variant, u64::MAX, threads)?
            };
            for (factors, answer) in runs {
                let (f, r) = place(&factors).context("a run off the radius study's grid")?;
                // The cargo factor's levels are sloshing (0) and rigid (1).
                if factors[ci] == 0.0 {
                    grid[f][r] = answer;
                } else if k == 0 {
                    rigid[f][r] = answer;
                }
            }
            grids.push(grid);
        }
        let di = index_of(brake, "maneuver.deceleration")?;
        let mut counts = Vec::new();
        let mut drawn = Vec::new();
        for variant in &VARIANTS {
            let runs = answers(brake, variant, brake_runs, threads)?;
            counts.push((
                runs.iter().filter(|(_, a)| a.lltr_max >= AT_ONE).count(),
                runs.iter().filter(|(_, a)| a.axle_unload).count(),
                runs.len(),
            ));
            drawn = runs.into_iter().map(|(f, _)| f[di]).collect();
        }
        let mut srt = Vec::new();
        for &fill in &fills {
            let mut tank = radius.base.tank;
            tank.set_fill(fill);
            let tanker = tank.geometric_tanker(&radius.base.vehicle)?;
            srt.push((
                tanker.rollover_threshold(0.0, Liquid::Sloshing)?.g,
                tanker.rollover_threshold(0.0, Liquid::Frozen)?.g,
            ));
        }
        let deceleration = (
            drawn.iter().copied().fold(f64::INFINITY, f64::min),
            drawn.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        Ok(Self {
            radii,
            fills,
            grids,
            rigid,
            brake: counts,
            srt,
            deceleration,
        })
    }

    /// The fills at which the peak LLTR of `grid` does not fall from each radius to the
    /// next, with the largest rise.
    fn not_falling(&self, grid: &[Vec<Answer>]) -> Vec<(f64, f64)> {
        self.fills
            .iter()
            .zip(grid)
            .filter_map(|(&fill, row)| {
                let rise = row
                    .windows(2)
                    .map(|w| w[1].lltr_max - w[0].lltr_max)
                    .fold(f64::NEG_INFINITY, f64::max);
                (rise >= 0.0).then_some((fill, rise))
            })
            .collect()
    }

    /// Cells of `grid` at LLTR 1, and cells with an axle unloaded at radii of
    /// [`UNLOAD_RADIUS`] and beyond.
    fn ones_and_unloads(&self, grid: &[Vec<Answer>]) -> (usize, usize) {
        let mut ones = 0;
        let mut unloads = 0;
        for row in grid {
            for (a, &r) in row.iter().zip(&self.radii) {
                ones += usize::from(a.lltr_max >= AT_ONE);
                unloads += usize::from(a.axle_unload && r >= UNLOAD_RADIUS);
            }
        }
        (ones, unloads)
    }

    fn table(&self, grid: &[Vec<Answer>], out: &mut String) {
        let _ = write!(out, "| fill |");
        for r in &self.radii {
            let _ = write!(out, " {} m |", round_sig(*r));
        }
        let _ = write!(out, "\n|---|");
        for _ in &self.radii {
            let _ = write!(out, "---|");
        }
        out.push('\n');
        for (fill, row) in self.fills.iter().zip(grid) {
            let _ = write!(out, "| {} |", round_sig(*fill));
            for a in row {
                let mark = if a.axle_unload { " (u)" } else { "" };
                let _ = write!(out, " {:.3}{mark} |", a.lltr_max);
            }
            out.push('\n');
        }
    }

    /// The report in Markdown.
    pub(crate) fn markdown(&self, seconds: f64, threads: usize, brake_runs: u64) -> String {
        let mut s = String::new();
        let pct = |a: usize, n: usize| 100.0 * a as f64 / n.max(1) as f64;
        let _ = writeln!(
            s,
            "# The validated liquids in the vehicle\n\n\
             Written by `slosh liquids` ({seconds:.0} s on {threads} threads); every number \
             below is computed by it from runs that `slosh run` makes to the same bits. The \
             liquids compared (docs/model.md §17):\n"
        );
        for v in &VARIANTS {
            let _ = writeln!(
                s,
                "- **{}**: `tank.slosh_model = \"{}\"`, `liquid.roll = \"{}\"`, \
                 `liquid.pitch = \"{}\"`;",
                v.name,
                v.slosh_model.as_str(),
                v.liquids.roll.as_str(),
                v.liquids.pitch.as_str()
            );
        }
        let _ = writeln!(
            s,
            "\nand rigid cargo. The default vehicle and tank, braking at 3.5 m/s² from 30 km/h \
             from the start of a constant-radius arc, 20 s (`studies/radius_sensitivity.toml`).\n"
        );
        let _ = writeln!(s, "## Peak LLTR by turn radius and fill\n");
        let _ = writeln!(s, "![peak LLTR by radius](radius.png)\n");
        for (k, v) in VARIANTS.iter().enumerate() {
            let grid = &self.grids[k];
            let (ones, unloads) = self.ones_and_unloads(grid);
            let cells = self.fills.len() * self.radii.len();
            let falling = self.not_falling(grid);
            let _ = writeln!(s, "### Sloshing cargo, {}\n", v.name);
            self.table(grid, &mut s);
            let _ = writeln!(
                s,
                "\n{ones} of {cells} cells at LLTR 1; {unloads} with an axle unloaded (u) at \
                 {UNLOAD_RADIUS} m and beyond. {}\n",
                if falling.is_empty() {
                    "The peak LLTR falls with the radius at every fill.".to_string()
                } else {
                    format!(
                        "The peak LLTR does not fall with the radius at fills {}.",
                        falling
                            .iter()
                            .map(|(f, rise)| {
                                if *rise == 0.0 {
                                    format!("{} (flat)", round_sig(*f))
                                } else {
                                    format!("{} (a rise of up to {rise:.3})", round_sig(*f))
                                }
                            })
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }
            );
        }
        let _ = writeln!(s, "### Rigid cargo\n");
        self.table(&self.rigid, &mut s);
        let _ = writeln!(s);

        let _ = writeln!(
            s,
            "## Brake-in-turn runs at LLTR 1\n\nThe first {} runs of the design of \
             `studies/sensitivity_brake.toml` (radius, fill, deceleration, initial speed and \
             slosh damping drawn; the runs' decelerations span {}–{} m/s²), with each liquid:\n\n\
             | liquid | runs at LLTR 1 | runs with an axle unloaded |\n|---|---|---|",
            brake_runs.min(self.brake.first().map_or(0, |b| b.2 as u64)),
            round_sig(self.deceleration.0),
            round_sig(self.deceleration.1)
        );
        for (v, &(ones, unloads, n)) in VARIANTS.iter().zip(&self.brake) {
            let _ = writeln!(
                s,
                "| {} | {:.1} % ({ones} of {n}) | {:.1} % ({unloads}) |",
                v.name,
                pct(ones, n),
                pct(unloads, n)
            );
        }

        // The rise of the load transfer from slosh at half fill on the widest curve.
        let half = self.fills.iter().position(|&f| f == 0.5);
        let widest = self.radii.len() - 1;
        if let Some(h) = half {
            let rigid = self.rigid[h][widest];
            let _ = writeln!(
                s,
                "\n## The rise of the load transfer from slosh\n\nHalf fill, 3.5 m/s², a {} m \
                 curve, against rigid cargo (peak LLTR {:.4}; smallest rear axle load {:.3} of \
                 static, a longitudinal transfer of {:.3}):\n\n\
                 | liquid | peak LLTR | its rise | longitudinal transfer | its rise |\n\
                 |---|---|---|---|---|",
                round_sig(self.radii[widest]),
                rigid.lltr_max,
                rigid.axle_load_min_rear,
                1.0 - rigid.axle_load_min_rear
            );
            for (k, v) in VARIANTS.iter().enumerate() {
                let a = self.grids[k][h][widest];
                let long = 1.0 - a.axle_load_min_rear;
                let rigid_long = 1.0 - rigid.axle_load_min_rear;
                let _ = writeln!(
                    s,
                    "| {} | {:.4} | {:+.0} % | {long:.3} | {:+.0} % |",
                    v.name,
                    a.lltr_max,
                    100.0 * (a.lltr_max / rigid.lltr_max - 1.0),
                    100.0 * (long / rigid_long - 1.0)
                );
            }
            let chosen = self.grids[0][h][widest];
            let _ = writeln!(
                s,
                "\nOtremba, Romero Navarrete and Lozano Guzmán (2018, *Actuators* 7(3):45) cite \
                 from earlier work a rise of 42 % in the load transfer of a partly filled tanker \
                 from slosh in a combined manoeuvre. With the default liquids the peak LLTR here \
                 rises by {:.0} % and the longitudinal transfer by {:.0} %. The reasons for the \
                 difference: the 42 % is of another tanker, fill and manoeuvre; on a 500 m curve \
                 at 30 km/h the lateral acceleration is 0.14 m/s², so the lateral transfer is \
                 small and the pitch plane's (whose slosh the shallow-water liquid bounds by the \
                 tank's ends and roof) dominates the peak; and the linear pendulums swing without \
                 walls, which is why they overstate it.",
                100.0 * (chosen.lltr_max / rigid.lltr_max - 1.0),
                100.0
                    * ((1.0 - chosen.axle_load_min_rear) / (1.0 - rigid.axle_load_min_rear) - 1.0)
            );
        }

        let _ = writeln!(
            s,
            "\n## Static rollover threshold and dynamic peak\n\nThe exact static rollover \
             threshold of each fill (docs/model.md §13: the liquid at rest in its tilted tank, \
             and frozen) beside the peak LLTR of the braking turn with the default liquids:\n\n\
             | fill | SRT, sloshing (g) | SRT, frozen (g) | peak LLTR at {} m | at {} m | at {} m |\n\
             |---|---|---|---|---|---|",
            round_sig(self.radii[0]),
            round_sig(self.radii[self.radii.len() / 2]),
            round_sig(self.radii[widest])
        );
        for (f, (fill, (sl, fr))) in self.fills.iter().zip(&self.srt).enumerate() {
            let row = &self.grids[0][f];
            let _ = writeln!(
                s,
                "| {} | {sl:.4} | {fr:.4} | {:.3} | {:.3} | {:.3} |",
                round_sig(*fill),
                row[0].lltr_max,
                row[self.radii.len() / 2].lltr_max,
                row[widest].lltr_max
            );
        }
        let _ = writeln!(
            s,
            "\nReproduce: `slosh liquids --out results/liquids`. The liquids' errors against \
             the CFD suite, in the tank's terms and in the vehicle's, are in \
             docs/validation.md."
        );
        s
    }
}
