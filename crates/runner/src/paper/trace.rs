//! Time histories simulated again in-process (the same configuration, inputs and seed as
//! the stored run) and drawn as figures.

use super::*;
use crate::plot;
use crate::study::{RunConfig, Study};
use anyhow::Result;
use slosh_core::{Channel, Excitation, History, RunMetrics, SimError, Simulator};
use slosh_sampler::{InputBuffers, rng_from_seed};
use std::path::Path;

// In-process simulation
// ---------------------------------------------------------------------------------------

/// One run's full time history.
pub(super) struct Trace {
    pub(super) t: Vec<f64>,
    pub(super) a_pitch: Vec<f64>,
    pub(super) a_roll: Vec<f64>,
    pub(super) forces_kn: [Vec<f64>; 4],
    pub(super) lf: Vec<f64>,
    pub(super) lr: Vec<f64>,
    pub(super) theta_roll_deg: Vec<f64>,
    pub(super) theta_pitch_deg: Vec<f64>,
    pub(super) outcome: Result<RunMetrics, SimError>,
}

/// Simulates one configuration, as a study run does (same plant, inputs and seed).
/// `zero_pitch` replaces the pitch input by zeros (a roll-plane-only run).
pub(super) fn simulate_config(
    config: &RunConfig,
    dir: &Path,
    seed: u64,
    zero_pitch: bool,
) -> Result<Trace> {
    let (model, maneuver) = config.build(dir).map_err(anyhow::Error::msg)?;
    let sim = Simulator::new(&model, config.solver)?;
    let mut buf = InputBuffers::default();
    let mut rng = rng_from_seed(seed);
    maneuver.generate(config.solver.dt, &mut rng, &mut buf)?;
    let zeros = vec![0.0; buf.len()];
    let mut exc = buf.excitation();
    if zero_pitch {
        exc = Excitation {
            dt: exc.dt,
            roll: exc.roll,
            pitch: Channel::smooth(&zeros),
        };
    }
    let mut h = History::default();
    let outcome = sim.run(&exc, &mut h);
    let s = &h.samples;
    let n = s.len();
    let col =
        |f: &dyn Fn(&slosh_core::StepOutput) -> f64| -> Vec<f64> { s.iter().map(f).collect() };
    Ok(Trace {
        t: col(&|o| o.t),
        a_pitch: if zero_pitch {
            zeros[..n].to_vec()
        } else {
            buf.a_pitch[..n].to_vec()
        },
        a_roll: buf.a_roll[..n].to_vec(),
        forces_kn: std::array::from_fn(|k| col(&|o| o.forces[k] / 1e3)),
        lf: col(&|o| o.lltr_front),
        lr: col(&|o| o.lltr_rear),
        theta_roll_deg: col(&|o| o.roll[2].to_degrees()),
        theta_pitch_deg: col(&|o| o.pitch[2].to_degrees()),
        outcome,
    })
}

pub(super) fn simulate_run(study: &Study, run: u64) -> Result<Trace> {
    let p = study.design.point(run);
    let config = study.config_for(&p.factors).map_err(anyhow::Error::msg)?;
    simulate_config(&config, &study.dir(), p.seed, false)
}

pub(super) fn draw_history(
    out: &Path,
    file: &str,
    title: &str,
    tr: &Trace,
    r: &mut Report,
) -> Result<()> {
    let f = &tr.forces_kn;
    plot::plot_history(
        &out.join(file),
        title,
        &tr.t,
        [&f[0], &f[1], &f[2], &f[3]],
        &tr.lf,
        &tr.lr,
    )?;
    r.figures += 1;
    Ok(())
}
