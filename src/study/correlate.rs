//! Correlated random inputs (`correlations:`), e.g. step frequency and speed, which the
//! literature does not treat as independent (thesis Section 4.1.3, Fig. 50a).
//!
//! A Gaussian copula: each correlated input draws a standard normal score from its own
//! stream, the scores of a group are mixed by the Cholesky factor of the group's correlation
//! matrix, and each score is mapped through its input's own distribution. ρ is thus the
//! correlation of the normal scores: the Pearson correlation of the inputs when both are
//! normal, close to it for the other distributions.

use nalgebra::{DMatrix, DVector};

/// Inputs that are drawn together, with the Cholesky factor of their correlation matrix.
#[derive(Clone, Debug)]
pub struct Copula {
    /// Slots of the inputs, ascending.
    pub slots: Vec<usize>,
    lower: DMatrix<f64>,
}

impl Copula {
    /// Correlated scores z = L ε from independent standard normal scores `eps` (one per slot).
    pub fn correlate(&self, eps: &[f64]) -> Vec<f64> {
        (&self.lower * DVector::from_column_slice(eps))
            .iter()
            .copied()
            .collect()
    }
}

/// A correlation that cannot be used: the index of its `correlations` entry and why.
#[derive(Debug)]
pub struct CorrelationError {
    /// Index into `correlations`.
    pub entry: usize,
    /// What is wrong.
    pub message: String,
}

/// Group the pairs (slot a, slot b, ρ) into copulas: inputs linked by any chain of pairs are
/// drawn together. Each group's matrix must be positive definite.
pub fn copulas(pairs: &[(usize, usize, f64)]) -> Result<Vec<Copula>, CorrelationError> {
    let mut groups: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    for (entry, &(a, b, _)) in pairs.iter().enumerate() {
        let found: Vec<usize> = (0..groups.len())
            .filter(|&g| groups[g].0.contains(&a) || groups[g].0.contains(&b))
            .collect();
        let mut merged = (vec![a, b], vec![entry]);
        for &g in found.iter().rev() {
            let (slots, entries) = groups.remove(g);
            merged.0.extend(slots);
            merged.1.extend(entries);
        }
        merged.0.sort_unstable();
        merged.0.dedup();
        groups.push(merged);
    }
    let mut out = Vec::new();
    for (slots, entries) in groups {
        let n = slots.len();
        let mut m = DMatrix::<f64>::identity(n, n);
        for &e in &entries {
            let (a, b, rho) = pairs[e];
            let (i, j) = (pos(&slots, a), pos(&slots, b));
            if m[(i, j)] != 0.0 {
                return Err(CorrelationError {
                    entry: e,
                    message: "this pair is correlated twice".into(),
                });
            }
            m[(i, j)] = rho;
            m[(j, i)] = rho;
        }
        let Some(chol) = m.cholesky() else {
            return Err(CorrelationError {
                entry: *entries.iter().max().expect("a group has a pair"),
                message: "these correlations together are not a valid correlation matrix (not positive definite): lower some |rho|".into(),
            });
        };
        out.push(Copula {
            slots,
            lower: chol.l(),
        });
    }
    out.sort_by_key(|c| c.slots[0]);
    Ok(out)
}

fn pos(slots: &[usize], s: usize) -> usize {
    slots
        .iter()
        .position(|&x| x == s)
        .expect("slot in its group")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_scores_have_the_correlation() {
        let c = copulas(&[(3, 7, 0.6)]).unwrap();
        assert_eq!(c[0].slots, [3, 7]);
        let z = c[0].correlate(&[1.0, 0.0]);
        assert!((z[0] - 1.0).abs() < 1e-15 && (z[1] - 0.6).abs() < 1e-15);
        let z = c[0].correlate(&[0.0, 1.0]);
        assert!(z[0].abs() < 1e-15 && (z[1] - 0.8).abs() < 1e-15);
    }

    #[test]
    fn chains_merge_and_bad_matrices_are_refused() {
        let c = copulas(&[(1, 2, 0.5), (4, 5, 0.1), (2, 4, 0.3)]).unwrap();
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].slots, [1, 2, 4, 5]);
        let err = copulas(&[(1, 2, 0.9), (2, 3, 0.9), (1, 3, -0.9)]).unwrap_err();
        assert_eq!(err.entry, 2);
        assert!(copulas(&[(1, 2, 0.5), (2, 1, 0.4)]).is_err());
    }
}
