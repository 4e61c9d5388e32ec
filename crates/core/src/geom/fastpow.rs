//! A fast, branch-free `x^e` for positive `x` (scalar and four SSE2 lanes, the same bits):
//! Bachmann's field takes 60 to 100 powers a step.

/// Taylor coefficients of e^t after the t^8 / 8! term, highest first (Horner's order), shared
/// by the scalar and the SSE2 power so both give the same bits.
pub(crate) const EXP_TAYLOR: [f32; 7] = [
    1.0 / 5040.0,
    1.0 / 720.0,
    1.0 / 120.0,
    1.0 / 24.0,
    1.0 / 6.0,
    1.0 / 2.0,
    1.0,
];

/// `x^e` for `x` in [1e-12, 1e30]: `exp2(e log2 x)` with short polynomials, branch-free so
/// that four lanes run at once (relative error under 2e-5; `libm::powf` took ~60 ns a call,
/// which made Bachmann's 60 to 100 pieces a step the bottleneck). Plain f32 arithmetic and
/// bit operations: the same bits natively and on wasm32.
#[inline(always)]
pub(crate) fn pow_pos(x: f32, e: f32) -> f32 {
    let bits = x.to_bits();
    let exp = (bits >> 23) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000); // [1, 2)
    // Reduce m to [sqrt(1/2), sqrt(2)).
    let big = m > core::f32::consts::SQRT_2;
    let m = if big { m * 0.5 } else { m };
    let exp = exp + big as i32;
    // ln m = 2 atanh(s), s = (m - 1) / (m + 1), |s| < 0.172: five terms leave < 2e-8.
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let ln_m = 2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 / 9.0))));
    let y = (e * (exp as f32 + ln_m * core::f32::consts::LOG2_E)).clamp(-126.0, 127.0);
    // floor(y) by truncation.
    let i = y as i32;
    let i = i - ((i as f32) > y) as i32;
    // 2^f = e^t, t = f ln 2 in [0, 0.694): Taylor to t^8 leaves < 2e-7.
    let t = (y - i as f32) * core::f32::consts::LN_2;
    let mut p = t * (1.0 / 40320.0);
    for c in EXP_TAYLOR {
        p = t * (c + p);
    }
    let p = 1.0 + p;
    p * f32::from_bits(((i + 127) as u32) << 23)
}

/// `pow_pos` on four lanes at once (the tests' handle on `pow4_sse2_v`): SSE2 on x86_64 (the same operations in the same order,
/// each exact in IEEE arithmetic, so the same bits as `pow_pos` lane by lane), `pow_pos` per
/// lane elsewhere.
#[cfg(test)]
pub(crate) fn pow4(x: [f32; 4], e: f32) -> [f32; 4] {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: SSE2 is part of the x86_64 baseline; the intrinsics only read and write
        // the local arrays.
        unsafe { pow4_sse2(x, e) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        x.map(|v| pow_pos(v, e))
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
unsafe fn pow4_sse2(x: [f32; 4], e: f32) -> [f32; 4] {
    use core::arch::x86_64::*;
    // SAFETY: SSE2 intrinsics on registers and the local arrays only.
    unsafe {
        let mut out = [0.0f32; 4];
        _mm_storeu_ps(out.as_mut_ptr(), pow4_sse2_v(_mm_loadu_ps(x.as_ptr()), e));
        out
    }
}

/// `pow4_sse2` on a register.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) unsafe fn pow4_sse2_v(
    xv: core::arch::x86_64::__m128,
    e: f32,
) -> core::arch::x86_64::__m128 {
    // SAFETY: SSE2 intrinsics on registers and the local arrays only.
    unsafe {
        use core::arch::x86_64::*;
        let ps = |v: f32| _mm_set1_ps(v);
        let bits = _mm_castps_si128(xv);
        let exp = _mm_sub_epi32(_mm_srli_epi32(bits, 23), _mm_set1_epi32(127));
        let m = _mm_castsi128_ps(_mm_or_si128(
            _mm_and_si128(bits, _mm_set1_epi32(0x007f_ffff)),
            _mm_set1_epi32(0x3f80_0000),
        ));
        let big = _mm_cmpgt_ps(m, ps(core::f32::consts::SQRT_2));
        let m = _mm_or_ps(
            _mm_and_ps(big, _mm_mul_ps(m, ps(0.5))),
            _mm_andnot_ps(big, m),
        );
        // big is all ones (-1 as an integer) where set: exp + 1 = exp - (-1).
        let exp = _mm_sub_epi32(exp, _mm_castps_si128(big));
        let one = ps(1.0);
        let s = _mm_div_ps(_mm_sub_ps(m, one), _mm_add_ps(m, one));
        let s2 = _mm_mul_ps(s, s);
        let mut q = _mm_div_ps(s2, ps(9.0));
        q = _mm_mul_ps(s2, _mm_add_ps(ps(1.0 / 7.0), q));
        q = _mm_mul_ps(s2, _mm_add_ps(ps(1.0 / 5.0), q));
        q = _mm_mul_ps(s2, _mm_add_ps(ps(1.0 / 3.0), q));
        let ln_m = _mm_mul_ps(_mm_mul_ps(ps(2.0), s), _mm_add_ps(one, q));
        let y = _mm_mul_ps(
            ps(e),
            _mm_add_ps(
                _mm_cvtepi32_ps(exp),
                _mm_mul_ps(ln_m, ps(core::f32::consts::LOG2_E)),
            ),
        );
        let y = _mm_min_ps(_mm_max_ps(y, ps(-126.0)), ps(127.0));
        let i = _mm_cvttps_epi32(y);
        let gt = _mm_cmpgt_ps(_mm_cvtepi32_ps(i), y);
        let i = _mm_add_epi32(i, _mm_castps_si128(gt));
        let t = _mm_mul_ps(
            _mm_sub_ps(y, _mm_cvtepi32_ps(i)),
            ps(core::f32::consts::LN_2),
        );
        let mut p = _mm_mul_ps(t, ps(1.0 / 40320.0));
        for c in EXP_TAYLOR {
            p = _mm_mul_ps(t, _mm_add_ps(ps(c), p));
        }
        p = _mm_add_ps(one, p);
        let scale = _mm_castsi128_ps(_mm_slli_epi32(_mm_add_epi32(i, _mm_set1_epi32(127)), 23));
        _mm_mul_ps(p, scale)
    }
}
