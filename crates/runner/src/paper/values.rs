//! The paper's own numbers (its Results section; figure numbers are the paper's): the only
//! values in the report not computed by `slosh paper`.

// ---------------------------------------------------------------------------------------
// The paper's own numbers (its Results section; figure numbers are the paper's). These
// are the only values in the report not computed by this command.
// ---------------------------------------------------------------------------------------

/// Figs. 5-7: sloshing raises LLTR by about 100 % over rigid cargo at 50 % fill.
pub const PAPER_SLOSH_INCREASE_PCT: f64 = 100.0;
/// Figs. 5-7: braking at 3.5 m/s^2 from 30 km/h, max LLTR about 0.4 at R = 500 m.
pub const PAPER_BRAKE_LLTR_WIDE: f64 = 0.4;
/// Figs. 5-7: ... rising to about 0.7 at R = 287 m.
pub const PAPER_BRAKE_LLTR_TIGHT: f64 = 0.7;
/// Figs. 5-7: the peak comes after about 5 chassis-liquid cycles.
pub const PAPER_PEAK_CYCLES: f64 = 5.0;
/// Figs. 5-7: the front axle is the worst.
pub const PAPER_WORST_AXLE: &str = "front";
/// Fig. 10: winding road at constant 30.64 km/h, max LLTR 0.4.
pub const PAPER_WINDING_LLTR_CONSTANT: f64 = 0.4;
/// Fig. 11: winding road at speed COV 5 %, max LLTR 0.59.
pub const PAPER_WINDING_LLTR_MEDIUM: f64 = 0.59;
/// Fig. 12: winding road at speed COV 12.49 %, max LLTR 0.88.
pub const PAPER_WINDING_LLTR_DISPERSED: f64 = 0.88;
/// the brake-in-turn radii as printed (Figs. 5, 6, 7), m.
pub const PAPER_RADII: [f64; 3] = [500.0, 325.0, 287.0];
/// the winding road's speed COV levels (Figs. 10, 11, 12).
pub const PAPER_COVS: [f64; 3] = [0.0, 0.05, 0.1249];
/// Fig. 13: the COV below which mean LLTR is "nearly flat" (5 %).
pub const PAPER_FLAT_UP_TO_COV: f64 = 0.05;
/// Budiansky's half-full circular tank: `w^2 R / g` of the first lateral slosh mode.
pub const BUDIANSKY_HALF_FULL: f64 = 1.3557;

/// The alternative reading of the printed radii (the same LLTR reached at this speed on
/// the printed radii), m/s; named in the report, not run.
pub const ALT_READING_SPEED: f64 = 30.0;
/// Reading B: every radius multiplied by this.
pub const READING_B_SCALE: f64 = 0.1;
/// Agreement rule of the claim table: ours within this relative distance of the paper's
/// value (or, for a dispersed case, the paper's value inside our 5-95 % band).
pub const REL_TOL: f64 = 0.25;
/// "Nearly flat" / "rising clearly": a relative change of the mean below / above this.
pub const FLAT_TOL: f64 = 0.10;
