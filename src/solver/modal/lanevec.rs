//! One f64 per lane as a value with lane-wise arithmetic, for the lanes kernel
//! ([`lanes`](super::lanes)): every operator is a plain loop over the lanes, which the
//! compiler turns into packed SIMD instructions however large the expression around it, and
//! each lane gets exactly the IEEE operation it names (no contraction into FMA, no
//! reassociation), so a lane computes the scalar loop's bits.

use std::ops::{Add, AddAssign, Mul, MulAssign, Sub, SubAssign};

/// `W` lanes of f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Lanes<const W: usize>(pub(super) [f64; W]);

/// `W` lanes of a condition.
pub(super) type Mask<const W: usize> = [bool; W];

impl<const W: usize> Lanes<W> {
    /// Every lane `x`.
    #[inline(always)]
    pub(super) const fn splat(x: f64) -> Self {
        Lanes([x; W])
    }

    /// Lane `l` is `f(l)`.
    #[inline(always)]
    pub(super) fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Lanes(std::array::from_fn(f))
    }

    /// `a` where `mask` holds, else `self`.
    #[inline(always)]
    pub(super) fn select(self, mask: &Mask<W>, a: Self) -> Self {
        let mut r = self;
        for ((x, a), m) in r.0.iter_mut().zip(a.0).zip(mask) {
            *x = if *m { a } else { *x };
        }
        r
    }

    /// 1 / x per lane.
    #[inline(always)]
    pub(super) fn recip(self) -> Self {
        let mut r = self;
        for x in &mut r.0 {
            *x = 1.0 / *x;
        }
        r
    }

    /// |x| per lane.
    #[inline(always)]
    pub(super) fn abs(self) -> Self {
        Lanes(self.0.map(f64::abs))
    }
}

macro_rules! lane_op {
    ($trait:ident, $f:ident, $assign:ident, $fa:ident, $op:tt) => {
        impl<const W: usize> $trait for Lanes<W> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut r = self;
                for (x, o) in r.0.iter_mut().zip(o.0) {
                    *x $op o;
                }
                r
            }
        }
        impl<const W: usize> $assign for Lanes<W> {
            #[inline(always)]
            fn $fa(&mut self, o: Self) {
                for (x, o) in self.0.iter_mut().zip(o.0) {
                    *x $op o;
                }
            }
        }
    };
}

lane_op!(Add, add, AddAssign, add_assign, +=);
lane_op!(Sub, sub, SubAssign, sub_assign, -=);
lane_op!(Mul, mul, MulAssign, mul_assign, *=);

/// Σ_i a_i b_i per lane, summed as [`dot`](super::vector::dot) sums.
#[inline(always)]
pub(super) fn dot<const M: usize, const W: usize>(
    a: &[Lanes<W>; M],
    b: &[Lanes<W>; M],
) -> Lanes<W> {
    let mut r = [0.0; W];
    for (l, r) in r.iter_mut().enumerate() {
        *r = (0..M).map(|i| a[i].0[l] * b[i].0[l]).sum();
    }
    Lanes(r)
}
