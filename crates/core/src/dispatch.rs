//! The one place where the code chooses CPU features at run time, and with
//! [`unaligned_view`] the only `unsafe` of the library crates.
//!
//! The hot loops (a run's steps, the lanes' blocks, the inputs' march) are compiled a second
//! and a third time with the features of wider vector units enabled, and this module calls
//! the widest variant the CPU has. Every variant computes the same operations in the same
//! order, and `f64::mul_add` is one fused multiply-add in each (an instruction, or the C
//! library's `fma` in the baseline build), so all give the same bits; the tests compare them.
//!
//! The functions take the work as a closure and call it from inside a function compiled with
//! the features enabled: the closure (and everything it inlines) is compiled for them too.
//! Mark the closure's callee `#[inline(always)]` so that the hot loop is inlined into it.

/// The widest vector unit of this CPU that the variants use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VectorUnit {
    /// AVX-512F with FMA: eight `f64` lanes per instruction.
    Avx512,
    /// AVX2 with FMA: four lanes.
    Avx2,
    /// Whatever the baseline target has (SSE2 on x86_64).
    Baseline,
}

impl VectorUnit {
    /// The widest unit this CPU has.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx512f") && has!("fma") {
                return VectorUnit::Avx512;
            }
            if has!("avx2") && has!("fma") {
                return VectorUnit::Avx2;
            }
        }
        VectorUnit::Baseline
    }

    /// Calls `work` compiled for this unit (which must be one this CPU has: see
    /// [`VectorUnit::detect`]; a wider one than the CPU's falls back to the baseline).
    #[inline(always)]
    pub fn run<R>(self, work: impl FnOnce() -> R) -> R {
        #[cfg(target_arch = "x86_64")]
        match self {
            VectorUnit::Avx512 if Self::detect() == VectorUnit::Avx512 => {
                // SAFETY: the CPU has just been found to have AVX-512F and FMA.
                return unsafe { avx512(work) };
            }
            VectorUnit::Avx2 if Self::detect() != VectorUnit::Baseline => {
                // SAFETY: the CPU has AVX2 and FMA (AVX-512F implies AVX2 here).
                return unsafe { avx2(work) };
            }
            _ => {}
        }
        work()
    }
}

/// Calls `work` with fused multiply-adds as instructions when the CPU has FMA (the same
/// results as the C library's `fma` of the baseline build, only faster).
#[inline(always)]
pub fn fused<R>(work: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has just been found to support FMA.
        return unsafe { fma(work) };
    }
    work()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn fma<R>(work: impl FnOnce() -> R) -> R {
    work()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn avx2<R>(work: impl FnOnce() -> R) -> R {
    work()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
unsafe fn avx512<R>(work: impl FnOnce() -> R) -> R {
    work()
}

/// A slice of cache-aligned rows seen as a slice of the rows themselves, without a copy.
///
/// # Panics
/// When a row is not exactly one alignment unit long (the two layouts would differ).
pub fn unaligned_view<T>(rows: &[crate::batch::CacheAligned<T>]) -> &[T] {
    assert_eq!(
        size_of::<crate::batch::CacheAligned<T>>(),
        size_of::<T>(),
        "a row fills its alignment exactly"
    );
    // SAFETY: `CacheAligned` is `repr(C)` around its one field, and of the same size (checked
    // above), so the two slices have the same layout, element for element, and the same
    // lifetime.
    unsafe { std::slice::from_raw_parts(rows.as_ptr().cast(), rows.len()) }
}

#[cfg(test)]
mod tests {
    use crate::input::{Breakpoint, Channel, Excitation};
    use crate::run::{History, run_plant};
    use crate::{Cargo, Preset, Simulator, SolverSettings, TankerModel};

    /// A run stepped through [`super::fused`] (FMA instructions where the CPU has them) and
    /// the same run stepped by the portable loop (the C library's `fma`) agree to the bit, at
    /// every sample and in every metric.
    #[test]
    fn fused_and_portable_runs_give_the_same_bits() {
        let (vehicle, tank) = Preset::Default.params();
        let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
        let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
        let n = 3001;
        let roll: Vec<f64> = (0..n).map(|i| 2.0 * (i as f64 * 0.004).sin()).collect();
        let pitch: Vec<f64> = (0..n).map(|i| if i > 700 { 3.5 } else { 0.0 }).collect();
        let jump = [Breakpoint {
            t: 3.5025,
            before: 0.0,
            after: 3.5,
        }];
        let exc = Excitation {
            dt: 0.005,
            roll: Channel::smooth(&roll),
            pitch: Channel {
                samples: &pitch,
                breakpoints: &jump,
            },
        };
        let mut fused = History::default();
        let fused_metrics = sim.run(&exc, &mut fused).unwrap();

        let mut portable = History::default();
        let mut run = sim.start(&exc);
        run.acc
            .sample(&sim.plant, &sim.loads, 0, 0.0, &run.state, &mut portable);
        run_plant(
            &sim.plant,
            &sim.stepper,
            &sim.loads,
            &mut run,
            &exc,
            0..n - 1,
            &mut portable,
        )
        .unwrap();
        let portable_metrics = run.acc.finish(n, 0.005, &sim.loads);
        assert_eq!(fused_metrics, portable_metrics);
        let bits = |h: &History| -> Vec<u64> {
            h.samples
                .iter()
                .flat_map(|s| s.roll.iter().chain(s.pitch.iter()).copied())
                .map(f64::to_bits)
                .collect()
        };
        assert_eq!(bits(&fused), bits(&portable));
    }
}
