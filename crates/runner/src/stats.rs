//! Confidence intervals of the summary's statistics, as pure functions: the Wilson score
//! interval of a probability estimated from `n` runs, and the Student-t interval of a mean.

/// The standard normal quantile of 0.975: the `z` of a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval of a probability estimated as `successes / n`, for the normal
/// quantile `z` (1.96 for 95 %): `(p + z²/2n ± z √(p(1-p)/n + z²/4n²)) / (1 + z²/n)`.
///
/// Unlike the normal (Wald) interval it stays inside [0, 1] and is not empty when no run, or
/// every run, succeeded. `None` when `n` is 0 or `successes > n`.
///
/// ```
/// use slosh_runner::stats::{Z95, wilson_interval};
/// let (lo, hi) = wilson_interval(0, 100, Z95).unwrap();
/// assert_eq!(lo, 0.0);
/// assert!((hi - 0.036_993_5).abs() < 1e-7);
/// ```
pub fn wilson_interval(successes: u64, n: u64, z: f64) -> Option<(f64, f64)> {
    if n == 0 || successes > n {
        return None;
    }
    let n = n as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let centre = p + z2 / (2.0 * n);
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let denom = 1.0 + z2 / n;
    // The bounds are exact at the ends: 0 successes give 0, n give 1.
    let lo = if successes == 0 {
        0.0
    } else {
        ((centre - half) / denom).max(0.0)
    };
    let hi = if successes as f64 == n {
        1.0
    } else {
        ((centre + half) / denom).min(1.0)
    };
    Some((lo, hi))
}

/// The number of successes behind a probability the summary stores as a share of `n` runs
/// (`p * n`, rounded: the share was a count divided by `n`).
pub fn successes(p: f64, n: u64) -> u64 {
    (p * n as f64).round().clamp(0.0, n as f64) as u64
}

/// The two-sided 95 % confidence interval of a mean from `n` values with sample standard
/// deviation `std`: `mean ± t · std / √n`, with `t` Student's 0.975 quantile at `n - 1`
/// degrees of freedom (12.71 for two values, 2.09 for 20, 1.98 for 100). `None` below two
/// values, or when `std` is not finite.
pub fn mean_interval(mean: f64, std: f64, n: u64) -> Option<(f64, f64)> {
    if n < 2 || !std.is_finite() || !mean.is_finite() {
        return None;
    }
    let t = t975(n - 1);
    let half = t * std / (n as f64).sqrt();
    Some((mean - half, mean + half))
}

/// Student's t quantile at 0.975 with `df` degrees of freedom.
pub fn t975(df: u64) -> f64 {
    slosh_sampler::analysis::sensitivity::student_t_quantile(0.975, df as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_matches_published_values() {
        // Newcombe (1998), Statistics in Medicine 17, 857-872, table II, method 3 (the
        // score interval), to its four decimals.
        let cases = [
            (81, 263, 0.2553, 0.3662),
            (15, 148, 0.0624, 0.1605),
            (0, 20, 0.0, 0.1611),
            (1, 29, 0.0061, 0.1718),
        ];
        for (k, n, lo, hi) in cases {
            let (l, h) = wilson_interval(k, n, Z95).unwrap();
            assert!((l - lo).abs() < 5e-5, "{k}/{n}: lower {l}, want {lo}");
            assert!((h - hi).abs() < 5e-5, "{k}/{n}: upper {h}, want {hi}");
            assert!(l <= k as f64 / n as f64 && k as f64 / n as f64 <= h);
        }
        assert_eq!(wilson_interval(10, 10, Z95).unwrap().1, 1.0);
        assert_eq!(wilson_interval(0, 0, Z95), None);
        assert_eq!(wilson_interval(5, 4, Z95), None);
        // Narrower with more runs, wider with a larger z.
        let (a, b) = wilson_interval(30, 100, Z95).unwrap();
        let (c, d) = wilson_interval(300, 1000, Z95).unwrap();
        assert!(d - c < b - a);
        let (e, f) = wilson_interval(30, 100, 2.576).unwrap();
        assert!(f - e > b - a);
    }

    #[test]
    fn successes_recover_the_count() {
        assert_eq!(successes(3.0 / 7.0, 7), 3);
        assert_eq!(successes(1.0, 5), 5);
        assert_eq!(successes(0.0, 0), 0);
    }

    #[test]
    fn mean_interval_uses_student_t() {
        // Two values 0 and 1: mean 0.5, std 1/sqrt(2); t(0.975, 1) = 12.706.
        let (lo, hi) = mean_interval(0.5, std::f64::consts::FRAC_1_SQRT_2, 2).unwrap();
        assert!(
            (hi - 0.5 - 12.706_204_736_174_694 * 0.5).abs() < 1e-9,
            "{hi}"
        );
        assert!((0.5 - lo - (hi - 0.5)).abs() < 1e-12);
        // Many values: close to the normal interval.
        let (lo, hi) = mean_interval(1.0, 2.0, 10_000).unwrap();
        assert!(((hi - lo) / 2.0 - 1.96 * 2.0 / 100.0).abs() < 1e-4);
        assert_eq!(mean_interval(1.0, f64::NAN, 5), None);
        assert_eq!(mean_interval(1.0, 0.1, 1), None);
    }
}
