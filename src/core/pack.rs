//! The GLSL packing built-ins on the CPU (`packSnorm2x16`, `packUnorm2x16`, `packHalf2x16`)
//! and the octahedral encoding of directions: how the push block and the environment maps
//! put floats into 32-bit words that the shaders unpack.

use glam::Vec3;

fn pack_snorm16(v: f32) -> u32 {
    ((v.clamp(-1.0, 1.0) * 32767.0).round() as i16) as u16 as u32
}

/// Octahedral encoding of a unit vector, packed as GLSL `packSnorm2x16`.
pub fn oct_encode(v: Vec3) -> u32 {
    let l1 = v.x.abs() + v.y.abs() + v.z.abs();
    let mut e = glam::Vec2::new(v.x / l1, v.y / l1);
    if v.z < 0.0 {
        let sign = |c: f32| if c >= 0.0 { 1.0 } else { -1.0 };
        e = glam::Vec2::new((1.0 - e.y.abs()) * sign(e.x), (1.0 - e.x.abs()) * sign(e.y));
    }
    pack_snorm16(e.x) | (pack_snorm16(e.y) << 16)
}

/// As GLSL `packUnorm2x16`.
pub fn pack_unorm2x16(a: f32, b: f32) -> u32 {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 65535.0).round() as u32;
    q(a) | (q(b) << 16)
}

/// IEEE 754 binary16 bits of `v`, rounded to nearest even (as GLSL `packHalf2x16` converts):
/// overflow gives infinity, NaN stays NaN, small values become subnormals or zero.
pub fn f16_bits(v: f32) -> u16 {
    let x = v.to_bits();
    let sign = ((x >> 16) & 0x8000) as u16;
    let exp = ((x >> 23) & 0xff) as i32;
    let mantissa = x & 0x7f_ffff;
    if exp == 0xff {
        return sign | 0x7c00 | if mantissa != 0 { 0x200 } else { 0 };
    }
    let e = exp - 127 + 15;
    if e >= 0x1f {
        return sign | 0x7c00;
    }
    // Keep `shift` low bits off `m`, rounding to nearest even; a carry out of the mantissa
    // correctly bumps the exponent (up to infinity).
    let round = |m: u32, shift: u32| {
        let kept = m >> shift;
        let rest = m & ((1 << shift) - 1);
        let halfway = 1 << (shift - 1);
        kept + u32::from(rest > halfway || (rest == halfway && kept & 1 == 1))
    };
    if e <= 0 {
        if e < -10 {
            return sign;
        }
        // Subnormal: the implicit bit joins the mantissa.
        return sign | round(mantissa | 0x80_0000, (14 - e) as u32) as u16;
    }
    sign | round(((e as u32) << 23) | mantissa, 13) as u16
}

/// As GLSL `packHalf2x16`.
pub fn pack_half2x16(a: f32, b: f32) -> u32 {
    f16_bits(a) as u32 | ((f16_bits(b) as u32) << 16)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oct_decode(p: u32) -> Vec3 {
        let s = |b: u32| ((b & 0xffff) as u16 as i16 as f32 / 32767.0).clamp(-1.0, 1.0);
        let (x, y) = (s(p), s(p >> 16));
        let mut v = Vec3::new(x, y, 1.0 - x.abs() - y.abs());
        if v.z < 0.0 {
            let sign = |c: f32| if c >= 0.0 { 1.0 } else { -1.0 };
            v = Vec3::new((1.0 - y.abs()) * sign(x), (1.0 - x.abs()) * sign(y), v.z);
        }
        v.normalize()
    }

    #[test]
    fn half_conversion_matches_the_half_crate() {
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            3.11,
            0.871,
            65504.0,
            65520.0,
            1e9,
            -1e9,
            6.1e-5,
            5.96e-8,
            2.98e-8,
            1e-10,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MIN_POSITIVE,
        ];
        // A sweep over exponents and mantissas, ties included.
        let mut bits: u32 = 0x3000_0000;
        while bits < 0x4800_0000 {
            values.push(f32::from_bits(bits));
            values.push(-f32::from_bits(bits + 0x1000));
            bits += 0x0000_0fff;
        }
        for v in values {
            assert_eq!(f16_bits(v), half::f16::from_f32(v).to_bits(), "{v:e}");
        }
        assert!(half::f16::from_bits(f16_bits(f32::NAN)).is_nan());
    }

    #[test]
    fn octahedral_round_trip() {
        for v in [
            Vec3::X,
            -Vec3::Y,
            Vec3::new(-0.45, 0.6, 0.65),
            Vec3::new(0.3, 0.35, -0.89),
            Vec3::new(-0.1, -0.2, -0.97),
        ] {
            let v = v.normalize();
            assert!(oct_decode(oct_encode(v)).angle_between(v) < 1e-3);
        }
    }
}
