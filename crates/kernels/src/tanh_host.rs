//! burn-ndarray's `f32` tanh, bit for bit, without calling libm in the common case.
//!
//! burn-ndarray computes an `f32` tanh as `(x as f64).tanh() as f32`: two libm calls (`tanh`
//! and its `expm1`) per element, which a profile of a Pendulum run put at more than half of
//! all cycles. [`tanh_f32`] and [`tanh_in_place`] give the same `f32` for every input, faster:
//! they evaluate tanh in `f64` to about 3e-15 relative error from an inlined `e^x - 1`
//! polynomial and a reciprocal by Newton steps (branch-free, with fused multiply-adds, so a
//! slice is vectorised), and round that to `f32`. A value within
//! `2^-40` (relative) of the midpoint between two `f32`s could round either way, so those
//! (about one in 30,000) are computed by libm as before. Since libm's own error (below one
//! `f64` ulp, about 1e-16) and ours are both far inside that margin, the two round to the same
//! `f32` everywhere else, and the statistics of every run stay the same to the last bit.

/// Relative half-width of the interval around the fast `f64` value that must round to one
/// `f32` for that value to be used: 450 times the approximation's worst error, and small enough
/// that about one input in 30,000 goes to libm.
const MARGIN: f64 = 1.0 / (1u64 << 40) as f64;

/// `2 |x|` is clamped here: `tanh(20)` already rounds to one in `f64`.
const EXP_LIMIT: f64 = 40.0;

/// `(x as f64).tanh() as f32`, bit for bit (NaN for NaN), at a fraction of its cost.
///
/// ```
/// let x = 0.3_f32;
/// assert_eq!(rl_kernels::tanh_f32(x), (x as f64).tanh() as f32);
/// ```
#[inline]
pub fn tanh_f32(x: f32) -> f32 {
    match fast_tanh::<Separate>(x) {
        (t, false) => t,
        _ => f64::from(x).tanh() as f32,
    }
}

/// [`tanh_f32`] of every element, in place; vectorised on CPUs with AVX-512 or AVX2 (the
/// result is the same on every CPU).
pub fn tanh_in_place(values: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("fma") {
        // SAFETY: the CPU supports the features the function is compiled for.
        return unsafe { tanh_in_place_avx512(values) };
    }
    #[cfg(target_arch = "x86_64")]
    if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        // SAFETY: the CPU supports the features the function is compiled for.
        return unsafe { tanh_in_place_avx2(values) };
    }
    tanh_chunks::<Separate>(values);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
unsafe fn tanh_in_place_avx512(values: &mut [f32]) {
    tanh_chunks::<Fused>(values);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn tanh_in_place_avx2(values: &mut [f32]) {
    tanh_chunks::<Fused>(values);
}

/// How `a * b + c` is evaluated: fused where the CPU has an FMA instruction (the vectorised
/// paths), as a product and a sum elsewhere (where `mul_add` would be a libm call). Either is
/// far more accurate than the margin needs, and the result is libm's value either way.
trait MultiplyAdd {
    fn mul_add(a: f64, b: f64, c: f64) -> f64;
}

struct Fused;

impl MultiplyAdd for Fused {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

struct Separate;

impl MultiplyAdd for Separate {
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// The fast values for a chunk at a time (a branch-free loop the compiler vectorises), then
/// libm for the few elements whose fast value was too close to a rounding boundary.
#[inline(always)]
fn tanh_chunks<A: MultiplyAdd>(values: &mut [f32]) {
    const CHUNK: usize = 64;
    let mut input = [0.0f32; CHUNK];
    for chunk in values.chunks_mut(CHUNK) {
        let input = &mut input[..chunk.len()];
        input.copy_from_slice(chunk);
        let mut unsure = false;
        for (out, &x) in chunk.iter_mut().zip(input.iter()) {
            let (t, close) = fast_tanh::<A>(x);
            *out = t;
            unsure |= close;
        }
        if unsure {
            for (out, &x) in chunk.iter_mut().zip(input.iter()) {
                *out = tanh_f32(x);
            }
        }
    }
}

/// The fast `f32` tanh and whether it may differ from libm's (then it must not be used).
/// Rounding is monotonic: if both ends of the interval around the `f64` approximation round to
/// the same `f32`, so does everything inside it, libm's value included. NaN compares unequal.
#[inline(always)]
fn fast_tanh<A: MultiplyAdd>(x: f32) -> (f32, bool) {
    let t = tanh_f64_approx::<A>(f64::from(x));
    let spread = t.abs() * MARGIN;
    let (low, high) = ((t - spread) as f32, (t + spread) as f32);
    (low, low != high)
}

/// tanh in `f64` with a relative error below about 3e-15 (not correctly rounded), without
/// branches: `E / (E + 2)` with `E = e^{2|x|} - 1`, which cancels at no magnitude (so needs
/// no separate series near zero).
#[inline(always)]
fn tanh_f64_approx<A: MultiplyAdd>(x: f64) -> f64 {
    // A NaN stays NaN (the comparison is false); beyond EXP_LIMIT tanh rounds to one.
    let y = 2.0 * x.abs();
    let y = if y > EXP_LIMIT { EXP_LIMIT } else { y };
    let e = exp_minus_one::<A>(y);
    // copysign also keeps tanh(-0) = -0.
    (e * reciprocal::<A>(e + 2.0)).copysign(x)
}

/// `1 / d` for `1 <= d < 1e30` to within a few `f64` ulps: an `f32` division (24 bits, and
/// several times cheaper than an `f64` one in a vector), then two Newton steps
/// (`r + r (1 - d r)`), each doubling the correct bits.
#[inline(always)]
fn reciprocal<A: MultiplyAdd>(d: f64) -> f64 {
    let r = f64::from(1.0 / d as f32);
    let r = A::mul_add(r, A::mul_add(-d, r, 1.0), r);
    A::mul_add(r, A::mul_add(-d, r, 1.0), r)
}

/// `e^y - 1` for `0 <= y <= 40` with a relative error below about 5e-16: `y = k ln 2 + r`
/// with `|r| <= ln 2 / 2`, `e^r - 1` by its Taylor series through `r^12`, then
/// `2^k (e^r - 1) + (2^k - 1)`, whose terms never cancel by more than about a bit.
#[inline(always)]
fn exp_minus_one<A: MultiplyAdd>(y: f64) -> f64 {
    // ln 2 split so that k * LN2_HIGH is exact for the k used here (fdlibm's ln2_hi, ln2_lo).
    const LN2_HIGH: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LOW: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    // Adding 1.5 * 2^52 rounds to an integer and leaves it in the low mantissa bits.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let shifted = y * std::f64::consts::LOG2_E + SHIFTER;
    let k = shifted - SHIFTER;
    let r = (y - k * LN2_HIGH) - k * LN2_LOW;
    // (e^r - 1) / r = 1 + r/2! + ... + r^11/12!.
    let mut p = 1.0 / 479_001_600.0; // 1/12!
    for d in [
        39_916_800.0,
        3_628_800.0,
        362_880.0,
        40_320.0,
        5040.0,
        720.0,
        120.0,
        24.0,
        6.0,
        2.0,
        1.0,
    ] {
        p = A::mul_add(p, r, 1.0 / d);
    }
    // 2^k from k's bits (0 <= k <= 58, so a normal f64).
    let k_bits = shifted.to_bits().wrapping_sub(SHIFTER.to_bits());
    let scale = f64::from_bits(k_bits.wrapping_add(1023) << 52);
    A::mul_add(scale, p * r, scale - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference(x: f32) -> f32 {
        f64::from(x).tanh() as f32
    }

    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn special_values_match_libm() {
        for x in [
            0.0,
            -0.0,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            1e-45,
            -1e-45,
            0.125,
            0.124_999_99,
            0.173_286_8, // the reductions k = 0 and k = 1 meet at 2|x| = ln 2 / 2
            -0.173_286_81,
            9.0,
            9.1,
            19.99,
            20.0,
            -20.0,
            88.0,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ] {
            assert!(same(tanh_f32(x), reference(x)), "x = {x:e}");
        }
    }

    #[test]
    fn every_input_on_a_fine_grid_matches_libm() {
        // Every 61st f32 bit pattern of both signs in [1e-30, 25]: about 29 million inputs, all
        // magnitudes and both reductions, through every path this CPU has: the scalar
        // function, the portable loop (no fused multiply-add) and the vectorised ones.
        let (from, to) = (1e-30_f32.to_bits(), 25.0_f32.to_bits());
        let grid: Vec<f32> = (from..=to)
            .step_by(61)
            .map(f32::from_bits)
            .flat_map(|x| [x, -x])
            .collect();
        type Path = (&'static str, fn(&mut [f32]));
        let mut paths: Vec<Path> = vec![
            ("portable", tanh_chunks::<Separate>),
            ("scalar", |v| v.iter_mut().for_each(|x| *x = tanh_f32(*x))),
        ];
        #[cfg(target_arch = "x86_64")]
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            // SAFETY (both): run only where the CPU has the features.
            paths.push(("avx2", |v| unsafe { tanh_in_place_avx2(v) }));
            if is_x86_feature_detected!("avx512f") {
                paths.push(("avx512", |v| unsafe { tanh_in_place_avx512(v) }));
            }
        }
        for (name, path) in paths {
            let mut fast = grid.clone();
            path(&mut fast);
            let mismatches: Vec<f32> = grid
                .iter()
                .zip(&fast)
                .filter(|&(&x, &t)| !same(t, reference(x)))
                .map(|(&x, _)| x)
                .collect();
            assert!(
                mismatches.is_empty(),
                "{name} differs from libm at {mismatches:?}"
            );
        }
    }

    #[test]
    fn in_place_equals_the_scalar_function_for_every_length() {
        let values: Vec<f32> = (0..1000).map(|i| (i as f32 - 500.0) * 0.031).collect();
        for len in [0, 1, 63, 64, 65, 1000] {
            let mut fast = values[..len].to_vec();
            tanh_in_place(&mut fast);
            let expected: Vec<f32> = values[..len].iter().map(|&x| reference(x)).collect();
            assert!(
                fast.iter().zip(&expected).all(|(a, b)| same(*a, *b)),
                "length {len}"
            );
        }
    }

    #[test]
    fn the_fast_value_is_accurate_far_inside_the_margin() {
        // The bit-identity rests on the approximation's error being far below MARGIN.
        let mut worst: f64 = 0.0;
        for i in 1..200_000 {
            let x = i as f64 * 1e-4;
            let exact = x.tanh();
            for approx in [tanh_f64_approx::<Separate>(x), tanh_f64_approx::<Fused>(x)] {
                worst = worst.max(((approx - exact) / exact).abs());
            }
        }
        assert!(worst < 1e-14, "relative error {worst:e}");
    }
}
