//! Population diversity of the exclusion-zone operator: the uniformity γ (eq 6) and div (eq 7).
//!
//! γ needs the smallest and largest fitness variance seen so far in the run, so a run keeps a
//! [`DiversityTracker`] and shows it each generation's fitness once.

use std::f64::consts::FRAC_PI_2;

/// σ(t) of eq 6: the population variance (divided by N) of one generation's fitness values.
/// 0 for an empty population.
pub fn fitness_variance(fitness: &[f64]) -> f64 {
    if fitness.is_empty() {
        return 0.0;
    }
    let n = fitness.len() as f64;
    let mean = fitness.iter().sum::<f64>() / n;
    fitness.iter().map(|f| (f - mean) * (f - mean)).sum::<f64>() / n
}

/// γ(t) of eq 6: (σ(t) − min σ)/max σ · cos(π/2 · (1 − (f_avg − f_min)/(f_max − f_min))),
/// with min σ, max σ over generations 1..t (t included).
/// SPEC §6 decision: γ = 0 when max σ = 0 or f_max = f_min (eq 6 would divide by zero; a
/// population whose fitness never varied, or does not vary now, shows no spread).
pub fn distribution_uniformity(
    sigma: f64,
    min_sigma: f64,
    max_sigma: f64,
    f_avg: f64,
    f_min: f64,
    f_max: f64,
) -> f64 {
    if max_sigma == 0.0 || f_max == f_min {
        return 0.0;
    }
    let position = (f_avg - f_min) / (f_max - f_min);
    (sigma - min_sigma) / max_sigma * (FRAC_PI_2 * (1.0 - position)).cos()
}

/// div(t) of eq 7: γ(t)·(1 − simI(t)). Near 1 means a diverse population.
pub fn diversity(gamma: f64, sim_i: f64) -> f64 {
    gamma * (1.0 - sim_i)
}

/// What one generation's diversity computation found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diversity {
    /// σ(t).
    pub sigma: f64,
    /// γ(t), eq 6.
    pub gamma: f64,
    /// div(t), eq 7.
    pub div: f64,
}

/// The min/max fitness variance over the generations of one run so far (eq 6's min σ, max σ).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DiversityTracker {
    range: Option<(f64, f64)>,
}

impl DiversityTracker {
    /// A tracker for a run that has seen no generation yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records generation t's fitness and returns its σ, γ and div (simI is that generation's
    /// eq 5 value). Call once per generation, in order.
    pub fn observe(&mut self, fitness: &[f64], sim_i: f64) -> Diversity {
        let sigma = fitness_variance(fitness);
        let (lo, hi) = match self.range {
            None => (sigma, sigma),
            Some((lo, hi)) => (lo.min(sigma), hi.max(sigma)),
        };
        self.range = Some((lo, hi));
        let (f_min, f_max, f_avg) = min_max_mean(fitness);
        let gamma = distribution_uniformity(sigma, lo, hi, f_avg, f_min, f_max);
        Diversity {
            sigma,
            gamma,
            div: diversity(gamma, sim_i),
        }
    }

    /// (min σ, max σ) so far; `None` before the first generation.
    pub fn sigma_range(&self) -> Option<(f64, f64)> {
        self.range
    }
}

fn min_max_mean(fitness: &[f64]) -> (f64, f64, f64) {
    if fitness.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let min = fitness.iter().copied().fold(f64::INFINITY, f64::min);
    let max = fitness.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (min, max, fitness.iter().sum::<f64>() / fitness.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn variance_by_hand() {
        // mean 2, squared deviations 1, 0, 1 → 2/3.
        assert!(close(fitness_variance(&[1.0, 2.0, 3.0]), 2.0 / 3.0));
        assert_eq!(fitness_variance(&[5.0; 4]), 0.0);
        assert_eq!(fitness_variance(&[]), 0.0);
    }

    #[test]
    fn gamma_by_hand() {
        // σ = 4, min 2, max 8 → 0.25; avg at the midpoint → cos(π/4) = √½.
        let g = distribution_uniformity(4.0, 2.0, 8.0, 5.0, 0.0, 10.0);
        assert!(close(g, 0.25 * std::f64::consts::FRAC_1_SQRT_2));
        // avg at f_max → cos(0) = 1; avg at f_min → cos(π/2) = 0.
        assert!(close(
            distribution_uniformity(4.0, 2.0, 8.0, 10.0, 0.0, 10.0),
            0.25
        ));
        assert!(distribution_uniformity(4.0, 2.0, 8.0, 0.0, 0.0, 10.0).abs() < 1e-15);
    }

    #[test]
    fn gamma_is_zero_in_the_degenerate_cases() {
        assert_eq!(distribution_uniformity(0.0, 0.0, 0.0, 1.0, 0.0, 2.0), 0.0);
        assert_eq!(distribution_uniformity(1.0, 0.0, 2.0, 3.0, 3.0, 3.0), 0.0);
    }

    #[test]
    fn div_by_hand() {
        assert!(close(diversity(0.5, 0.6), 0.2));
        assert_eq!(diversity(0.0, 0.3), 0.0);
    }

    #[test]
    fn tracker_uses_the_running_min_and_max() {
        let mut t = DiversityTracker::new();
        // Generation 1: σ = 0 → max σ = 0 → γ = 0.
        let d1 = t.observe(&[3.0, 3.0], 0.5);
        assert_eq!((d1.sigma, d1.gamma, d1.div), (0.0, 0.0, 0.0));
        // Generation 2: fitness 0, 4 → σ = 4, min 0, max 4 → (4−0)/4 · cos(π/4).
        let d2 = t.observe(&[0.0, 4.0], 0.5);
        let g = std::f64::consts::FRAC_1_SQRT_2;
        assert!(close(d2.gamma, g));
        assert!(close(d2.div, g * 0.5));
        // Generation 3: σ = 1 → (1 − 0)/4 · cos(π/4).
        let d3 = t.observe(&[1.0, 3.0], 0.2);
        assert!(close(d3.gamma, 0.25 * g));
        assert_eq!(t.sigma_range(), Some((0.0, 4.0)));
    }
}
