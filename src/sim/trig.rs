//! The sine and cosine of the rigid engine, one implementation for one
//! angle ([`sin_cos`]) and for four in lanes ([`sin_cos_lanes`]): the same
//! operations over [`Real`], so that a batched run's posture is the bits of
//! the same run alone.
//!
//! The angle x (rad) is reduced to r = x - k pi/2, |r| <= pi/4 (to within
//! rounding), with k = round(2x/pi) and pi/2 split into three parts (Cody
//! and Waite): P1 and P2 of 33 significant bits, so that k P1 and k P2 are
//! exact for |k| < 2^20, and P3 the next 53 bits, pi/2 to about 2^-122.
//! Over |x| <= [`REDUCED_RANGE`] (|k| <= 15916) the reduction's error stays
//! below 0.16 ulp of r even at the doubles nearest a multiple of pi/2
//! (|r| >= 6.2e-19, at x = 45.553 rad, k = 29). sin r and cos r are their
//! Taylor polynomials through r^17 and r^16 (the next terms are below
//! 1.2e-20 relative at pi/4), by Horner's rule; cos r = 1 - r^2/2 + ... with
//! the rounding of 1 - r^2/2 carried into the small terms. The quadrant
//! k mod 4 then swaps and negates. Against the libm crate's `sin` and `cos`,
//! the tests find at most [`ULP_BOUND`] ulp of difference, over 1e-300 to
//! 2.5e4 rad of either sign and at the doubles nearest every multiple of
//! pi/4 in range. An angle beyond the range, infinite or NaN goes to libm's
//! `sincos` (in the lanes, that lane alone): a joint angle there means a run
//! that has long diverged.

use super::lanes::{lane, F64x4, Real, LANES};

/// The largest |x| (rad) reduced here; beyond it libm's `sincos` is used.
pub const REDUCED_RANGE: f64 = 25_000.0;

/// The largest difference, in units in the last place of libm's value, the
/// tests find between [`sin_cos`] and libm's `sin` and `cos`.
pub const ULP_BOUND: u64 = 1;

/// 1.5 * 2^52: y + SHIFT - SHIFT rounds y (|y| < 2^51) to the nearest
/// integer, ties to even, and leaves it in the low bits of y + SHIFT.
const SHIFT: f64 = 6_755_399_441_055_744.0;
/// pi/2 = P1 + P2 + P3 + O(2^-122): the 33 leading bits, the next 33, and 53
/// more (`0x1.921fb544p0`, `0x1.0b4611a6p-34`, `0x1.3198a2e037073p-69`).
const P1: f64 = 1.570_796_326_734_125_6;
const P2: f64 = 6.077_100_506_303_966e-11;
const P3: f64 = 2.022_266_248_795_950_6e-21;

/// (-1)^(j+1) / (2j+3)!, j = 0..7: sin r = r + r^3 (S0 + r^2 S1 + ...).
const S: [f64; 8] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];

/// (-1)^j / (2j+4)!, j = 0..6: cos r = 1 - r^2/2 + r^4 (C0 + r^2 C1 + ...).
const C: [f64; 7] = [
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// sin x and cos x for |x| <= [`REDUCED_RANGE`] (meaningless beyond).
#[inline(always)]
fn reduced<T: Real>(x: T) -> (T, T) {
    let shifted = x * T::splat(std::f64::consts::FRAC_2_PI) + T::splat(SHIFT);
    let k = shifted - T::splat(SHIFT);
    let r = ((x - k * T::splat(P1)) - k * T::splat(P2)) - k * T::splat(P3);
    let z = r * r;
    let mut ps = T::splat(S[7]);
    for &s in S[..7].iter().rev() {
        ps = T::splat(s) + z * ps;
    }
    // r itself at r = 0: the correction's sign would turn -0.0 into +0.0.
    let sin = T::select(r.abs().gt(T::splat(0.0)), r + (r * z) * ps, r);
    let mut pc = T::splat(C[6]);
    for &c in C[..6].iter().rev() {
        pc = T::splat(c) + z * pc;
    }
    let half = T::splat(0.5) * z;
    let one = T::splat(1.0);
    let w = one - half;
    let cos = w + (((one - w) - half) + (z * z) * pc);
    T::quadrant(shifted, sin, cos)
}

/// (sin x, cos x) of an angle `x` (rad): the rigid engine's trigonometry.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= REDUCED_RANGE {
        reduced(x)
    } else {
        libm::sincos(x)
    }
}

/// [`sin_cos`] of each lane of `x`: the same bits, lane by lane.
#[inline]
pub fn sin_cos_lanes(x: F64x4) -> (F64x4, F64x4) {
    let (mut s, mut c) = reduced(x);
    let in_range = x.abs().le(F64x4::splat(REDUCED_RANGE));
    if !in_range.all() {
        // Each lane again by the scalar function, which takes the same
        // branch for it (beyond the range, NaN included: libm).
        let (ss, cs) = (s.as_array_mut(), c.as_array_mut());
        for i in 0..LANES {
            (ss[i], cs[i]) = sin_cos(lane(x, i));
        }
    }
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::lanes::lanes;

    /// Distance in ulps between `a` and the reference `b` (both finite):
    /// the number of doubles between them.
    fn ulps(a: f64, b: f64) -> u64 {
        let key = |x: f64| {
            let i = x.to_bits() as i64;
            if i < 0 {
                i64::MIN - i
            } else {
                i
            }
        };
        key(a).abs_diff(key(b))
    }

    fn worst(xs: impl Iterator<Item = f64>) -> (u64, f64) {
        let mut w = (0, 0.0);
        for x in xs {
            let (s, c) = sin_cos(x);
            let d = ulps(s, libm::sin(x)).max(ulps(c, libm::cos(x)));
            if d > w.0 {
                w = (d, x);
            }
        }
        w
    }

    /// A deterministic stream in [0, 1).
    fn uniform(n: usize, seed: u64) -> impl Iterator<Item = f64> {
        let mut s = seed;
        (0..n).map(move |_| {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        })
    }

    #[test]
    fn within_the_bound_of_libm_over_the_arms_range() {
        let pi = std::f64::consts::PI;
        let (d, x) = worst(uniform(200_000, 1).map(|u| (2.0 * u - 1.0) * 4.0 * pi));
        assert!(d <= ULP_BOUND, "{d} ulp at x = {x:e}");
    }

    #[test]
    fn within_the_bound_of_libm_over_every_magnitude() {
        // |x| log-uniform over 1e-300 .. REDUCED_RANGE, either sign.
        let lo = 1e-300_f64.ln();
        let hi = REDUCED_RANGE.ln();
        let xs = uniform(200_000, 2).zip(uniform(200_000, 3)).map(|(u, v)| {
            let m = (lo + u * (hi - lo)).exp().min(REDUCED_RANGE);
            if v < 0.5 {
                -m
            } else {
                m
            }
        });
        let (d, x) = worst(xs);
        assert!(d <= ULP_BOUND, "{d} ulp at x = {x:e}");
    }

    /// The hardest cases of the reduction: the doubles nearest k pi/4 (the
    /// quadrants' boundaries and middles), and two on either side.
    #[test]
    fn within_the_bound_of_libm_near_multiples_of_a_quarter_pi() {
        let quarter = std::f64::consts::FRAC_PI_4;
        let kmax = (REDUCED_RANGE / quarter) as i64;
        let xs = (-kmax..=kmax).flat_map(|k| {
            let x = k as f64 * quarter;
            // The magnitude moved by d ulps, the sign kept.
            let moved = move |d: i64| f64::from_bits((x.to_bits() as i64 + d) as u64);
            [-2, -1, 0, 1, 2]
                .map(|d| if x == 0.0 { x } else { moved(d) })
                .into_iter()
                .filter(|x| x.abs() <= REDUCED_RANGE)
        });
        let (d, x) = worst(xs);
        assert!(d <= ULP_BOUND, "{d} ulp at x = {x:e}");
    }

    #[test]
    fn exact_where_exactness_is_due_and_libm_beyond_the_range() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(-0.0);
        assert_eq!((s.to_bits(), c), ((-0.0_f64).to_bits(), 1.0));
        // Tiny angles: sin x = x, cos x = 1.
        for x in [1e-300, -5e-324, 1e-20, -3e-9] {
            assert_eq!(sin_cos(x), (x, 1.0), "{x:e}");
        }
        for x in [REDUCED_RANGE * (1.0 + f64::EPSILON), -1e6, 1e300] {
            assert_eq!(sin_cos(x), libm::sincos(x), "{x:e}");
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
    }

    #[test]
    fn lanes_give_the_bits_of_one_angle() {
        let mut xs: Vec<f64> = uniform(4000, 4).map(|u| (u - 0.5) * 20.0).collect();
        xs.extend([0.0, -0.0, 1e-300, 45.553_093_477_052]);
        xs.extend([
            REDUCED_RANGE,
            -(REDUCED_RANGE * (1.0 + f64::EPSILON)),
            f64::NAN,
            1e9,
        ]);
        xs.extend([f64::NEG_INFINITY, 2.0, -3.5, std::f64::consts::FRAC_PI_4]);
        for q in xs.chunks_exact(LANES) {
            let (s, c) = sin_cos_lanes(lanes([q[0], q[1], q[2], q[3]]));
            for (i, &x) in q.iter().enumerate() {
                let (es, ec) = sin_cos(x);
                assert_eq!(lane(s, i).to_bits(), es.to_bits(), "sin {x:e}");
                assert_eq!(lane(c, i).to_bits(), ec.to_bits(), "cos {x:e}");
            }
        }
    }
}
