//! The fractional derivative D^α x of Eq. 22, evaluated step by step.
//!
//! Both methods discretise the Grünwald–Letnikov form on a uniform step h,
//!
//! ```text
//! D^α x(t_n) ≈ h^(−α) · Σ_{j=0..n} w_j · x_{n−j},   w_0 = 1,  w_j = w_{j−1}·(1 − (α+1)/j),
//! ```
//!
//! which equals the Riemann–Liouville derivative of Eq. 23 (lower limit 0; the paper's
//! lower limit α is a typo) for a history starting at rest.
//!
//! * [`FractionalDerivative::grunwald_letnikov`] keeps the whole history: the
//!   reference, O(n) per step and O(N²) over a run.
//! * [`FractionalDerivative::sum_of_exponentials`] keeps the last [`SOE_WINDOW`] weights
//!   exactly and replaces the tail by a sum of exponentials. The tail is exact in the
//!   integral form
//!   `w_j = −sin(πα)/π · ∫₀^∞ e^(−s·j) · e^(sα)(1 − e^(−s))^α ds`
//!   (from w_j = Γ(j−α)/(Γ(−α)Γ(j+1)) and the Beta integral), which the trapezoid rule
//!   in log s turns into `Σ_k c_k e^(−s_k j)`. Each exponential's history sum is updated
//!   recursively, so a step costs O(window + nodes) and memory is constant. A short
//!   memory window alone would be inaccurate: for α = 0.16 the weights decay like
//!   j^(−1.16) and the tail carries about half of the total weight.
//!
//! ## References
//! - I. Podlubny, *Fractional Differential Equations*, Academic Press, 1999, §7.2.
//! - Gong et al., shear spring model, ref. [8] of the paper (α = 0.16, b = 9.9).

use std::f64::consts::PI;

/// Number of most recent weights the sum-of-exponentials method keeps exactly.
pub const SOE_WINDOW: usize = 16;
/// Trapezoid step in ln s for the tail quadrature: the tail weights come out within
/// 1e-4 of the exact ones (test below), which over a 6 s baseline run keeps the
/// viscous force within about 1e-7 of its peak of the full-memory reference
/// (`tests/suite/lumped_fractional.rs` requires 1e-3); 0.5 gives 1e-6 at 40 % more nodes.
const SOE_LOG_STEP: f64 = 0.7;
/// Smallest decay rate s of the tail quadrature (per step). Memory older than about
/// 1/s_min steps is neglected; the neglected weight over N steps is about
/// N·s_min^(1+α)·sin(πα)/(π(1+α)), i.e. below 1e-5 for a million steps.
const SOE_S_MIN: f64 = 1e-9;
/// The integrand decays like e^(−s·j) with j > window: beyond s = this/window it is
/// below e^(−this).
const SOE_S_MAX_TIMES_WINDOW: f64 = 45.0;

#[derive(Debug, Clone)]
enum Memory {
    Full {
        /// Every committed sample x_0 … x_{n−1}.
        history: Vec<f64>,
        /// w_0 … w_{n}, grown on demand.
        weights: Vec<f64>,
    },
    Soe {
        /// w_window … w_1 (reversed, to pair with samples oldest first).
        weights_rev: Vec<f64>,
        /// Ring of the last `window` committed samples; `head` is the oldest.
        recent: Vec<f64>,
        head: usize,
        filled: usize,
        /// Decay factors e^(−s_k) per step.
        decay: Vec<f64>,
        /// e^(−s_k·(window + 1)).
        decay_window: Vec<f64>,
        /// Quadrature weights c_k.
        coef: Vec<f64>,
        /// S_k = Σ_{j>window} e^(−s_k j) x_{n−j}.
        sums: Vec<f64>,
    },
}

/// Step-by-step fractional derivative of order α with time step h.
#[derive(Debug, Clone)]
pub struct FractionalDerivative {
    alpha: f64,
    h_pow: f64,
    memory: Memory,
    /// h^(−α) Σ_{j≥1} w_j x_{n−j} for the next step n.
    history_term: f64,
}

fn gl_weights(alpha: f64, n: usize) -> Vec<f64> {
    let mut w = Vec::with_capacity(n + 1);
    w.push(1.0);
    for j in 1..=n {
        let prev = w[j - 1];
        w.push(prev * (1.0 - (alpha + 1.0) / j as f64));
    }
    w
}

/// Dot product with four partial sums (lets the compiler vectorise it).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let mut ca = a.chunks_exact(4);
    let mut cb = b.chunks_exact(4);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let rest: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest
}

impl FractionalDerivative {
    /// Full-memory Grünwald–Letnikov, the reference method.
    pub fn grunwald_letnikov(alpha: f64, h_s: f64) -> Self {
        Self {
            alpha,
            h_pow: h_s.powf(-alpha),
            memory: Memory::Full {
                history: Vec::new(),
                weights: gl_weights(alpha, 1024),
            },
            history_term: 0.0,
        }
    }

    /// Exact window plus sum-of-exponentials tail, the fast default.
    pub fn sum_of_exponentials(alpha: f64, h_s: f64) -> Self {
        let window = SOE_WINDOW;
        let scale = -(PI * alpha).sin() / PI;
        let v_max = (SOE_S_MAX_TIMES_WINDOW / window as f64).ln();
        let v_min = SOE_S_MIN.ln();
        let n_nodes = ((v_max - v_min) / SOE_LOG_STEP).ceil() as usize + 1;
        let (mut decay, mut decay_window, mut coef) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n_nodes {
            let s = (v_min + k as f64 * SOE_LOG_STEP).exp();
            // ds = s dv; integrand e^(sα)(1 − e^(−s))^α, evaluated stably for small s.
            let g = (s * alpha).exp() * (-(-s).exp_m1()).powf(alpha);
            coef.push(scale * SOE_LOG_STEP * s * g);
            decay.push((-s).exp());
            decay_window.push((-s * (window + 1) as f64).exp());
        }
        Self {
            alpha,
            h_pow: h_s.powf(-alpha),
            memory: Memory::Soe {
                weights_rev: gl_weights(alpha, window)[1..]
                    .iter()
                    .rev()
                    .copied()
                    .collect(),
                recent: vec![0.0; window],
                head: 0,
                filled: 0,
                sums: vec![0.0; coef.len()],
                decay,
                decay_window,
                coef,
            },
            history_term: 0.0,
        }
    }

    /// The derivative order α.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// D^α x at the current step if its sample is `x`.
    pub fn value(&self, x: f64) -> f64 {
        self.h_pow * x + self.history_term
    }

    /// ∂(D^α x)/∂x at the current step: h^(−α).
    pub fn tangent(&self) -> f64 {
        self.h_pow
    }

    /// Accept `x` as the current step's sample and move to the next step.
    pub fn commit(&mut self, x: f64) {
        self.history_term = match &mut self.memory {
            Memory::Full { history, weights } => {
                history.push(x);
                let n = history.len();
                if weights.len() <= n {
                    *weights = gl_weights(self.alpha, 2 * n + 1);
                }
                // Next step n: Σ_{j=1..n} w_j x_{n−j}.
                let s: f64 = history
                    .iter()
                    .rev()
                    .zip(&weights[1..=n])
                    .map(|(x, w)| w * x)
                    .sum();
                self.h_pow * s
            }
            Memory::Soe {
                weights_rev,
                recent,
                head,
                filled,
                decay,
                decay_window,
                coef,
                sums,
            } => {
                // The ring holds x_{n−W} … x_{n−1} (zeros before the start); x_{n−W}
                // leaves the window into the exponential sums, x_n takes its slot.
                let leaving = if *filled == SOE_WINDOW {
                    recent[*head]
                } else {
                    0.0
                };
                *filled = (*filled + 1).min(SOE_WINDOW);
                recent[*head] = x;
                *head = (*head + 1) % SOE_WINDOW;
                // S_k ← e^(−s_k)·S_k + e^(−s_k(W+1))·x_{n−W}; independent across k.
                for ((s, d), dw) in sums.iter_mut().zip(decay.iter()).zip(decay_window.iter()) {
                    *s = d * *s + dw * leaving;
                }
                let tail = dot(coef, sums);
                // Oldest first: recent[head..] then recent[..head], against w_W … w_1.
                let (older, newer) = recent.split_at(*head);
                let split = SOE_WINDOW - *head;
                let window = dot(newer, &weights_rev[..split]) + dot(older, &weights_rev[split..]);
                self.h_pow * (window + tail)
            }
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::special::gamma;

    /// The tail quadrature reproduces the exact weights far beyond the window.
    #[test]
    fn soe_tail_weights_match_recurrence() {
        let alpha = 0.16;
        let d = FractionalDerivative::sum_of_exponentials(alpha, 1e-3);
        let Memory::Soe { decay, coef, .. } = &d.memory else {
            unreachable!()
        };
        let exact = gl_weights(alpha, 200_000);
        for &j in &[17usize, 20, 40, 100, 1_000, 10_000, 100_000, 200_000] {
            let approx: f64 = coef
                .iter()
                .zip(decay)
                .map(|(c, e)| c * e.powi(j as i32))
                .sum();
            let rel = (approx - exact[j]).abs() / exact[j].abs();
            assert!(rel < 1e-4, "w_{j}: {approx} vs {} (rel {rel:e})", exact[j]);
        }
    }

    /// D^α t = t^(1−α)/Γ(2−α), first-order convergent in h for both methods.
    #[test]
    fn derivative_of_ramp() {
        let alpha = 0.16;
        let exact = 1.0 / gamma(2.0 - alpha);
        let mut errors = Vec::new();
        for &h in &[2e-3_f64, 1e-3] {
            let n = (1.0 / h).round() as usize;
            let mut gl = FractionalDerivative::grunwald_letnikov(alpha, h);
            let mut soe = FractionalDerivative::sum_of_exponentials(alpha, h);
            for i in 0..n {
                gl.commit(i as f64 * h);
                soe.commit(i as f64 * h);
            }
            let (a, b) = (gl.value(1.0), soe.value(1.0));
            // Tail weights agree to 1e-4 (test above) and sum to less than one in
            // magnitude, with |x| ≤ 1, which bounds the difference by 1e-4·h^(−α);
            // on this smooth ramp the errors largely cancel and we hold 1e-6·h^(−α).
            assert!(
                (a - b).abs() < 1e-6 * h.powf(-alpha),
                "methods agree: {a} {b}"
            );
            errors.push((a - exact).abs());
        }
        assert!(errors[1] < 1e-3 * exact, "error at h = 1e-3: {}", errors[1]);
        let order = (errors[0] / errors[1]).log2();
        assert!((order - 1.0).abs() < 0.1, "first order, got {order}");
    }
}
