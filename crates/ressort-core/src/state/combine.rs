//! The kernels over flat coordinates that every block shares: the one Runge–Kutta combination
//! `out ← base + Σ h wₜ kₜ`, `x ← x + h dx`, and the largest difference.

use crate::math::Real;

/// Most terms a combination takes (Dormand–Prince's seven stages).
pub const MAX_TERMS: usize = 8;

/// `out ← base + Σ h wₜ kₜ`, one fused pass over flat coordinates, unrolled over the number of non-zero
/// terms so it vectorises; no allocation. `rates[t]` pairs with `weights[t]`; extra rates are ignored.
pub fn combine(out: &mut [Real], base: &[Real], h: Real, weights: &[Real], rates: &[&[Real]]) {
    fn fused<const N: usize>(out: &mut [Real], base: &[Real], c: &[Real; MAX_TERMS], k: &[&[Real]; MAX_TERMS]) {
        let len = out.len();
        let base = &base[..len];
        let c: [Real; N] = std::array::from_fn(|t| c[t]);
        let k: [&[Real]; N] = std::array::from_fn(|t| &k[t][..len]);
        for j in 0..len {
            let mut acc = base[j];
            for t in 0..N {
                acc += c[t] * k[t][j];
            }
            out[j] = acc;
        }
    }
    let mut c = [0.0; MAX_TERMS];
    let mut k: [&[Real]; MAX_TERMS] = [&[]; MAX_TERMS];
    let mut count = 0;
    // Zero weights (Dormand–Prince has some) contribute nothing: drop them before dispatching.
    for (w, rate) in weights.iter().zip(rates).filter(|(w, _)| **w != 0.0) {
        assert!(count < MAX_TERMS, "at most {MAX_TERMS} terms in a combination");
        c[count] = h * w;
        k[count] = rate;
        count += 1;
    }
    match count {
        0 => out.copy_from_slice(&base[..out.len()]),
        1 => fused::<1>(out, base, &c, &k),
        2 => fused::<2>(out, base, &c, &k),
        3 => fused::<3>(out, base, &c, &k),
        4 => fused::<4>(out, base, &c, &k),
        5 => fused::<5>(out, base, &c, &k),
        6 => fused::<6>(out, base, &c, &k),
        7 => fused::<7>(out, base, &c, &k),
        _ => fused::<8>(out, base, &c, &k),
    }
}

/// `x ← x + h·dx`, coordinate by coordinate.
pub fn add_scaled(x: &mut [Real], h: Real, dx: &[Real]) {
    for (x, dx) in x.iter_mut().zip(dx) {
        *x += h * *dx;
    }
}

/// `‖a − b‖∞` over flat coordinates; infinite when a difference is not finite.
pub fn max_abs_difference(a: &[Real], b: &[Real]) -> Real {
    let mut e: Real = 0.0;
    for (p, q) in a.iter().zip(b) {
        let d = (p - q).abs();
        if !d.is_finite() {
            return Real::INFINITY;
        }
        e = e.max(d);
    }
    e
}
