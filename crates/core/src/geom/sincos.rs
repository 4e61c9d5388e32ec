//! `libm::sincosf` for a fan of angles, four at a time in AVX2, bit for bit: libm 0.2's
//! `sincosf` (FreeBSD's `s_sinf.c`) with its branches turned into per-lane selects of the
//! kernels' f64 argument and of the signs, and its kernels (`k_sinf`, `k_cosf`) with the
//! same f64 operations in the same order. Why: the RL observation needs 60 sines and cosines
//! per step, which as 60 calls were a third of the ray fan. Angles libm sends to its slow
//! reduction (|x| >= 2^28 pi/2), tiny ones (|x| < 2^-12) and NaN or infinities are libm's own
//! call; on CPUs without AVX2 (and other targets) every angle is. (Two at a time in SSE2
//! was no faster than libm's 60 calls.)

/// `(sin, cos)[k] = libm::sincosf(x[k])`, bit for bit.
#[inline(always)]
pub fn sincosf_fan<const N: usize>(x: &[f32; N], sin: &mut [f32; N], cos: &mut [f32; N]) {
    #[cfg(target_arch = "x86_64")]
    if N <= 64 && std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above); loads and stores stay inside the
        // three arrays (quads 4j..4j + 4 <= N).
        let odd = unsafe { avx2::quads(x, sin, cos) };
        for k in (N - N % 4)..N {
            (sin[k], cos[k]) = libm::sincosf(x[k]);
        }
        if odd != 0 {
            for k in 0..N - N % 4 {
                if odd & (1u64 << k) != 0 {
                    (sin[k], cos[k]) = libm::sincosf(x[k]);
                }
            }
        }
        return;
    }
    for k in 0..N {
        (sin[k], cos[k]) = libm::sincosf(x[k]);
    }
}

#[cfg(target_arch = "x86_64")]
#[allow(clippy::excessive_precision, clippy::approx_constant)] // libm's literals, as it has them
mod avx2 {
    use core::arch::x86_64::*;

    // k_sinf.rs: |sin(x)/x - s(x)| < 2**-37.5 (~[-4.89e-12, 4.824e-12]).
    const S1: f64 = -0.166666666416265235595; /* -0x15555554cbac77.0p-55 */
    const S2: f64 = 0.0083333293858894631756; /*  0x111110896efbb2.0p-59 */
    const S3: f64 = -0.000198393348360966317347; /* -0x1a00f9e2cae774.0p-65 */
    const S4: f64 = 0.0000027183114939898219064; /*  0x16cd878c3b46a7.0p-71 */
    // k_cosf.rs: |cos(x) - c(x)| < 2**-34.1 (~[-5.37e-11, 5.295e-11]).
    const C0: f64 = -0.499999997251031003120; /* -0x1ffffffd0c5e81.0p-54 */
    const C1: f64 = 0.0416666233237390631894; /*  0x155553e1053a42.0p-57 */
    const C2: f64 = -0.00138867637746099294692; /* -0x16c087e80f1e27.0p-62 */
    const C3: f64 = 0.0000243904487962774090654; /*  0x199342e0ee5069.0p-68 */
    // sincosf.rs: small multiples of pi/2 rounded to double precision.
    const PI_2: f64 = 0.5 * 3.1415926535897931160E+00;
    const S1PIO2: f64 = 1.0 * PI_2;
    const S2PIO2: f64 = 2.0 * PI_2;
    const S3PIO2: f64 = 3.0 * PI_2;
    const S4PIO2: f64 = 4.0 * PI_2;
    // rem_pio2f.rs: the medium-size reduction.
    const TOINT: f64 = 1.5 / f64::EPSILON;
    const INV_PIO2: f64 = 6.36619772367581382433e-01;
    const PIO2_1: f64 = 1.57079631090164184570e+00;
    const PIO2_1T: f64 = 1.58932547735281966916e-08;

    /// libm's thresholds on |x|'s bits as f32 values (for |x| not NaN, |x| <= T as floats is
    /// `ix <= T` as bits): pi/4, 3 pi/4, 5 pi/4, 7 pi/4, 9 pi/4, 2^-12, 2^28 pi/2.
    fn t(bits: u32) -> f64 {
        f32::from_bits(bits) as f64
    }

    /// The quads `4j..4j + 4` of the fan; returns the lanes left to libm (bit k).
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn quads<const N: usize>(
        x: &[f32; N],
        sin: &mut [f32; N],
        cos: &mut [f32; N],
    ) -> u64 {
        // SAFETY: register arithmetic; each load and store touches the four f32s of a quad.
        unsafe {
            let sign_bit = _mm256_set1_pd(-0.0);
            let (t0, t1, t2) = (
                _mm256_set1_pd(t(0x3f490fda)),
                _mm256_set1_pd(t(0x4016cbe3)),
                _mm256_set1_pd(t(0x407b53d1)),
            );
            let (t3, t4) = (_mm256_set1_pd(t(0x40afeddf)), _mm256_set1_pd(t(0x40e231d5)));
            let (tiny, big) = (_mm256_set1_pd(t(0x39800000)), _mm256_set1_pd(t(0x4dc90fdb)));
            let (one_i, two_i) = (_mm256_set1_epi64x(1), _mm256_set1_epi64x(2));
            // Bit `b` (1 or 2) of each 64-bit lane as a whole-lane mask.
            let bit = |v: __m256i, b: __m256i| {
                _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(v, b), b))
            };
            let sel = |m: __m256d, a: __m256d, b: __m256d| _mm256_blendv_pd(b, a, m);
            let splat = _mm256_set1_pd;
            let mut odd = 0u64;
            for j in 0..N / 4 {
                let k = 4 * j;
                let x64 = _mm256_cvtps_pd(_mm_loadu_ps(x.as_ptr().add(k)));
                let ax = _mm256_andnot_pd(sign_bit, x64);
                let neg = _mm256_cmp_pd::<_CMP_LT_OQ>(x64, _mm256_setzero_pd());
                // Regions: r_i is |x| beyond threshold i; m1 = r0 & !r1, ...
                let r0 = _mm256_cmp_pd::<_CMP_GT_OQ>(ax, t0);
                let r1 = _mm256_cmp_pd::<_CMP_GT_OQ>(ax, t1);
                let r2 = _mm256_cmp_pd::<_CMP_GT_OQ>(ax, t2);
                let r3 = _mm256_cmp_pd::<_CMP_GT_OQ>(ax, t3);
                let r4 = _mm256_cmp_pd::<_CMP_GT_OQ>(ax, t4);
                let m1 = _mm256_andnot_pd(r1, r0);
                let m2 = _mm256_andnot_pd(r2, r1);
                let m3 = _mm256_andnot_pd(r3, r2);
                // libm: NaN (no ordered comparison holds), |x| < 2^-12, |x| >= 2^28 pi/2.
                let keep = _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GE_OQ>(ax, tiny),
                    _mm256_cmp_pd::<_CMP_LT_OQ>(ax, big),
                );
                odd |= ((_mm256_movemask_pd(keep) ^ 15) as u64) << k;
                // The small regions' argument: x + c if negative; else c - x at 3 pi/4
                // (region 1), x - c beyond.
                let c = sel(
                    m1,
                    splat(S1PIO2),
                    sel(m2, splat(S2PIO2), sel(m3, splat(S3PIO2), splat(S4PIO2))),
                );
                let small = sel(
                    neg,
                    _mm256_add_pd(x64, c),
                    sel(m1, _mm256_sub_pd(c, x64), _mm256_sub_pd(x64, c)),
                );
                // rem_pio2f's medium size: n = rint(x 2/pi), y = x - n pi/2 in two parts; n
                // mod 4 from `tmp`'s last bits (its ulp is 1; 1.5 2^52 is 0 mod 4).
                let tmp = _mm256_add_pd(_mm256_mul_pd(x64, splat(INV_PIO2)), splat(TOINT));
                let f_n = _mm256_sub_pd(tmp, splat(TOINT));
                let medium = _mm256_sub_pd(
                    _mm256_sub_pd(x64, _mm256_mul_pd(f_n, splat(PIO2_1))),
                    _mm256_mul_pd(f_n, splat(PIO2_1T)),
                );
                let y = sel(r4, medium, sel(r0, small, x64));
                // Quadrant n: (s, c), (c, -s), (-s, -c), (-c, s).
                let n = _mm256_castpd_si256(tmp);
                let (q1, q2) = (bit(n, one_i), bit(n, two_i));
                let q12 = _mm256_xor_pd(q1, q2); // n is 1 or 2
                // The small regions as libm has them: region 1 swaps (and negates sin if
                // x < 0), 2 negates both, 3 swaps and negates cos if x < 0 else sin, 4 none.
                let swap = sel(r4, q1, _mm256_or_pd(m1, m3));
                let neg_s = sel(
                    r4,
                    q2,
                    _mm256_or_pd(
                        _mm256_or_pd(_mm256_and_pd(m1, neg), m2),
                        _mm256_andnot_pd(neg, m3),
                    ),
                );
                let neg_c = sel(r4, q12, _mm256_or_pd(m2, _mm256_and_pd(m3, neg)));
                // k_sinf and k_cosf (no fused multiply-add: the same roundings as libm).
                let z = _mm256_mul_pd(y, y);
                let w = _mm256_mul_pd(z, z);
                let r = _mm256_add_pd(splat(S3), _mm256_mul_pd(z, splat(S4)));
                let s = _mm256_mul_pd(z, y);
                let ks = _mm256_add_pd(
                    _mm256_add_pd(
                        y,
                        _mm256_mul_pd(s, _mm256_add_pd(splat(S1), _mm256_mul_pd(z, splat(S2)))),
                    ),
                    _mm256_mul_pd(_mm256_mul_pd(s, w), r),
                );
                let rc = _mm256_add_pd(splat(C2), _mm256_mul_pd(z, splat(C3)));
                let kc = _mm256_add_pd(
                    _mm256_add_pd(
                        _mm256_add_pd(splat(1.0), _mm256_mul_pd(z, splat(C0))),
                        _mm256_mul_pd(w, splat(C1)),
                    ),
                    _mm256_mul_pd(_mm256_mul_pd(w, z), rc),
                );
                // Select and negate before rounding to f32: rounding to nearest is symmetric,
                // so -(v as f32) == (-v) as f32, as libm's -k_cosf(y).
                let sv = _mm256_xor_pd(sel(swap, kc, ks), _mm256_and_pd(neg_s, sign_bit));
                let cv = _mm256_xor_pd(sel(swap, ks, kc), _mm256_and_pd(neg_c, sign_bit));
                _mm_storeu_ps(sin.as_mut_ptr().add(k), _mm256_cvtpd_ps(sv));
                _mm_storeu_ps(cos.as_mut_ptr().add(k), _mm256_cvtpd_ps(cv));
            }
            odd
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn check(xs: &[f32]) {
        let mut x = [0.0f32; 60];
        for chunk in xs.chunks(60) {
            x[..chunk.len()].copy_from_slice(chunk);
            let (mut s, mut c) = ([0.0f32; 60], [0.0f32; 60]);
            sincosf_fan(&x, &mut s, &mut c);
            for k in 0..60 {
                let (ws, wc) = libm::sincosf(x[k]);
                assert_eq!(
                    (s[k].to_bits(), c[k].to_bits()),
                    (ws.to_bits(), wc.to_bits()),
                    "x = {} ({:#x})",
                    x[k],
                    x[k].to_bits()
                );
            }
        }
        // An odd length: the last angle is libm's own call.
        let mut y = [0.0f32; 7];
        let (mut s, mut c) = ([0.0f32; 7], [0.0f32; 7]);
        for chunk in xs.chunks(7).take(1000) {
            y[..chunk.len()].copy_from_slice(chunk);
            sincosf_fan(&y, &mut s, &mut c);
            for k in 0..7 {
                assert_eq!(s[k].to_bits(), libm::sincosf(y[k]).0.to_bits());
                assert_eq!(c[k].to_bits(), libm::sincosf(y[k]).1.to_bits());
            }
        }
    }

    /// Every branch of libm's `sincosf`, its thresholds either side, random angles of every
    /// size and random bit patterns (NaN and infinities among them), and fans as the rays
    /// make them: the fan's bits are libm's.
    #[test]
    fn fan_is_libm_bit_for_bit() {
        let mut xs = Vec::new();
        for t in [
            0x39800000u32,
            0x3f490fda,
            0x4016cbe3,
            0x407b53d1,
            0x40afeddf,
            0x40e231d5,
            0x4dc90fdb,
            0x7f800000,
        ] {
            for d in -3i64..=3 {
                let b = (t as i64 + d) as u32;
                xs.push(f32::from_bits(b));
                xs.push(-f32::from_bits(b));
            }
        }
        xs.extend([
            0.0,
            -0.0,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MIN_POSITIVE,
            1e-40,
        ]);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
        for i in 0..2_000_000 {
            let x = match i % 5 {
                0 => (rng.random::<f32>() - 0.5) * 20.0,
                1 => (rng.random::<f32>() - 0.5) * 2e4,
                2 => f32::from_bits(rng.random::<u32>()),
                3 => (rng.random::<f32>() - 0.5) * 1e9,
                _ => (rng.random::<f32>() - 0.5) * 0.01,
            };
            xs.push(x);
        }
        check(&xs);
        let step = 2.0 * std::f32::consts::PI / 60.0;
        for i in 0..5000 {
            let h = (i as f32 - 2500.0) * 0.0123;
            let fan: Vec<f32> = (0..60).map(|k| h + step * k as f32).collect();
            check(&fan);
        }
    }
}
