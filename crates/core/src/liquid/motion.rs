//! A prescribed motion of a tank that does not rotate: its deceleration `a_p(t)` and lateral
//! acceleration `a_r(t)` (the inertial forces per unit mass toward the front and toward
//! `+y`), linear between rows, a time given twice a jump.

use crate::error::ParamError;

/// One row of a motion: time, s; `a_p`, `a_r`, m/s^2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionRow {
    /// Time, s.
    pub t: f64,
    /// Deceleration (inertial force per unit mass toward the front), m/s^2.
    pub a_p: f64,
    /// Lateral acceleration (inertial force per unit mass toward `+y`), m/s^2.
    pub a_r: f64,
}

/// A validated motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    rows: Vec<MotionRow>,
}

/// The largest acceleration a motion may prescribe, m/s^2 (1 g: beyond it no tanker stays on
/// its wheels, and the liquid models were not validated there).
pub const MAX_MOTION_ACCELERATION: f64 = 9.81;

impl Motion {
    /// A motion from its rows, in time order from `t = 0` (a time given twice is a jump; the
    /// tank is at rest before the first row, with the first row's inputs). The error names
    /// the row (from 1) and the column.
    pub fn new(rows: Vec<MotionRow>) -> Result<Self, ParamError> {
        if rows.is_empty() {
            return Err(ParamError::new("motion", f64::NAN, "at least one row"));
        }
        for (i, r) in rows.iter().enumerate() {
            for (column, v) in [("t", r.t), ("a_p", r.a_p), ("a_r", r.a_r)] {
                if !v.is_finite() {
                    return Err(ParamError::new(
                        format!("row {}, column {column}", i + 1),
                        v,
                        "a finite number",
                    ));
                }
            }
            for (column, v) in [("a_p", r.a_p), ("a_r", r.a_r)] {
                if v.abs() > MAX_MOTION_ACCELERATION {
                    return Err(ParamError::new(
                        format!("row {}, column {column}", i + 1),
                        v,
                        format!(
                            "an acceleration of at most {MAX_MOTION_ACCELERATION} m/s^2 in \
                             magnitude (the liquid models' validated range)"
                        ),
                    ));
                }
            }
        }
        if rows[0].t != 0.0 {
            return Err(ParamError::new(
                "row 1, column t",
                rows[0].t,
                "0 (a motion starts at t = 0)",
            ));
        }
        for i in 1..rows.len() {
            if rows[i].t < rows[i - 1].t {
                return Err(ParamError::new(
                    format!("row {}, column t", i + 1),
                    rows[i].t,
                    format!(
                        "times in increasing order (the row before is at {} s)",
                        rows[i - 1].t
                    ),
                ));
            }
            if i >= 2 && rows[i].t == rows[i - 1].t && rows[i - 1].t == rows[i - 2].t {
                return Err(ParamError::new(
                    format!("row {}, column t", i + 1),
                    rows[i].t,
                    "a time given at most twice (a jump)",
                ));
            }
        }
        Ok(Self { rows })
    }

    /// The same motion in one plane only: `a_r` set to 0 (`roll = false`, the pitch plane's
    /// inputs) or `a_p` set to 0 (`roll = true`).
    pub fn in_plane(&self, roll: bool) -> Self {
        let rows = self
            .rows
            .iter()
            .map(|r| MotionRow {
                t: r.t,
                a_p: if roll { 0.0 } else { r.a_p },
                a_r: if roll { r.a_r } else { 0.0 },
            })
            .collect();
        Self { rows }
    }

    /// The largest `|a_p|` and `|a_r|` of the motion, m/s^2.
    pub fn largest_inputs(&self) -> (f64, f64) {
        self.rows.iter().fold((0.0, 0.0), |(p, r), row| {
            (f64::max(p, row.a_p.abs()), f64::max(r, row.a_r.abs()))
        })
    }

    /// The last row's time, s.
    pub fn duration(&self) -> f64 {
        self.rows.last().expect("not empty").t
    }

    /// The inputs `(a_p, a_r)` at `t`; `after` picks the value just after a jump there.
    pub fn at(&self, t: f64, after: bool) -> (f64, f64) {
        let rows = &self.rows;
        if t <= rows[0].t && !(after && rows.len() > 1 && rows[1].t == rows[0].t) {
            return (rows[0].a_p, rows[0].a_r);
        }
        // The last row at or before `t` (on a jump: the first of its two rows, unless
        // `after`).
        let mut k = rows.partition_point(|r| r.t <= t);
        if k == 0 {
            return (rows[0].a_p, rows[0].a_r);
        }
        k -= 1;
        if !after && k >= 1 && rows[k].t == t && rows[k - 1].t == t {
            k -= 1;
        }
        let r0 = rows[k];
        match rows.get(k + 1) {
            Some(r1) if r1.t > r0.t => {
                let w = (t - r0.t) / (r1.t - r0.t);
                (
                    r0.a_p + w * (r1.a_p - r0.a_p),
                    r0.a_r + w * (r1.a_r - r0.a_r),
                )
            }
            _ => (r0.a_p, r0.a_r),
        }
    }

    /// The motion's breakpoints after `t = 0` for a stepper that moves forward in time
    /// ([`NextBreakpoint::after`]).
    pub fn next_breakpoints(&self) -> NextBreakpoint {
        let mut times = self.breakpoints();
        times.retain(|&t| t > 0.0);
        NextBreakpoint { times, next: 0 }
    }

    /// The times at which the inputs jump or kink (every row's time after the first), in
    /// order, without repeats.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut out: Vec<f64> = self.rows.iter().skip(1).map(|r| r.t).collect();
        out.dedup();
        out
    }
}

/// The breakpoints of a motion ahead of a time that only grows: each call moves past those
/// already reached, so a run costs one pass over them rather than a search per step.
#[derive(Debug, Clone)]
pub struct NextBreakpoint {
    times: Vec<f64>,
    next: usize,
}

impl NextBreakpoint {
    /// The first breakpoint later than `t` (by more than 1e-12 s), infinite past the last.
    /// `t` must not decrease from call to call.
    pub fn after(&mut self, t: f64) -> f64 {
        while self.times.get(self.next).is_some_and(|&b| b <= t + 1e-12) {
            self.next += 1;
        }
        self.times.get(self.next).copied().unwrap_or(f64::INFINITY)
    }
}
