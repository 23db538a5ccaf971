//! Vectors over the modes. Fixed-size arrays let the compiler unroll the mode loops for one to
//! three modes; the heap vector serves any other count.

/// A vector over the modes. Fixed-size arrays let the compiler unroll the mode loops; the
/// heap vector serves any other count.
pub(super) trait ModeVector: Clone {
    /// The vector with `f(i)` for mode i of `modes`.
    fn from_fn(modes: usize, f: impl FnMut(usize) -> f64) -> Self;
    fn values(&self) -> &[f64];
    fn values_mut(&mut self) -> &mut [f64];
}

impl<const N: usize> ModeVector for [f64; N] {
    fn from_fn(_modes: usize, f: impl FnMut(usize) -> f64) -> Self {
        std::array::from_fn(f)
    }

    #[inline(always)]
    fn values(&self) -> &[f64] {
        self
    }

    #[inline(always)]
    fn values_mut(&mut self) -> &mut [f64] {
        self
    }
}

impl ModeVector for Vec<f64> {
    fn from_fn(modes: usize, f: impl FnMut(usize) -> f64) -> Self {
        (0..modes).map(f).collect()
    }

    #[inline(always)]
    fn values(&self) -> &[f64] {
        self
    }

    #[inline(always)]
    fn values_mut(&mut self) -> &mut [f64] {
        self
    }
}

/// Σ_i a_i b_i (e.g. u_s = Σ_i φ_i y_i, Eq. 13).
#[inline(always)]
pub(super) fn dot<V: ModeVector>(a: &V, b: &V) -> f64 {
    a.values().iter().zip(b.values()).map(|(x, y)| x * y).sum()
}
