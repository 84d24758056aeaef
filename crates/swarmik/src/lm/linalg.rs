//! The small dense linear algebra of the LM step, in place and without allocation: a
//! right-looking Cholesky factorisation, its triangular solves, and fixed-size versions for one
//! and two end-effectors (6×6, 12×12) that the compiler unrolls. nalgebra's `Cholesky` would
//! allocate per call on dynamic sizes; these keep the solve allocation-free and bit-stable.

// Index loops mirror the textbook recurrences.
#![allow(clippy::needless_range_loop)]

/// Dot product with four independent accumulators (the short sums here are latency-bound).
#[inline(always)]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let mut ca = a.chunks_exact(4);
    let mut cb = b.chunks_exact(4);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// In-place Cholesky factorisation of the symmetric row-major `n×n` matrix `m`
/// (right-looking: each column is eliminated by contiguous row updates). On return the lower
/// triangle holds `L` (and the upper triangle `Lᵀ`); returns false if `m` is not numerically
/// positive definite.
pub(super) fn cholesky_in_place(m: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let (head, tail) = m.split_at_mut((j + 1) * n);
        let row_j = &mut head[j * n..];
        let d = row_j[j];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        let inv = 1.0 / d;
        row_j[j] = d;
        // Column j of L (the updated lower triangle, scaled), copied into row j (upper
        // triangle) for contiguous access.
        for (v, row_i) in row_j[j + 1..n].iter_mut().zip(tail.chunks_exact(n)) {
            *v = row_i[j] * inv;
        }
        let row_j = &row_j[..n];
        for (r, row_i) in tail.chunks_exact_mut(n).enumerate() {
            let i = j + 1 + r;
            let lij = row_j[i];
            row_i[j] = lij;
            if lij != 0.0 {
                for (x, l) in row_i[j + 1..=i].iter_mut().zip(&row_j[j + 1..=i]) {
                    *x -= lij * l;
                }
            }
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place (`b` becomes `x`), `l` as left by [`cholesky_in_place`].
pub(super) fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for (i, row) in l.chunks_exact(n).enumerate() {
        let s = b[i] - dot(&row[..i], &b[..i]);
        b[i] = s / row[i];
    }
    for i in (0..n).rev() {
        let row = &l[i * n..(i + 1) * n];
        let s = b[i] - dot(&row[i + 1..], &b[i + 1..]);
        b[i] = s / row[i];
    }
}

/// Solves `M x = b` in place for the symmetric positive definite row-major `n×n` matrix `m`
/// (only its lower triangle is read; it is overwritten by the factor); false if `m` is not
/// numerically positive definite. Sizes 6 and 12 (one or two end-effectors) use fixed-size
/// code the compiler unrolls.
pub(super) fn spd_solve(m: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    match n {
        6 => spd_solve_fixed::<6, 36>(m, b),
        12 => spd_solve_fixed::<12, 144>(m, b),
        _ => {
            if !cholesky_in_place(m, n) {
                return false;
            }
            cholesky_solve(m, n, b);
            true
        }
    }
}

/// [`spd_solve`] for `N×N` (`NN = N·N`; left-looking Cholesky, then the two triangular
/// solves).
pub(super) fn spd_solve_fixed<const N: usize, const NN: usize>(
    m: &mut [f64],
    b: &mut [f64],
) -> bool {
    let (Some(a), Some(b)) = (
        m.get_mut(..NN)
            .and_then(|r| <&mut [f64; NN]>::try_from(r).ok()),
        b.get_mut(..N)
            .and_then(|r| <&mut [f64; N]>::try_from(r).ok()),
    ) else {
        return false;
    };
    if N * N != NN {
        return false;
    }
    for j in 0..N {
        let mut d = a[j * N + j];
        for k in 0..j {
            d -= a[j * N + k] * a[j * N + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[j * N + j] = d;
        let inv = 1.0 / d;
        for i in j + 1..N {
            let mut v = a[i * N + j];
            for k in 0..j {
                v -= a[i * N + k] * a[j * N + k];
            }
            a[i * N + j] = v * inv;
        }
    }
    for i in 0..N {
        let mut v = b[i];
        for k in 0..i {
            v -= a[i * N + k] * b[k];
        }
        b[i] = v / a[i * N + i];
    }
    for i in (0..N).rev() {
        let mut v = b[i];
        for k in i + 1..N {
            v -= a[k * N + i] * b[k];
        }
        b[i] = v / a[i * N + i];
    }
    true
}
