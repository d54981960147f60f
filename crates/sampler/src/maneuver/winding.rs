//! Driving a winding road: the manoeuvre built from its keys, and its inputs marched along
//! its road at the speed profile's pace.

use rand_chacha::ChaCha8Rng;

use super::inputs::{march_constant, march_time};
use crate::error::SamplerError;
use crate::inputs::InputBuffers;
use crate::march::march_distance;
use crate::path::Path;
use crate::speed::{ProfileStats, SpeedProfile};

/// A validated winding-road manoeuvre.
#[derive(Debug, Clone, PartialEq)]
pub struct WindingRoad {
    /// The road.
    pub path: Path,
    /// How it is driven.
    pub profile: SpeedProfile,
}

impl WindingRoad {
    pub(super) fn generate(
        &self,
        dt: f64,
        rng: &mut ChaCha8Rng,
        out: &mut InputBuffers,
    ) -> Result<ProfileStats, SamplerError> {
        match &self.profile {
            SpeedProfile::Constant(v) => {
                march_constant(&self.path, *v, dt, out);
                Ok(ProfileStats {
                    speed_mean: *v,
                    speed_cov: 0.0,
                })
            }
            SpeedProfile::Random(r) if r.cov == 0.0 => {
                // Exactly the constant profile, and no draws: COV 0 is a degenerate process.
                march_constant(&self.path, r.mean, dt, out);
                Ok(ProfileStats {
                    speed_mean: r.mean,
                    speed_cov: 0.0,
                })
            }
            SpeedProfile::Random(r) => {
                let mut prof = std::mem::take(&mut out.scratch.profile);
                let stats = r.draw(self.path.length(), rng, &mut prof);
                if stats.is_ok() {
                    march_distance(&self.path, &prof, dt, out);
                }
                out.scratch.profile = prof;
                stats
            }
            SpeedProfile::DistanceTrace(h) => {
                march_distance(&self.path, h, dt, out);
                Ok(ProfileStats::of(&out.v))
            }
            SpeedProfile::TimeTrace(h) => {
                march_time(&self.path, h, dt, out)?;
                Ok(ProfileStats::of(&out.v))
            }
        }
    }
}
