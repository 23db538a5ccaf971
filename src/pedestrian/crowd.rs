//! Pedestrian streams (crowds): traffic classes of the guidelines (thesis Tables 3–5) and
//! Poisson arrivals.

use rand::Rng;
use rand_distr::{Distribution, Exp};

/// Crowd density of a named traffic class, persons/m² (Tables 3–5). HiVoSS TC1, Sétra IV and
/// UK NA A give no density (groups only) and are not streams.
pub fn class_density(name: &str) -> Option<f64> {
    Some(match name {
        "hivoss-tc2" => 0.2,
        "hivoss-tc3" => 0.5,
        "hivoss-tc4" => 1.0,
        "hivoss-tc5" => 1.5,
        "setra-i" => 1.0,
        "setra-ii" => 0.8,
        "setra-iii" => 0.5,
        "uk-na-b" => 0.4,
        "uk-na-c" => 0.8,
        "uk-na-d" => 1.5,
        _ => return None,
    })
}

/// Names accepted by [`class_density`].
pub const CLASSES: [&str; 10] = [
    "hivoss-tc2",
    "hivoss-tc3",
    "hivoss-tc4",
    "hivoss-tc5",
    "setra-i",
    "setra-ii",
    "setra-iii",
    "uk-na-b",
    "uk-na-c",
    "uk-na-d",
];

/// Arrival rate of a stream that keeps `density_per_m2` on a deck of `width_m` walked at
/// `speed_mps`: λ = ρ b v, persons/s.
pub fn rate_from_density(density_per_m2: f64, width_m: f64, speed_mps: f64) -> f64 {
    density_per_m2 * width_m * speed_mps
}

/// Arrival times of a Poisson process of `rate_per_s` on [start, start + duration), s.
pub fn poisson_arrivals<R: Rng>(
    rng: &mut R,
    rate_per_s: f64,
    start_s: f64,
    duration_s: f64,
) -> Result<Vec<f64>, String> {
    if !(rate_per_s.is_finite() && rate_per_s > 0.0) {
        return Err(format!(
            "arrival rate must be positive, got {rate_per_s} persons/s"
        ));
    }
    if rate_per_s * duration_s > 1e6 {
        return Err(format!(
            "{:.0} arrivals expected: too many for one run",
            rate_per_s * duration_s
        ));
    }
    let exp = Exp::new(rate_per_s).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    let mut t = start_s;
    loop {
        t += exp.sample(rng);
        if t >= start_s + duration_s {
            return Ok(out);
        }
        out.push(t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The arrival count of a Poisson process matches λT within 3 standard errors.
    #[test]
    fn arrival_count_matches_rate() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (rate, t, n) = (1.6, 60.0, 2000);
        let counts: Vec<f64> = (0..n)
            .map(|_| poisson_arrivals(&mut rng, rate, 0.0, t).unwrap().len() as f64)
            .collect();
        let mean = counts.iter().sum::<f64>() / n as f64;
        let se = (rate * t / n as f64).sqrt();
        assert!(
            (mean - rate * t).abs() < 3.0 * se,
            "mean {mean} vs {}",
            rate * t
        );
        assert!(CLASSES.iter().all(|c| class_density(c).is_some()));
        assert_eq!(class_density("setra-iv"), None);
    }
}
