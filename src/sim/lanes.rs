//! One arithmetic for one value and for four: the [`Real`] trait, which
//! `f64` and `wide`'s `f64x4` (four doubles, one lane per candidate
//! configuration) implement with the same IEEE operations. Code written once
//! over `Real` (the shared sine and cosine of [`super::trig`], the closed-form
//! dynamics of [`super::engine::planar3`]) performs, in each lane, exactly the
//! operations the scalar instance performs, in the same order, so that a
//! lane's results are the bits of the same computation done alone. No fused
//! multiply-add is used by either.

use std::ops::{Add, Div, Mul, Sub};

use wide::{f64x4, u64x4, CmpGt, CmpLe};

/// How many lanes [`F64x4`] has.
pub const LANES: usize = 4;

/// Four doubles, one per lane.
pub type F64x4 = f64x4;

/// A floating-point value, or several in lanes: the operations the shared
/// numerical kernels use, each the IEEE operation of `f64` in every lane.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// A truth value per lane.
    type Mask: Copy;
    /// `v` in every lane.
    fn splat(v: f64) -> Self;
    /// The sign flipped (`-x`, exact, -0.0 for 0.0).
    fn neg(self) -> Self;
    /// |x|.
    fn abs(self) -> Self;
    /// `self <= other` per lane (false for a NaN).
    fn le(self, other: Self) -> Self::Mask;
    /// `self > other` per lane (false for a NaN).
    fn gt(self, other: Self) -> Self::Mask;
    /// Both true, per lane.
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `t` where `mask` is true, `f` elsewhere, per lane.
    fn select(mask: Self::Mask, t: Self, f: Self) -> Self;
    /// From `(s, c)` = (sin r, cos r) and `shifted`, a value whose two
    /// lowest significand bits hold the quadrant n = k mod 4 of x = r + k
    /// pi/2: (sin x, cos x). Only exchanges and sign flips: exact.
    fn quadrant(shifted: Self, s: Self, c: Self) -> (Self, Self);
}

impl Real for f64 {
    type Mask = bool;

    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }

    #[inline(always)]
    fn neg(self) -> f64 {
        -self
    }

    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }

    #[inline(always)]
    fn le(self, other: f64) -> bool {
        self <= other
    }

    #[inline(always)]
    fn gt(self, other: f64) -> bool {
        self > other
    }

    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a & b
    }

    #[inline(always)]
    fn select(mask: bool, t: f64, f: f64) -> f64 {
        if mask {
            t
        } else {
            f
        }
    }

    #[inline(always)]
    fn quadrant(shifted: f64, s: f64, c: f64) -> (f64, f64) {
        let n = shifted.to_bits();
        let (s, c) = if n & 1 == 1 { (c, s) } else { (s, c) };
        // Sine negative in quadrants 2 and 3, cosine in 1 and 2.
        (
            f64::from_bits(s.to_bits() ^ ((n & 2) << 62)),
            f64::from_bits(c.to_bits() ^ ((n.wrapping_add(1) & 2) << 62)),
        )
    }
}

impl Real for f64x4 {
    type Mask = f64x4;

    #[inline(always)]
    fn splat(v: f64) -> f64x4 {
        f64x4::splat(v)
    }

    #[inline(always)]
    fn neg(self) -> f64x4 {
        self ^ f64x4::splat(-0.0)
    }

    #[inline(always)]
    fn abs(self) -> f64x4 {
        f64x4::abs(self)
    }

    #[inline(always)]
    fn le(self, other: f64x4) -> f64x4 {
        self.cmp_le(other)
    }

    #[inline(always)]
    fn gt(self, other: f64x4) -> f64x4 {
        self.cmp_gt(other)
    }

    #[inline(always)]
    fn and(a: f64x4, b: f64x4) -> f64x4 {
        a & b
    }

    #[inline(always)]
    fn select(mask: f64x4, t: f64x4, f: f64x4) -> f64x4 {
        mask.blend(t, f)
    }

    #[inline(always)]
    fn quadrant(shifted: f64x4, s: f64x4, c: f64x4) -> (f64x4, f64x4) {
        let n: u64x4 = bytemuck::cast(shifted);
        let one = u64x4::splat(1);
        let two = u64x4::splat(2);
        let odd: f64x4 = bytemuck::cast((n & one).cmp_eq(one));
        let (s, c) = (odd.blend(c, s), odd.blend(s, c));
        let sin_sign: f64x4 = bytemuck::cast((n & two) << 62_u32);
        let cos_sign: f64x4 = bytemuck::cast(((n + one) & two) << 62_u32);
        (s ^ sin_sign, c ^ cos_sign)
    }
}

/// Lane `i` of `v`.
#[inline(always)]
pub fn lane(v: F64x4, i: usize) -> f64 {
    v.as_array_ref()[i]
}

/// Four values as lanes.
#[inline(always)]
pub fn lanes(v: [f64; LANES]) -> F64x4 {
    f64x4::new(v)
}

/// Sets lane `i` of `v` to `x`.
#[inline(always)]
pub fn set(v: &mut F64x4, i: usize, x: f64) {
    v.as_array_mut()[i] = x;
}

/// All ones or all zeros: a lane of a mask for [`Real::select`].
#[inline(always)]
pub fn mask_bits(b: bool) -> f64 {
    if b {
        f64::from_bits(u64::MAX)
    } else {
        0.0
    }
}

/// All ones in the lanes where `m` holds, zeros elsewhere: a mask for
/// [`Real::select`].
#[inline(always)]
pub fn mask(m: [bool; LANES]) -> F64x4 {
    lanes(m.map(mask_bits))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_do_what_one_value_does() {
        let x = [1.5, -0.0, f64::NAN, -2.25];
        let y = [0.5, 0.0, 1.0, -3.0];
        let (vx, vy) = (lanes(x), lanes(y));
        let neg = Real::neg(vx);
        let abs = Real::abs(vx);
        let le = Real::select(vx.le(vy), F64x4::splat(1.0), F64x4::splat(0.0));
        let gt = Real::select(vx.gt(vy), F64x4::splat(1.0), F64x4::splat(0.0));
        for i in 0..LANES {
            assert_eq!(lane(neg, i).to_bits(), (-x[i]).to_bits());
            assert_eq!(lane(abs, i).to_bits(), x[i].abs().to_bits());
            assert_eq!(lane(le, i), f64::from(u8::from(x[i] <= y[i])));
            assert_eq!(lane(gt, i), f64::from(u8::from(x[i] > y[i])));
        }
        // Every quadrant, from shifted values whose low bits are 0..3.
        let base = 1.5 * 4_503_599_627_370_496.0;
        let shifted = lanes([base, base + 1.0, base + 2.0, base + 3.0]);
        let (s, c) = (lanes([0.25; 4]), lanes([0.75; 4]));
        let (vs, vc) = Real::quadrant(shifted, s, c);
        for i in 0..LANES {
            let (es, ec) = Real::quadrant(lane(shifted, i), 0.25, 0.75);
            assert_eq!((lane(vs, i), lane(vc, i)), (es, ec));
        }
        assert_eq!(Real::quadrant(base + 1.0, 0.25, 0.75), (0.75, -0.25));
        assert_eq!(Real::quadrant(base + 2.0, 0.25, 0.75), (-0.25, -0.75));
        assert_eq!(Real::quadrant(base + 3.0, 0.25, 0.75), (-0.75, 0.25));
    }
}
