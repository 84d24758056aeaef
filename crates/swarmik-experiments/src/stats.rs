//! Statistics of the tables: mean/std, quantiles, Wilson intervals, ranks, Mann–Whitney U.
//!
//! Non-finite values (a diverged run's `inf`, a `NaN`) are ranked as the worst values; the
//! mean and standard deviation follow IEEE arithmetic (an `inf` makes the mean `inf`, as in the
//! paper's Table 17).

/// Arithmetic mean (`NaN` for no values).
pub fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// Sample standard deviation (divisor `n − 1`, as the paper's tables use; 0 for one value).
pub fn std_dev(xs: &[f64]) -> f64 {
    match xs.len() {
        0 => f64::NAN,
        1 => 0.0,
        n => {
            let m = mean(xs);
            let ss: f64 = xs.iter().map(|x| (x - m) * (x - m)).sum();
            (ss / (n - 1) as f64).sqrt()
        }
    }
}

fn sort_key(x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else {
        x
    }
}

fn sorted(xs: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = xs.iter().map(|&x| sort_key(x)).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Quantile `q ∈ [0, 1]` with linear interpolation between order statistics (Hyndman–Fan
/// type 7, the default of R and NumPy). `NaN` counts as `+inf`.
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    let v = sorted(xs);
    quantile_sorted(&v, q)
}

fn quantile_sorted(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let h = (v.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    if lo == hi || v[lo] == v[hi] {
        v[lo]
    } else {
        v[lo] + (h - lo as f64) * (v[hi] - v[lo])
    }
}

/// Median, first and third quartile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quartiles {
    /// 25 % quantile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// 75 % quantile.
    pub q3: f64,
}

impl Quartiles {
    /// The quartiles of `xs` (type 7).
    pub fn of(xs: &[f64]) -> Quartiles {
        let v = sorted(xs);
        Quartiles {
            q1: quantile_sorted(&v, 0.25),
            median: quantile_sorted(&v, 0.5),
            q3: quantile_sorted(&v, 0.75),
        }
    }

    /// Interquartile range `q3 − q1`.
    pub fn iqr(&self) -> f64 {
        self.q3 - self.q1
    }
}

/// The 97.5 % quantile of the standard normal distribution.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Wilson score interval for `successes` out of `n` at normal quantile `z` (`Z95` for 95 %).
/// Returns `(0, 1)` for `n = 0`.
pub fn wilson(successes: usize, n: usize, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let n = n as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Ranks `1..=n` of `xs` (smallest first), ties given the mean of their ranks. `NaN` counts as
/// `+inf`.
pub fn ranks(xs: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..xs.len()).collect();
    idx.sort_by(|&a, &b| sort_key(xs[a]).total_cmp(&sort_key(xs[b])));
    let mut out = vec![0.0; xs.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && sort_key(xs[idx[j + 1]]) == sort_key(xs[idx[i]]) {
            j += 1;
        }
        let r = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            out[k] = r;
        }
        i = j + 1;
    }
    out
}

/// Sizes of the groups of tied values in `xs` (groups of one left out).
fn tie_groups(xs: &[f64]) -> Vec<usize> {
    let v = sorted(xs);
    let mut out = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[i] {
            j += 1;
        }
        if j > i {
            out.push(j - i + 1);
        }
        i = j + 1;
    }
    out
}

/// Complementary error function (Numerical Recipes' Chebyshev fit, relative error < 1.2e-7).
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// Standard normal CDF.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// Result of a two-sided Mann–Whitney U test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MannWhitney {
    /// `U` of the first sample: the number of pairs `(x, y)` with `x > y`, ties counting ½.
    pub u1: f64,
    /// `U` of the second sample, `n1·n2 − u1`.
    pub u2: f64,
    /// Normal deviate, with tie and continuity corrections, signed like `u1 − n1·n2/2`.
    pub z: f64,
    /// Two-sided p-value of the normal approximation (1 when every value is tied).
    pub p: f64,
}

/// Mann–Whitney U test of `x` against `y`: normal approximation with tie correction
/// `σ² = n1·n2/12 · ((n+1) − Σ(t³−t)/(n(n−1)))` and continuity correction ½, two-sided.
/// `None` if a sample is empty.
pub fn mann_whitney(x: &[f64], y: &[f64]) -> Option<MannWhitney> {
    let (n1, n2) = (x.len(), y.len());
    if n1 == 0 || n2 == 0 {
        return None;
    }
    let pooled: Vec<f64> = x.iter().chain(y).copied().collect();
    let r = ranks(&pooled);
    let r1: f64 = r[..n1].iter().sum();
    let (n1f, n2f) = (n1 as f64, n2 as f64);
    let n = n1f + n2f;
    let u1 = r1 - n1f * (n1f + 1.0) / 2.0;
    let u2 = n1f * n2f - u1;
    let ties: f64 = tie_groups(&pooled)
        .iter()
        .map(|&t| {
            let t = t as f64;
            t * t * t - t
        })
        .sum();
    let var = n1f * n2f / 12.0 * ((n + 1.0) - ties / (n * (n - 1.0)));
    let mu = n1f * n2f / 2.0;
    if var <= 0.0 || !var.is_finite() {
        return Some(MannWhitney {
            u1,
            u2,
            z: 0.0,
            p: 1.0,
        });
    }
    let d = u1 - mu;
    let z = (d.abs() - 0.5).max(0.0) / var.sqrt() * d.signum();
    let p = (2.0 * (1.0 - normal_cdf(z.abs()))).clamp(0.0, 1.0);
    Some(MannWhitney { u1, u2, z, p })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn mean_and_sample_std() {
        // 18 runs at 2 and 12 at 0: the paper's 3-DOF pattern, mean 1.2, std 0.9965
        let xs: Vec<f64> = (0..30).map(|i| if i < 18 { 2.0 } else { 0.0 }).collect();
        assert!(close(mean(&xs), 1.2, 1e-12));
        let expected = (18.0 * 0.8f64.powi(2) + 12.0 * 1.2f64.powi(2)) / 29.0;
        assert!(close(std_dev(&xs), expected.sqrt(), 1e-12));
        assert!(close(std_dev(&xs), 0.99655, 1e-5));
        assert_eq!(std_dev(&[3.0]), 0.0);
    }

    #[test]
    fn quantiles_type7() {
        let xs = [7.0, 1.0, 3.0, 5.0];
        let q = Quartiles::of(&xs);
        // sorted 1 3 5 7: h = 0.75, 1.5, 2.25
        assert!(close(q.q1, 2.5, 1e-12));
        assert!(close(q.median, 4.0, 1e-12));
        assert!(close(q.q3, 5.5, 1e-12));
        assert!(close(q.iqr(), 3.0, 1e-12));
        assert_eq!(quantile(&[f64::NAN, 1.0], 1.0), f64::INFINITY);
    }

    #[test]
    fn wilson_hand_computed() {
        // 7/10: centre (0.7 + z²/20)/(1 + z²/10), half z·sqrt(0.021 + z²/400)/(1 + z²/10)
        let (lo, hi) = wilson(7, 10, Z95);
        assert!(close(lo, 0.3968, 1e-4), "{lo}");
        assert!(close(hi, 0.8922, 1e-4), "{hi}");
        // 0/30 (a cell that never succeeds): [0, z²/(n+z²)]
        let (lo, hi) = wilson(0, 30, Z95);
        assert_eq!(lo, 0.0);
        assert!(close(hi, Z95 * Z95 / (30.0 + Z95 * Z95), 1e-12));
        let (lo, hi) = wilson(30, 30, Z95);
        assert!(close(lo, 30.0 / (30.0 + Z95 * Z95), 1e-12));
        assert!(close(hi, 1.0, 1e-12));
    }

    #[test]
    fn ranks_average_ties() {
        assert_eq!(ranks(&[10.0, 20.0, 10.0, 5.0]), vec![2.5, 4.0, 2.5, 1.0]);
        assert_eq!(ranks(&[f64::NAN, 1.0, f64::INFINITY]), vec![2.5, 1.0, 2.5]);
    }

    #[test]
    fn normal_cdf_reference_values() {
        assert!(close(normal_cdf(0.0), 0.5, 1e-7));
        assert!(close(normal_cdf(Z95), 0.975, 1e-7));
        assert!(close(normal_cdf(-1.0), 0.158_655_25, 1e-7));
    }

    #[test]
    fn mann_whitney_separated_samples() {
        // x = 1,2,3 against y = 4,5,6: U1 = 0, σ² = 9·7/12 = 5.25,
        // z = (4.5 − 0.5)/√5.25 = 1.7457, p = 2(1 − Φ(1.7457)) = 0.0809
        let t = mann_whitney(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]).expect("non-empty");
        assert_eq!(t.u1, 0.0);
        assert_eq!(t.u2, 9.0);
        assert!(close(t.z, -4.0 / 5.25f64.sqrt(), 1e-12));
        assert!(close(t.p, 0.0809, 2e-4), "{}", t.p);
    }

    #[test]
    fn mann_whitney_with_ties() {
        // x = 1,2,2 against y = 2,3,4: ranks 1, 3, 3 | 3, 5, 6; R1 = 7, U1 = 1.
        // one tie group of 3: σ² = 9/12·(7 − 24/30) = 4.65; z = (3.5 − 0.5)/√4.65 = 1.3912;
        // p = 2(1 − Φ(1.3912)) = 0.1642
        let t = mann_whitney(&[1.0, 2.0, 2.0], &[2.0, 3.0, 4.0]).expect("non-empty");
        assert_eq!(t.u1, 1.0);
        assert!(close(t.z, -3.0 / 4.65f64.sqrt(), 1e-12));
        assert!(close(t.p, 0.1642, 3e-4), "{}", t.p);
        // everything tied: no evidence
        let t = mann_whitney(&[1.0, 1.0], &[1.0, 1.0]).expect("non-empty");
        assert_eq!(t.p, 1.0);
        assert!(mann_whitney(&[], &[1.0]).is_none());
    }

    #[test]
    fn mann_whitney_is_symmetric() {
        let x = [0.3, 1.2, 5.0, 2.2, 0.1];
        let y = [4.0, 3.3, 2.2, 7.5];
        let a = mann_whitney(&x, &y).expect("non-empty");
        let b = mann_whitney(&y, &x).expect("non-empty");
        assert!(close(a.p, b.p, 1e-12));
        assert_eq!(a.u1, b.u2);
        assert!(close(a.z, -b.z, 1e-12));
    }
}
