//! The response of a compartment's shallow water to a prescribed motion of a tank that does
//! not rotate (`slosh liquid --motion --model shallow`).

use super::{PitchInputs, STEP, Shallow};
use crate::error::ParamError;
use crate::liquid::motion::Motion;
use crate::liquid::{Loads, ResponseRow};

/// Refuses a motion with a lateral input: the shallow-water liquid is the pitch plane.
fn pitch_only(motion: &Motion) -> Result<(), ParamError> {
    let (_, a_r) = motion.largest_inputs();
    if a_r != 0.0 {
        return Err(ParamError::new(
            "a_r",
            a_r,
            "0: the shallow-water liquid is the pitch plane (use another model for a lateral \
             motion)",
        ));
    }
    Ok(())
}

/// A response row of the loads `loads` at `t`.
fn row(t: f64, loads: Loads) -> ResponseRow {
    ResponseRow {
        t,
        force: loads.force,
        loads,
    }
}

impl Shallow {
    /// The response to `motion` (its `a_r` must be 0: the model is the pitch plane) of a tank
    /// that does not rotate, sampled every `dt`, in steps of at most [`STEP`] that end on
    /// every sample.
    pub fn respond(
        &self,
        motion: &Motion,
        gravity: f64,
        dt: f64,
    ) -> Result<Vec<ResponseRow>, ParamError> {
        self.respond_with_step(motion, gravity, dt, STEP)
    }

    /// [`Self::respond`] in steps of at most `step`; a `step` longer than `dt` is taken as a
    /// whole number of samples (rounded, the inputs at its middle) and its loads are held
    /// over its samples, as the vehicle takes them (docs/model.md §17).
    pub fn respond_with_step(
        &self,
        motion: &Motion,
        gravity: f64,
        dt: f64,
        step: f64,
    ) -> Result<Vec<ResponseRow>, ParamError> {
        if step > dt {
            return self.respond_held(motion, gravity, dt, step);
        }
        pitch_only(motion)?;
        let mut liquid = self.clone();
        let inner = (dt / step).ceil().max(1.0) as usize;
        let h = dt / inner as f64;
        let samples = (motion.duration() / dt).round() as usize;
        let mut rows = Vec::with_capacity(samples + 1);
        // At rest before the motion.
        rows.push(row(0.0, liquid.loads()));
        let total = samples * inner;
        // One step past the end: the loads lag the state by a step.
        for k in 0..=total {
            let t = k as f64 * h;
            let (a_p, _) = motion.at((t + 0.5 * h).min(motion.duration()), true);
            liquid.step(PitchInputs::level(a_p, gravity), h);
            if k >= 1 && k % inner == 0 {
                rows.push(row(t, liquid.loads()));
            }
        }
        Ok(rows)
    }

    /// [`Self::respond_with_step`] for a `step` of several samples: the loads after each step
    /// (those at its start, a step behind the state) held over its samples.
    fn respond_held(
        &self,
        motion: &Motion,
        gravity: f64,
        dt: f64,
        step: f64,
    ) -> Result<Vec<ResponseRow>, ParamError> {
        pitch_only(motion)?;
        let mut liquid = self.clone();
        let per_step = ((step / dt).round() as usize).max(1);
        let h = per_step as f64 * dt;
        let samples = (motion.duration() / dt).round() as usize;
        let mut rows = Vec::with_capacity(samples + 1);
        rows.push(row(0.0, liquid.loads()));
        let mut next = 1;
        let mut j = 0;
        while next <= samples {
            let t = j as f64 * h;
            let (a_p, _) = motion.at((t + 0.5 * h).min(motion.duration()), true);
            liquid.step(PitchInputs::level(a_p, gravity), h);
            let loads = liquid.loads();
            while next <= samples && next < (j + 1) * per_step {
                rows.push(row(next as f64 * dt, loads));
                next += 1;
            }
            j += 1;
        }
        Ok(rows)
    }
}
