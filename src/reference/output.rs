//! Output merging: the colour target's formats, the clear values, the MSAA resolve.
//!
//! * **UNORM8** from the fragment stage (`lp_bld_conv.c` fast path): `rne(min(x, 1)·255)`,
//!   negatives and NaN to 0. Clear values are packed on the CPU by `float_to_ubyte`
//!   (`util/u_math.h`), a float trick that can round differently by one in rare ties.
//! * **sRGB8** from the fragment stage: `lp_bld_format_srgb.c`'s rational approximation
//!   `a·x^0.375 + b·x^0.5 + c` built from `rsqrtps` (the CPU's estimate, so the reference runs
//!   that instruction too), linear below 0.0031308. Clear values use Mesa's CPU encoder
//!   (`util_format_linear_float_to_srgb_8unorm`: ryg's 104-entry table with interpolation).
//! * **Float32**: stored as is.
//! * **Resolve** (4 → 1 sample): lavapipe blits with u_blitter's resolve shader: fetch each
//!   sample as float (UNORM: `s·(1/255)`; sRGB: llvmpipe's polynomial decode), sum them in
//!   sample order, multiply by 1/4, and store through the same conversion as a fragment.

use glam::Vec4;

use crate::frame::attachments::ColorFormat;
use crate::shading::fmath::{mad, rsqrt_approx};

/// A value in the colour target, one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Texel {
    /// UNORM8 or sRGB8 bytes.
    U8([u8; 4]),
    /// RGBA32F values.
    F32([f32; 4]),
}

/// llvmpipe's encoders of each colour attachment format, as the reference stores, clears and
/// fetches texels.
impl ColorFormat {
    /// A fragment's colour as stored.
    pub fn store(self, c: Vec4) -> Texel {
        match self {
            ColorFormat::Unorm8 => Texel::U8(c.to_array().map(unorm8)),
            ColorFormat::Srgb8 => {
                Texel::U8([srgb8_encode(c.x), srgb8_encode(c.y), srgb8_encode(c.z), unorm8_alpha_srgb(c.w)])
            }
            ColorFormat::Float32 => Texel::F32(c.to_array()),
        }
    }

    /// The clear colour as stored (packed on the CPU).
    pub fn clear(self, c: Vec4) -> Texel {
        match self {
            ColorFormat::Unorm8 => Texel::U8(c.to_array().map(float_to_ubyte)),
            ColorFormat::Srgb8 => Texel::U8([
                srgb8_encode_table(c.x),
                srgb8_encode_table(c.y),
                srgb8_encode_table(c.z),
                float_to_ubyte(c.w),
            ]),
            ColorFormat::Float32 => Texel::F32(c.to_array()),
        }
    }

    /// The texel a sample fetch of `t` returns, as float.
    fn fetch(self, t: Texel) -> Vec4 {
        match (self, t) {
            (ColorFormat::Unorm8, Texel::U8(b)) => Vec4::from_array(b.map(unorm8_to_float)),
            (ColorFormat::Srgb8, Texel::U8(b)) => {
                Vec4::new(srgb8_decode(b[0]), srgb8_decode(b[1]), srgb8_decode(b[2]), unorm8_to_float(b[3]))
            }
            (ColorFormat::Float32, Texel::F32(f)) => Vec4::from_array(f),
            _ => unreachable!("a texel of another format"),
        }
    }

    /// u_blitter's `util_make_fs_msaa_resolve`: `(((s0 + s1) + s2) + s3) · 0.25`, stored.
    pub fn resolve(self, samples: &[Texel]) -> Texel {
        let sum = samples.iter().map(|&t| self.fetch(t)).reduce(|a, b| a + b).unwrap();
        self.store(sum * (1.0 / samples.len() as f32))
    }
}

/// `cvtps2dq` then the saturating packs: round half to even, clamp to 0..=255.
fn pack_rne(x: f32) -> u8 {
    if x.is_nan() { 0 } else { x.round_ties_even().clamp(0.0, 255.0) as u8 }
}

/// The fragment path's float → UNORM8: `rne(min(x, 1)·255)`; NaN and negatives give 0.
pub fn unorm8(x: f32) -> u8 {
    if x.is_nan() { 0 } else { pack_rne(x.min(1.0) * 255.0) }
}

/// `float_to_ubyte` (`util/u_math.h`), which packs clear colours: `x·(255/256) + 32768`
/// leaves the rounded `x·255` in the low mantissa byte.
#[allow(clippy::neg_cmp_op_on_partial_ord)] // as in the C: NaN takes the first branch
pub fn float_to_ubyte(x: f32) -> u8 {
    if !(x > 0.0) {
        0
    } else if x >= 1.0 {
        255
    } else {
        (x * (255.0 / 256.0) + 32768.0).to_bits() as u8
    }
}

/// Texel fetch of an 8-bit UNORM channel (`lp_build_unsigned_norm_to_float`): `s·(1/255)`.
pub fn unorm8_to_float(s: u8) -> f32 {
    s as f32 * (1.0f64 / 255.0) as f32
}

/// The alpha of an sRGB target: `iround(clamp(a, 0, 1)·255)`.
fn unorm8_alpha_srgb(a: f32) -> u8 {
    let a = if a.is_nan() { 0.0 } else { a.clamp(0.0, 1.0) };
    pack_rne(a * 255.0)
}

/// `lp_build_linear_to_srgb` (8-bit): the fragment path's linear → sRGB encoder.
pub fn srgb8_encode(x: f32) -> u8 {
    let src = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    let x05 = src * rsqrt_approx(src);
    let x0375 = rsqrt_approx(rsqrt_approx(x05 * src));
    // The C constants mix float and double arithmetic; each is rounded to f32 once built.
    let a = (0.675f32 as f64 * 1.0622 * 255.0) as f32;
    let b = (0.325f32 as f64 * 1.0622 * 255.0) as f32;
    let c = -0.0620f32 * 255.0f32;
    let pow_final = a * x0375 + mad(b, x05, c);
    let lin = src * (12.92f32 * 255.0f32);
    let v = if src <= 0.0031308f32 { lin } else { pow_final };
    // lp_build_iround: cvtps2dq; the packing shifts without saturation, values stay in 0..=255.
    v.round_ties_even() as i32 as u8
}

/// `lp_build_srgb_to_linear` (8-bit): the texture fetch path's sRGB → linear decoder,
/// `s ≤ 15 ? s/(12.6·255) : P(s)` with a cubic in `s`.
pub fn srgb8_decode(s: u8) -> f32 {
    let s = s as f32;
    // `double coeffs[4]` initialised from float expressions: float precision.
    let coeffs: [f64; 4] = [
        0.0023f32 as f64,
        (0.0030f32 / 255.0f32) as f64,
        (0.6935f32 / (255.0f32 * 255.0f32)) as f64,
        (0.3012f32 / (255.0f32 * 255.0f32 * 255.0f32)) as f64,
    ];
    let lin = s * (1.0f32 / (12.6f32 * 255.0f32));
    // lp_build_polynomial, 4 coefficients: even = c0 + x²c2, odd = c1 + x²c3, odd·x + even.
    let x2 = s * s;
    let even = mad(x2, coeffs[2] as f32, coeffs[0] as f32);
    let odd = mad(x2, coeffs[3] as f32, coeffs[1] as f32);
    let poly = mad(odd, s, even);
    if s <= 15.0 { lin } else { poly }
}

/// ryg's `fp32_to_srgb8_tab4` (https://gist.github.com/rygorous/2203834), which Mesa
/// generates as `util_format_linear_to_srgb_helper_table`: per bucket of 13 exponents × 8
/// mantissa steps, `bias >> 9` in the high half and `scale` in the low half.
const LINEAR_TO_SRGB_TABLE: [u32; 104] = [
    0x0073000d, 0x007a000d, 0x0080000d, 0x0087000d, 0x008d000d, 0x0094000d, 0x009a000d, 0x00a1000d,
    0x00a7001a, 0x00b4001a, 0x00c1001a, 0x00ce001a, 0x00da001a, 0x00e7001a, 0x00f4001a, 0x0101001a,
    0x010e0033, 0x01280033, 0x01410033, 0x015b0033, 0x01750033, 0x018f0033, 0x01a80033, 0x01c20033,
    0x01dc0067, 0x020f0067, 0x02430067, 0x02760067, 0x02aa0067, 0x02dd0067, 0x03110067, 0x03440067,
    0x037800ce, 0x03df00ce, 0x044600ce, 0x04ad00ce, 0x051400ce, 0x057b00c5, 0x05dd00bc, 0x063b00b5,
    0x06970158, 0x07420142, 0x07e30130, 0x087b0120, 0x090b0112, 0x09940106, 0x0a1700fc, 0x0a9500f2,
    0x0b0f01cb, 0x0bf401ae, 0x0ccb0195, 0x0d950180, 0x0e56016e, 0x0f0d015e, 0x0fbc0150, 0x10630143,
    0x11070264, 0x1238023e, 0x1357021d, 0x14660201, 0x156601e9, 0x165a01d3, 0x174401c0, 0x182401af,
    0x18fe0331, 0x1a9602fe, 0x1c1502d2, 0x1d7e02ad, 0x1ed4028d, 0x201a0270, 0x21520256, 0x227d0240,
    0x239f0443, 0x25c003fe, 0x27bf03c4, 0x29a10392, 0x2b6a0367, 0x2d1d0341, 0x2ebe031f, 0x304d0300,
    0x31d105b0, 0x34a80555, 0x37520507, 0x39d504c5, 0x3c37048b, 0x3e7c0458, 0x40a8042a, 0x42bd0401,
    0x44c20798, 0x488e071e, 0x4c1c06b6, 0x4f76065d, 0x52a50610, 0x55ac05cc, 0x5892058f, 0x5b590559,
    0x5e0c0a23, 0x631c0980, 0x67db08f6, 0x6c55087f, 0x70940818, 0x74a007bd, 0x787d076c, 0x7c330723,
];

/// `util_format_linear_float_to_srgb_8unorm`: the CPU encoder that packs clear colours.
#[allow(clippy::neg_cmp_op_on_partial_ord)] // as in the C: NaN takes the first branch
pub fn srgb8_encode_table(x: f32) -> u8 {
    let almost_one = f32::from_bits(0x3f7f_ffff);
    let min_value = f32::from_bits((127 - 13) << 23);
    // Written so that NaN maps to the minimum, i.e. 0.
    let mut x = if !(x > min_value) { min_value } else { x };
    if x > almost_one {
        x = almost_one;
    }
    let bits = x.to_bits();
    let entry = LINEAR_TO_SRGB_TABLE[((bits - min_value.to_bits()) >> 20) as usize];
    let bias = (entry >> 16) << 9;
    let scale = entry & 0xffff;
    let t = (bits >> 12) & 0xff;
    ((bias + scale * t) >> 16) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact sRGB transfer function, for comparison.
    fn srgb_exact(x: f64) -> f64 {
        if x <= 0.0031308 { 12.92 * x } else { 1.055 * x.powf(1.0 / 2.4) - 0.055 }
    }

    #[test]
    fn unorm8_rounds_to_nearest_and_clamps() {
        assert_eq!(unorm8(0.0), 0);
        assert_eq!(unorm8(1.0), 255);
        assert_eq!(unorm8(-0.5), 0);
        assert_eq!(unorm8(2.0), 255);
        assert_eq!(unorm8(f32::NAN), 0);
        assert_eq!(unorm8(0.5), 128); // 127.5 → even
        for k in 0..=255u8 {
            assert_eq!(unorm8(k as f32 / 255.0), k);
            assert_eq!(float_to_ubyte(k as f32 / 255.0), k);
            assert_eq!(unorm8(unorm8_to_float(k)), k);
        }
    }

    #[test]
    fn srgb_encoders_have_exact_endpoints_and_are_monotonic() {
        // The fragment path's encoder rides on the CPU's rsqrt estimate, which is not
        // monotonic; it may step back by one where two estimates disagree.
        for (encode, slack) in [(srgb8_encode as fn(f32) -> u8, 1), (srgb8_encode_table, 0)] {
            assert_eq!(encode(0.0), 0);
            assert_eq!(encode(1.0), 255);
            assert_eq!(encode(-1.0), 0);
            assert_eq!(encode(2.0), 255);
            let mut last = 0;
            let mut worst: f64 = 0.0;
            for i in 0..=100_000 {
                let x = i as f32 / 100_000.0;
                let s = encode(x);
                assert!(s as u32 + slack >= last as u32, "not monotonic at {x}");
                // Mesa's bound: 0.6 of a step against the unrounded exact value, plus the
                // rounding of the approximation's own error (±0.17 for the fragment path).
                let err = (s as f64 - 255.0 * srgb_exact(x as f64)).abs();
                worst = worst.max(err);
                assert!(err <= 0.7, "{x}: {s}");
                last = last.max(s);
            }
            assert!(worst > 0.3, "a real approximation, not the exact curve");
        }
    }

    #[test]
    fn srgb_decode_round_trips_every_byte() {
        // lp_bld_format_srgb.c's requirement: decode then encode returns the byte.
        for s in 0..=255u8 {
            assert_eq!(srgb8_encode(srgb8_decode(s)), s, "byte {s}");
        }
    }

    #[test]
    fn resolve_averages_in_sample_order() {
        let t = ColorFormat::Unorm8;
        let s = |r: u8, b: u8| Texel::U8([r, 255, b, 255]);
        // Means 191.25 and 100.25 round down, 63.75 up.
        let samples = [s(0, 100), s(255, 101), s(255, 100), s(255, 100)];
        assert_eq!(t.resolve(&samples), Texel::U8([191, 255, 100, 255]));
        let samples = [s(0, 0), s(255, 0), s(0, 0), s(0, 0)];
        assert_eq!(t.resolve(&samples), Texel::U8([64, 255, 0, 255]));
        let f = ColorFormat::Float32;
        let samples = [
            Texel::F32([1.0, 0.0, 0.0, 1.0]),
            Texel::F32([0.0; 4]),
            Texel::F32([0.0; 4]),
            Texel::F32([0.0; 4]),
        ];
        assert_eq!(f.resolve(&samples), Texel::F32([0.25, 0.0, 0.0, 0.25]));
    }
}
