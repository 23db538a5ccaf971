//! Nelder–Mead on the unit cube (the calibration's optimiser, docs/study-format.md
//! "Calibration"): the simplex method with the standard coefficients (reflection 1,
//! expansion 2, contraction ½, shrink ½), every trial point clamped into [0, 1]ⁿ. Written
//! here rather than taken from a crate because the calibration needs bounds, an objective
//! that may stop the search (a row matched, its budget spent) and a fixed evaluation order
//! for bit-identical runs; it is small and tested below.

/// Minimise `f` from `x0` (whose value `f0` is known) with an initial simplex of edge `step`
/// along each axis (turned inwards at a face of the cube), until `f` answers `None` (stop),
/// or the simplex is smaller than `tolerance` along every axis. An infinite value (an
/// invalid candidate) is worse than every finite one. Returns the evaluations made.
pub fn minimise(
    x0: &[f64],
    f0: f64,
    step: f64,
    tolerance: f64,
    mut f: impl FnMut(&[f64]) -> Option<f64>,
) -> usize {
    let n = x0.len();
    let mut evaluations = 0;
    let mut eval = |x: &[f64]| {
        evaluations += 1;
        f(x).map(|v| if v.is_nan() { f64::INFINITY } else { v })
    };
    let mut simplex: Vec<(Vec<f64>, f64)> = vec![(x0.to_vec(), f0)];
    for i in 0..n {
        let mut x = x0.to_vec();
        x[i] = if x0[i] + step <= 1.0 {
            x0[i] + step
        } else {
            x0[i] - step
        };
        let Some(v) = eval(&x) else {
            return evaluations;
        };
        simplex.push((x, v));
    }
    loop {
        // Stable: of equal values the earlier vertex stays first.
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let size = simplex[1..]
            .iter()
            .flat_map(|(x, _)| x.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if size < tolerance {
            return evaluations;
        }
        let worst = simplex[n].clone();
        let centroid: Vec<f64> = (0..n)
            .map(|j| simplex[..n].iter().map(|(x, _)| x[j]).sum::<f64>() / n as f64)
            .collect();
        let towards = |from: &[f64], to: &[f64], t: f64| -> Vec<f64> {
            from.iter()
                .zip(to)
                .map(|(a, b)| (a + t * (b - a)).clamp(0.0, 1.0))
                .collect()
        };
        let reflected = towards(&centroid, &worst.0, -1.0);
        let Some(fr) = eval(&reflected) else {
            return evaluations;
        };
        if fr < simplex[0].1 {
            let expanded = towards(&centroid, &worst.0, -2.0);
            let Some(fe) = eval(&expanded) else {
                return evaluations;
            };
            simplex[n] = if fe < fr {
                (expanded, fe)
            } else {
                (reflected, fr)
            };
            continue;
        }
        if fr < simplex[n - 1].1 {
            simplex[n] = (reflected, fr);
            continue;
        }
        let (contracted, bar) = if fr < worst.1 {
            (towards(&centroid, &reflected, 0.5), fr)
        } else {
            (towards(&centroid, &worst.0, 0.5), worst.1)
        };
        let Some(fc) = eval(&contracted) else {
            return evaluations;
        };
        if fc < bar {
            simplex[n] = (contracted, fc);
            continue;
        }
        let best = simplex[0].0.clone();
        for vertex in &mut simplex[1..] {
            let x = towards(&best, &vertex.0, 0.5);
            let Some(v) = eval(&x) else {
                return evaluations;
            };
            *vertex = (x, v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::minimise;

    /// Runs `minimise` on `f` with a budget; returns the best point, value and evaluations.
    fn run(x0: &[f64], budget: usize, f: impl Fn(&[f64]) -> f64) -> (Vec<f64>, f64, usize) {
        let mut best = (x0.to_vec(), f(x0));
        let mut used = 0;
        let n = minimise(x0, best.1, 0.1, 1e-9, |x| {
            used += 1;
            if used > budget {
                return None;
            }
            let v = f(x);
            if v < best.1 {
                best = (x.to_vec(), v);
            }
            Some(v)
        });
        (best.0, best.1, n)
    }

    #[test]
    fn finds_an_interior_minimum() {
        let f = |x: &[f64]| 3.0 * (x[0] - 0.31).powi(2) + (x[1] - 0.72).powi(2);
        let (x, v, _) = run(&[0.9, 0.1], 400, f);
        assert!(
            (x[0] - 0.31).abs() < 1e-4 && (x[1] - 0.72).abs() < 1e-4,
            "{x:?}"
        );
        assert!(v < 1e-8);
    }

    #[test]
    fn a_minimum_outside_the_cube_ends_on_its_face() {
        let f = |x: &[f64]| (x[0] - 1.4).powi(2) + (x[1] - 0.5).powi(2);
        let (x, _, _) = run(&[0.2, 0.2], 400, f);
        assert!(
            (x[0] - 1.0).abs() < 1e-6 && (x[1] - 0.5).abs() < 1e-4,
            "{x:?}"
        );
    }

    #[test]
    fn invalid_regions_are_avoided_and_the_budget_stops_it() {
        // x0 > 0.6 is invalid (infinite): the minimum is on its edge.
        let f = |x: &[f64]| {
            if x[0] > 0.6 {
                f64::INFINITY
            } else {
                (x[0] - 0.8).powi(2) + (x[1] - 0.3).powi(2)
            }
        };
        let (x, v, _) = run(&[0.1, 0.9], 500, f);
        assert!(
            x[0] <= 0.6 && x[0] > 0.59 && (x[1] - 0.3).abs() < 1e-3,
            "{x:?}"
        );
        assert!(v.is_finite());
        let (_, _, n) = run(&[0.1, 0.9], 7, f);
        assert_eq!(n, 8, "the eighth evaluation is refused and ends the search");
    }

    #[test]
    fn the_same_inputs_give_the_same_path() {
        let f = |x: &[f64]| (x[0] - 0.5).abs() + (x[1] * 7.0).sin();
        let a = run(&[0.3, 0.4], 60, f);
        let b = run(&[0.3, 0.4], 60, f);
        assert_eq!(a.0, b.0);
        assert_eq!(a.2, b.2);
    }
}
