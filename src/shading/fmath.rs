//! The floating-point primitives llvmpipe builds its shaders and fixed-function stages from,
//! evaluated the way its JIT code evaluates them.
//!
//! * [`mad`] is gallivm's `lp_build_fmuladd`: LLVM's `llvm.fmuladd`, which the JIT fuses into
//!   one FMA exactly when the host has FMA (and `GALLIUM_OVERRIDE_CPU_CAPS` does not hide it).
//!   Every other multiply and add is separately rounded, as in LLVM without fast-math flags.
//! * [`pow`] is `lp_build_pow` (`gallivm/lp_bld_arit.c`): `x == 0 ? 0 : exp2(log2(x) * y)` with
//!   gallivm's polynomial `exp2` (degree 5) and `log2` (degree 4). It is not correctly rounded;
//!   libm's `powf` differs from it by up to ~100 ULP at high exponents. How `x == 0` is tested
//!   changed between Mesa releases ([`ZeroTest`]), which the reference's profile chooses.
//! * [`rsqrt_approx`] is the x86 `rsqrtps` instruction that `lp_build_fast_rsqrt` emits. Its
//!   12-bit result is defined by the CPU, not by IEEE, so the reference runs the same instruction.
//! * [`DenormalsFlushed`]: llvmpipe's rasterizer threads (fragment stage, interpolation,
//!   resolve) run with the CPU's FTZ and DAZ bits set (`lp_rast.c`,
//!   `util_fpstate_set_denorms_to_zero`); the vertex stage and triangle setup do not. The
//!   reference sets the same bits around its per-pixel back end.

use std::sync::OnceLock;

/// Whether llvmpipe's JIT fuses `llvm.fmuladd` on this machine.
///
/// `util_cpu_detect` (`util/u_cpu_detect.c`) reports FMA only together with AVX, and
/// `GALLIUM_OVERRIDE_CPU_CAPS` set to `nosse`, `sse`, `sse2`, `sse3`, `ssse3` or `sse4.1` turns
/// AVX off and FMA with it (`avx` keeps both). `lp_bld_misc.cpp` then passes `+fma` / `-fma`.
pub fn host_fma() -> bool {
    static FMA: OnceLock<bool> = OnceLock::new();
    *FMA.get_or_init(|| {
        let override_caps = std::env::var("GALLIUM_OVERRIDE_CPU_CAPS").ok();
        let hidden =
            matches!(override_caps.as_deref(), Some("nosse" | "sse" | "sse2" | "sse3" | "ssse3" | "sse4.1"));
        cpu_has_fma_and_avx() && !hidden
    })
}

#[cfg(target_arch = "x86_64")]
fn cpu_has_fma_and_avx() -> bool {
    is_x86_feature_detected!("fma") && is_x86_feature_detected!("avx")
}

#[cfg(not(target_arch = "x86_64"))]
fn cpu_has_fma_and_avx() -> bool {
    false
}

/// While alive, the current thread flushes denormal results to zero and reads denormal inputs
/// as zero (MXCSR FTZ | DAZ, x86-64; elsewhere nothing changes), as llvmpipe's rasterizer
/// threads do. Dropping it restores the previous state.
pub struct DenormalsFlushed {
    #[cfg(target_arch = "x86_64")]
    saved: u32,
}

#[cfg(target_arch = "x86_64")]
impl DenormalsFlushed {
    /// MXCSR's flush-to-zero (bit 15) and denormals-are-zero (bit 6).
    const FTZ_DAZ: u32 = 0x8040;

    pub fn new() -> DenormalsFlushed {
        let mut saved = 0u32;
        // SAFETY: stmxcsr/ldmxcsr read and write the SSE control register through pointers to
        // live locals; FTZ and DAZ change only how denormals round, which the reference wants.
        unsafe {
            std::arch::asm!("stmxcsr [{}]", in(reg) &mut saved, options(nostack, preserves_flags));
            let flushed = saved | Self::FTZ_DAZ;
            std::arch::asm!("ldmxcsr [{}]", in(reg) &flushed, options(nostack, preserves_flags, readonly));
        }
        DenormalsFlushed { saved }
    }
}

#[cfg(target_arch = "x86_64")]
impl Drop for DenormalsFlushed {
    fn drop(&mut self) {
        // SAFETY: restores the value saved in `new`, from a live field.
        unsafe {
            std::arch::asm!("ldmxcsr [{}]", in(reg) &self.saved, options(nostack, preserves_flags, readonly));
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl DenormalsFlushed {
    pub fn new() -> DenormalsFlushed {
        DenormalsFlushed {}
    }
}

impl Default for DenormalsFlushed {
    fn default() -> Self {
        Self::new()
    }
}

/// `llvm.fmuladd(a, b, c)`: `a * b + c`, fused iff [`host_fma`].
#[inline(always)]
pub fn mad(a: f32, b: f32, c: f32) -> f32 {
    if host_fma() { fused(a, b, c) } else { a * b + c }
}

/// `a·b + c` with one rounding: the `vfmadd` instruction itself. `f32::mul_add` gives the same
/// value but, without FMA in the compile-time target features, as a call into libm on every
/// use, which is most of the cost of the per-pixel interpolation.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn fused(a: f32, b: f32, c: f32) -> f32 {
    let mut r = a;
    // SAFETY: only reached when `host_fma()` saw FMA on this CPU; the instruction reads and
    // writes registers only.
    unsafe {
        std::arch::asm!(
            "vfmadd213ss {r}, {b}, {c}", // r = b·r + c
            r = inout(xmm_reg) r,
            b = in(xmm_reg) b,
            c = in(xmm_reg) c,
            options(pure, nomem, nostack, preserves_flags),
        );
    }
    r
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn fused(a: f32, b: f32, c: f32) -> f32 {
    a.mul_add(b, c)
}

/// `lp_build_polynomial`: `Σ coeffs[i]·x^i`, split into even and odd halves in `x²` (each
/// step a `mad`), joined as `odd·x + even`.
fn polynomial(x: f32, coeffs: &[f64]) -> f32 {
    let x2 = x * x;
    let (mut even, mut odd): (Option<f32>, Option<f32>) = (None, None);
    for (i, &c) in coeffs.iter().enumerate().rev() {
        let c = c as f32;
        let acc = if i % 2 == 0 { &mut even } else { &mut odd };
        *acc = Some(match *acc {
            Some(a) => mad(x2, a, c),
            None => c,
        });
    }
    match (odd, even) {
        (Some(odd), Some(even)) => mad(odd, x, even),
        (None, Some(even)) => even,
        _ => unreachable!("a polynomial has a constant term"),
    }
}

/// `lp_build_exp2_polynomial` (`EXP_POLY_DEGREE == 5`): minimax 2^x on [0, 1). Kept as the C
/// source's doubles; gallivm rounds each to f32 when it builds the constant.
#[allow(clippy::excessive_precision)] // the digits of the C source, as written there
const EXP2_POLYNOMIAL: [f64; 6] = [
    1.000000000000000000000,
    0.693153073200168932794,
    0.240153617044375388211,
    0.0558263180532956664775,
    0.00898934009049466391101,
    0.00187757667519147912699,
];

/// `lp_build_log2_polynomial` (`LOG_POLY_DEGREE == 4`): log2((1+√z)/(1−√z))/√z on [0, 1/9).
#[allow(clippy::excessive_precision)] // the digits of the C source, as written there
const LOG2_POLYNOMIAL: [f64; 5] = [
    2.88539009343309178325,
    0.961791550404184197881,
    0.577440339438736392009,
    0.403343858251329912514,
    0.406718052498846252698,
];

/// `lp_build_exp2`: x clamped to [−126.99999, 128], split at `floor`, `2^ipart · P(fpart)`.
pub fn exp2(x: f32) -> f32 {
    if x.is_nan() {
        return x;
    }
    #[allow(clippy::manual_clamp)] // two steps in gallivm (min_ext, then max_ext)
    let x = x.min(128.0).max(-126.99999);
    let ipart = x.floor();
    let fpart = x - ipart;
    let expipart = f32::from_bits(((ipart as i32 + 127) << 23) as u32);
    expipart * polynomial(fpart, &EXP2_POLYNOMIAL)
}

/// `lp_build_log2_safe`: exponent plus `y·P(y²)` with `y = (m−1)/(m+1)`, `m` the mantissa in
/// [1, 2); −∞ at 0, NaN below 0, +∞ at +∞.
pub fn log2(x: f32) -> f32 {
    let bits = x.to_bits();
    let exponent = (((bits & 0x7f80_0000) >> 23) as i32 - 127) as f32;
    let mantissa = f32::from_bits((bits & 0x007f_ffff) | 1.0f32.to_bits());
    let y = (mantissa - 1.0) / (mantissa + 1.0);
    let z = y * y;
    let log = mad(y, polynomial(z, &LOG2_POLYNOMIAL), exponent);
    if x < 0.0 || x.is_nan() {
        f32::NAN
    } else if x == 0.0 {
        f32::NEG_INFINITY
    } else if x == f32::INFINITY {
        f32::INFINITY
    } else {
        log
    }
}

/// How `lp_build_pow` tests `x == 0` before it selects 0 there; only a NaN `x` tells the two
/// apart (vkshade's shaders never pass one: every `pow` takes a `max(·, 0)`, which llvmpipe's
/// `maxps` turns from NaN into 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ZeroTest {
    /// `lp_build_cmp`, `fcmp ueq`: NaN counts as zero, `pow(NaN, y) = 0` (Mesa 22.3).
    #[default]
    Unordered,
    /// `lp_build_cmp_ordered`, `fcmp oeq`: `pow(NaN, y) = NaN` (Mesa 25.0, seen in its JIT IR).
    Ordered,
}

/// GLSL `pow(x, y)` as llvmpipe evaluates it (`lp_build_pow`), its zero test as `zero` says.
pub fn pow(x: f32, y: f32, zero: ZeroTest) -> f32 {
    let is_zero = match zero {
        ZeroTest::Unordered => x == 0.0 || x.is_nan(),
        ZeroTest::Ordered => x == 0.0,
    };
    if is_zero { 0.0 } else { exp2(log2(x) * y) }
}

/// `rsqrtps`: the CPU's ~12-bit reciprocal square root estimate, as `lp_build_fast_rsqrt`
/// emits it (no Newton step). Only the sRGB encoder of llvmpipe uses it.
#[cfg(target_arch = "x86_64")]
pub fn rsqrt_approx(x: f32) -> f32 {
    use std::arch::x86_64::{_mm_cvtss_f32, _mm_rsqrt_ss, _mm_set_ss};
    // SAFETY: SSE is part of the x86_64 baseline; rsqrtss and rsqrtps share one estimate table.
    unsafe { _mm_cvtss_f32(_mm_rsqrt_ss(_mm_set_ss(x))) }
}

/// Without `rsqrtps`, the exact value: results then match llvmpipe only within tolerance.
#[cfg(not(target_arch = "x86_64"))]
pub fn rsqrt_approx(x: f32) -> f32 {
    1.0 / x.sqrt()
}

#[cfg(test)]
mod denormal_tests {
    use super::DenormalsFlushed;

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn denormals_flush_only_while_the_guard_lives() {
        let tiny = std::hint::black_box(f32::MIN_POSITIVE);
        let half = std::hint::black_box(0.5f32);
        assert!(tiny * half > 0.0, "denormal kept by default");
        {
            let _flushed = DenormalsFlushed::new();
            assert_eq!(std::hint::black_box(tiny * half), 0.0);
        }
        assert!(std::hint::black_box(tiny * half) > 0.0, "restored");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fused_multiply_add_rounds_once() {
        // (1 + 2^-12)² = 1 + 2^-11 + 2^-24: the last term is lost when the product rounds.
        let a = 1.0 + 2f32.powi(-12);
        let c = -(1.0 + 2f32.powi(-11));
        if cpu_has_fma_and_avx() {
            assert_eq!(fused(a, a, c), 2f32.powi(-24));
        }
        assert_eq!(a * a + c, 0.0);
        assert_eq!(mad(a, a, c), if host_fma() { 2f32.powi(-24) } else { 0.0 });
    }

    fn relative_error(a: f32, b: f32) -> f64 {
        ((a as f64 - b as f64) / b as f64).abs()
    }

    #[test]
    fn pow_is_close_to_libm() {
        // gallivm's approximations are good to ~2e-7 relative for log2 and ~1e-7 for exp2;
        // the product with y amplifies log2's absolute error by y.
        let mut worst: f64 = 0.0;
        for i in 1..=1000 {
            let x = i as f32 / 1000.0;
            for y in [0.5f32, 1.0, 2.0, 5.0, 20.0, 100.0, 128.0] {
                let expected = x.powf(y);
                if expected < 1e-30 {
                    continue;
                }
                let err = relative_error(pow(x, y, ZeroTest::Ordered), expected);
                worst = worst.max(err / y.max(1.0) as f64);
            }
        }
        assert!(worst < 2e-6, "worst relative error per unit exponent {worst}");
    }

    #[test]
    fn pow_of_zero_is_zero_and_of_one_is_one() {
        for zero in [ZeroTest::Unordered, ZeroTest::Ordered] {
            for y in [0.5f32, 1.0, 10.0, 128.0] {
                assert_eq!(pow(0.0, y, zero), 0.0);
                assert_eq!(pow(-0.0, y, zero), 0.0);
                assert_eq!(pow(1.0, y, zero), 1.0);
                assert_eq!(pow(0.25, y, zero), pow(0.25, y, ZeroTest::Unordered));
            }
        }
    }

    #[test]
    fn the_zero_tests_differ_only_at_nan() {
        assert_eq!(pow(f32::NAN, 2.0, ZeroTest::Unordered), 0.0);
        assert!(pow(f32::NAN, 2.0, ZeroTest::Ordered).is_nan());
    }

    #[test]
    fn exp2_and_log2_are_exact_at_powers_of_two() {
        for e in -20..20 {
            assert_eq!(exp2(e as f32), (e as f32).exp2(), "exp2({e})");
            assert_eq!(log2((e as f32).exp2()), e as f32, "log2(2^{e})");
        }
        assert_eq!(exp2(-200.0), 0.0, "clamped below -126.99999: the bits of 2^-127 are 0");
    }

    #[test]
    fn rsqrt_estimate_is_within_its_documented_error() {
        for x in [0.01f32, 0.5, 1.0, 2.0, 3.0, 1000.0] {
            let exact = 1.0 / (x as f64).sqrt();
            assert!(((rsqrt_approx(x) as f64 - exact) / exact).abs() < 1.5 * 2f64.powi(-12));
        }
    }
}
