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
pub fn unaligned_view<T>(rows: &[CacheAligned<T>]) -> &[T] {
    assert_eq!(
        size_of::<CacheAligned<T>>(),
        size_of::<T>(),
        "a row fills its alignment exactly"
    );
    // SAFETY: `CacheAligned` is `repr(C)` around its one field, and of the same size (checked
    // above), so the two slices have the same layout, element for element, and the same
    // lifetime.
    unsafe { std::slice::from_raw_parts(rows.as_ptr().cast(), rows.len()) }
}

/// `T` on a cache-line boundary. A row of `batch::LANES` values is one 64-byte line, and one
/// 512-bit register: aligned, every load and store of a row touches one line; otherwise it
/// splits across two. A local that holds one also puts its function's stack frame on a
/// cache-line boundary.
///
/// ```
/// use slosh_core::batch::{CacheAligned, LANES};
/// let rows = CacheAligned([[0.0_f64; LANES]; 4]);
/// assert!(rows.iter().all(|row| row.as_ptr() as usize % 64 == 0));
/// ```
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct CacheAligned<T>(pub T);

impl<T> std::ops::Deref for CacheAligned<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

impl<T> std::ops::DerefMut for CacheAligned<T> {
    fn deref_mut(&mut self) -> &mut T {
        &mut self.0
    }
}

impl<const N: usize> CacheAligned<[f64; N]> {
    /// Aligned rows as plain rows, without a copy (a row of `batch::LANES` values is exactly
    /// one cache line; any other length panics).
    pub fn rows(rows: &[Self]) -> &[[f64; N]] {
        unaligned_view(rows)
    }
}
