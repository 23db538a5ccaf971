//! Which end of the path a pedestrian enters at. Solvers integrate each walker in its own path
//! coordinate s (0 at its entrance) and map it to the structure's x only where they read mode
//! shapes, so a walker from the far end needs no other change.

/// The walking direction along a structure of length L.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Direction {
    /// Enters at x = 0 and walks towards +x: x = s.
    #[default]
    Forward,
    /// Enters at x = L and walks towards 0: x = L − s.
    Backward,
}

impl Direction {
    /// The structure coordinate x, m, of path coordinate `s_m` on a path of `length_m`.
    #[inline]
    pub fn to_structure_m(self, s_m: f64, length_m: f64) -> f64 {
        match self {
            Direction::Forward => s_m,
            Direction::Backward => length_m - s_m,
        }
    }

    /// dx/ds: +1 forward, −1 backward.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Forward => 1.0,
            Direction::Backward => -1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backward_mirrors_the_path() {
        assert_eq!(Direction::Forward.to_structure_m(10.0, 63.0), 10.0);
        assert_eq!(Direction::Backward.to_structure_m(10.0, 63.0), 53.0);
        assert_eq!(Direction::Backward.to_structure_m(0.0, 63.0), 63.0);
        assert_eq!(Direction::default(), Direction::Forward);
    }
}
