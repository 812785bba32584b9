//! The spread of the first front and the function-tolerance stopping test of MATLAB's
//! `gamultiobj`, which the paper used (§4.3, function tolerance 1e-4).
//!
//! Spread of generation g (MATLAB's documented definition):
//!
//! `spread = (μ + σ) / (μ + Q·d̄)`
//!
//! where Q is the number of first-front members with a finite crowding distance, d̄
//! and σ the mean and standard deviation of those distances, and
//! `μ = Σ_k ‖x_k^g − x_k^{g−1}‖` the movement, in objective space, of the member that
//! minimises objective k. A front that stops moving (μ → 0) and is evenly spread
//! (σ → 0) has spread → 0. When the denominator is zero (no finite distances and no
//! movement) the spread is 0.
//!
//! Stop (MATLAB documents "the geometric average of the relative change in the spread
//! over MaxStallGenerations generations is less than FunctionTolerance, and the final
//! spread is less than the mean spread over the past MaxStallGenerations
//! generations"; its exact weighting is not published, so this is our reading): once
//! `stall_generations` changes are recorded, the changes
//! `Δ_g = |s_g − s_{g−1}| / (1 + s_{g−1})` of the last `stall_generations`
//! generations are averaged with geometric weights `2^−k` (k = 0 for the newest, as
//! MATLAB's `ga` weights its stall test), and the run stops when that average is below
//! the function tolerance and the current spread is not above the window's mean
//! spread. With these weights generations older than about 14 carry less than 1e-4
//! of the weight, so a window longer than that mostly sets the minimum run length.
//!
//! ## References
//! - MathWorks, "gamultiobj Algorithm", Global Optimization Toolbox documentation
//!   (spread, stopping conditions).

/// Spread `(μ + σ)/(μ + Q·d̄)` from the finite crowding distances of the first front
/// and the movement `mu` of its extreme members.
pub fn spread(crowding: &[f64], mu: f64) -> f64 {
    let finite: Vec<f64> = crowding.iter().copied().filter(|d| d.is_finite()).collect();
    let q = finite.len() as f64;
    let (mean, sd) = if finite.is_empty() {
        (0.0, 0.0)
    } else {
        let mean = finite.iter().sum::<f64>() / q;
        let var = finite.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / q;
        (mean, var.sqrt())
    };
    let denominator = mu + q * mean;
    if denominator > 0.0 {
        (mu + sd) / denominator
    } else {
        0.0
    }
}

/// Movement `μ = Σ_k ‖x_k − x'_k‖` between the extreme members (per objective) of the
/// current and the previous first front, in objective space.
pub fn extremes_movement(current: &[Vec<f64>], previous: &[Vec<f64>]) -> f64 {
    current
        .iter()
        .zip(previous)
        .map(|(a, b)| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum()
}

/// For each objective k, the objective vector of the member of `front` with the
/// smallest `f_k` (first such member on ties).
pub fn extremes(objectives: &[Vec<f64>], front: &[usize]) -> Vec<Vec<f64>> {
    let Some(&first) = front.first() else {
        return Vec::new();
    };
    (0..objectives[first].len())
        .map(|k| {
            let best = front
                .iter()
                .copied()
                .min_by(|&a, &b| {
                    objectives[a][k]
                        .total_cmp(&objectives[b][k])
                        .then(a.cmp(&b))
                })
                .unwrap_or(first);
            objectives[best].clone()
        })
        .collect()
}

/// History of spreads and the function-tolerance stopping test.
#[derive(Debug, Clone)]
pub struct StallTest {
    tolerance: f64,
    window: usize,
    spreads: Vec<f64>,
}

impl StallTest {
    /// A test with function tolerance `tolerance` over `window` generations.
    pub fn new(tolerance: f64, window: usize) -> Self {
        Self {
            tolerance,
            window: window.max(1),
            spreads: Vec::new(),
        }
    }

    /// A test that has already recorded `spreads` (a resumed run).
    pub fn with_spreads(tolerance: f64, window: usize, spreads: Vec<f64>) -> Self {
        Self {
            spreads,
            ..Self::new(tolerance, window)
        }
    }

    /// The spreads recorded so far, oldest first.
    pub fn spreads(&self) -> &[f64] {
        &self.spreads
    }

    /// Record the spread of the newest generation.
    pub fn push(&mut self, spread: f64) {
        self.spreads.push(spread);
    }

    /// Geometrically weighted mean relative change of the spread over the last
    /// `window` generations, or `None` while fewer than `window + 1` spreads are
    /// recorded.
    pub fn mean_change(&self) -> Option<f64> {
        let n = self.spreads.len();
        if n < self.window + 1 {
            return None;
        }
        let recent = &self.spreads[n - self.window - 1..];
        let (mut total, mut weights) = (0.0, 0.0);
        for (age, w) in recent.windows(2).rev().enumerate() {
            let weight = 0.5f64.powi(age as i32);
            total += weight * (w[1] - w[0]).abs() / (1.0 + w[0].abs());
            weights += weight;
        }
        Some(total / weights)
    }

    /// Whether the run should stop on function tolerance.
    pub fn stalled(&self) -> bool {
        let Some(change) = self.mean_change() else {
            return false;
        };
        let n = self.spreads.len();
        let window = &self.spreads[n - self.window..];
        let mean_spread = window.iter().sum::<f64>() / self.window as f64;
        change < self.tolerance && self.spreads[n - 1] <= mean_spread
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evenly_spread_still_front_has_zero_spread() {
        assert_eq!(
            spread(&[f64::INFINITY, 0.5, 0.5, 0.5, f64::INFINITY], 0.0),
            0.0
        );
    }

    #[test]
    fn constant_spread_stalls_after_the_window_only() {
        let mut t = StallTest::new(1e-4, 3);
        for k in 0..4 {
            assert!(!t.stalled(), "stalled after {k} spreads");
            t.push(0.3);
        }
        assert!(t.stalled());
    }

    #[test]
    fn weights_halve_with_age() {
        // One change of 0.3 at the oldest position of a 3-window: weight 1/4 of 7/4.
        let mut t = StallTest::new(1e-4, 3);
        for s in [0.0, 0.3, 0.3, 0.3] {
            t.push(s);
        }
        let expected = 0.25 * 0.3 / 1.75;
        assert!((t.mean_change().unwrap() - expected).abs() < 1e-15);
    }

    #[test]
    fn changing_spread_does_not_stall() {
        let mut t = StallTest::new(1e-4, 3);
        for k in 0..10 {
            t.push(0.3 + 0.01 * f64::from(k % 2));
        }
        assert!(!t.stalled());
    }
}
