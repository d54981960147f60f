//! Braking in a turn: the manoeuvre built from its keys.

use slosh_core::Breakpoint;

use crate::inputs::InputBuffers;
use crate::path::{Direction, Path};
use crate::speed::ProfileStats;

/// A validated brake-in-turn manoeuvre.
#[derive(Debug, Clone, PartialEq)]
pub struct BrakeInTurn {
    /// Speed until braking, m/s.
    pub initial_speed: f64,
    /// Deceleration, m/s^2.
    pub deceleration: f64,
    /// Radius of the arc, m.
    pub radius: f64,
    /// Turn direction.
    pub direction: Direction,
    /// Lead-in straight, m.
    pub lead_in: f64,
    /// Entry transition, m.
    pub transition: f64,
    /// Distance along the path where braking starts, m.
    pub brake_distance: f64,
    /// Time at which braking starts, s.
    pub brake_time: f64,
    /// Run length, s.
    pub duration: f64,
    /// Lead-in, transition and arc.
    pub path: Path,
}

/// Phase of a brake-in-turn, with the side of a jump we evaluate on.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

impl BrakeInTurn {
    /// Time of the stop (infinite without deceleration), s.
    pub fn stop_time(&self) -> f64 {
        if self.deceleration > 0.0 {
            self.brake_time + self.initial_speed / self.deceleration
        } else {
            f64::INFINITY
        }
    }

    /// `(s, v, a_pitch)` at `t`, closed form; `side` picks the one-sided value at a jump.
    fn kinematics(&self, t: f64, side: Side) -> (f64, f64, f64) {
        let (v0, d, tb, ts) = (
            self.initial_speed,
            self.deceleration,
            self.brake_time,
            self.stop_time(),
        );
        let before_brake = match side {
            Side::Left => t <= tb,
            Side::Right => t < tb,
        };
        let stopped = match side {
            Side::Left => t > ts,
            Side::Right => t >= ts,
        };
        if before_brake {
            (v0 * t, v0, 0.0)
        } else if stopped {
            (self.brake_distance + v0 * v0 / (2.0 * d), 0.0, 0.0)
        } else {
            let tau = t - tb;
            (
                self.brake_distance + v0 * tau - 0.5 * d * tau * tau,
                v0 - d * tau,
                d,
            )
        }
    }

    /// The time at which the vehicle reaches distance `s`, if it does.
    fn time_at(&self, s: f64) -> Option<f64> {
        let (v0, d) = (self.initial_speed, self.deceleration);
        if s <= self.brake_distance {
            return Some(s / v0);
        }
        let ds = s - self.brake_distance;
        if d == 0.0 {
            return Some(self.brake_time + ds / v0);
        }
        let disc = v0 * v0 - 2.0 * d * ds;
        // Reached exactly at the stop counts as not passing it.
        (disc > 0.0).then(|| self.brake_time + 2.0 * ds / (v0 + disc.sqrt()))
    }

    pub(super) fn generate(&self, dt: f64, out: &mut InputBuffers) -> ProfileStats {
        let n_last = (self.duration / dt + 1e-9).floor() as usize;
        out.reset(dt, n_last + 1);
        let mut cur = self.path.cursor();
        for n in 0..=n_last {
            let t = n as f64 * dt;
            let (s, v, ap) = self.kinematics(t, Side::Right);
            out.push(s, v, v * v * cur.kappa(s), ap);
        }
        let t_end = n_last as f64 * dt;
        let inside = |t: f64| t > 0.0 && t <= t_end;
        // Roll: ends of the transition (kinks, or one step) and braking onset (kink of v^2).
        // Events carry their exact distance, so the one-sided curvatures are looked up at
        // the piece boundary itself rather than at a rounded `s(t)`.
        let mut roll_events: Vec<(f64, f64)> = [self.lead_in, self.lead_in + self.transition]
            .into_iter()
            .filter_map(|s| self.time_at(s).map(|t| (t, s)))
            .collect();
        roll_events.push((self.brake_time, self.brake_distance));
        roll_events.sort_by(|a, b| a.0.total_cmp(&b.0));
        roll_events.dedup_by(|a, b| (a.0 - b.0).abs() <= 1e-12 * b.0.abs().max(1.0));
        for (t, s) in roll_events.into_iter().filter(|&(t, _)| inside(t)) {
            let (_, v, _) = self.kinematics(t, Side::Left);
            let (kb, ka) = (self.path.kappa_left(s), self.path.kappa(s));
            out.roll_breakpoints.push(Breakpoint {
                t,
                before: v * v * kb,
                after: v * v * ka,
            });
        }
        for t in [self.brake_time, self.stop_time()] {
            if inside(t) && self.deceleration > 0.0 {
                out.pitch_breakpoints.push(Breakpoint {
                    t,
                    before: self.kinematics(t, Side::Left).2,
                    after: self.kinematics(t, Side::Right).2,
                });
            }
        }
        ProfileStats::of(&out.v)
    }
}
