//! Closed-form references that the engines are checked against (tests and
//! cross-checks): results derived by hand, independent of any time integration.
//!
//! [`LinearTwoDof`] is Eq. 18 made linear — friction and the fractional force off, a
//! constant spring stiffness — whose steady response to F0·cos(ωt) on the main frame
//! solves the complex 2×2 system
//!
//! ```text
//! Z·[X1, X2] = [F0, 0],   Z = [[k1 − ω²(m1 + m2) + iωc1, −ω²m2],
//!                              [−ω²m2,                   k2 − ω²m2 + iωc2]]
//! ```
//!
//! with x1 the main frame's displacement and x2 the floating frame's relative to it
//! (the coordinates of Eq. 18), x = Re(X e^{iωt}).

use nalgebra::Complex;

/// The linear two-degree-of-freedom machine in the coordinates of Eq. 18.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTwoDof {
    /// Main frame mass m1, kg.
    pub m1_kg: f64,
    /// Floating frame mass m2, kg.
    pub m2_kg: f64,
    /// Support stiffness k1 (main frame to ground), N/m.
    pub k1_n_per_m: f64,
    /// Support damping c1, N·s/m.
    pub c1_n_s_per_m: f64,
    /// Stiffness between the frames k2 (springs and panel element together), N/m.
    pub k2_n_per_m: f64,
    /// Damping between the frames c2, N·s/m.
    pub c2_n_s_per_m: f64,
}

/// A steady harmonic x = A cos(ωt − φ): amplitude and phase lag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Amplitude A (zero-to-peak), in the unit of the displacement (m).
    pub amplitude: f64,
    /// Phase lag φ behind the excitation, degrees.
    pub lag_deg: f64,
}

impl Harmonic {
    /// The amplitude and lag of the phasor `x` (x(t) = Re(x e^{iωt})).
    pub fn of_phasor(x: Complex<f64>) -> Self {
        Self {
            amplitude: x.norm(),
            lag_deg: -x.arg().to_degrees(),
        }
    }

    /// The phasor A e^{−iφ}.
    pub fn phasor(&self) -> Complex<f64> {
        Complex::from_polar(self.amplitude, -self.lag_deg.to_radians())
    }
}

impl LinearTwoDof {
    /// The steady phasors [X1, X2] (m) under F0·cos(ωt) (N, rad/s) on the main frame.
    pub fn phasors(&self, f0_n: f64, omega_rad_s: f64) -> [Complex<f64>; 2] {
        let w = omega_rad_s;
        let z11 = Complex::new(
            self.k1_n_per_m - w * w * (self.m1_kg + self.m2_kg),
            w * self.c1_n_s_per_m,
        );
        let z12 = Complex::new(-w * w * self.m2_kg, 0.0);
        let z22 = Complex::new(self.k2_n_per_m - w * w * self.m2_kg, w * self.c2_n_s_per_m);
        let det = z11 * z22 - z12 * z12;
        // Cramer's rule on Z·X = [F0, 0].
        [z22 * f0_n / det, -z12 * f0_n / det]
    }

    /// The steady amplitudes and phase lags of x1 and x2.
    pub fn response(&self, f0_n: f64, omega_rad_s: f64) -> [Harmonic; 2] {
        self.phasors(f0_n, omega_rad_s).map(Harmonic::of_phasor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phasors_solve_the_equations_of_motion() {
        let m = LinearTwoDof {
            m1_kg: 4130.0,
            m2_kg: 1309.0,
            k1_n_per_m: 3.6e6,
            c1_n_s_per_m: 3.6e4,
            k2_n_per_m: 4.3e6,
            c2_n_s_per_m: 5e3,
        };
        let (f0, w) = (1.6e4, 70.0);
        let [x1, x2] = m.phasors(f0, w);
        let i = Complex::new(0.0, 1.0);
        // (m1 + m2) x1'' + m2 x2'' + c1 x1' + k1 x1 = F0;  m2 x1'' + m2 x2'' + c2 x2' + k2 x2 = 0.
        let r1 = -w * w * ((m.m1_kg + m.m2_kg) * x1 + m.m2_kg * x2)
            + i * w * m.c1_n_s_per_m * x1
            + m.k1_n_per_m * x1
            - f0;
        let r2 = -w * w * m.m2_kg * (x1 + x2) + i * w * m.c2_n_s_per_m * x2 + m.k2_n_per_m * x2;
        assert!(r1.norm() < 1e-9 * f0 && r2.norm() < 1e-9 * f0, "{r1} {r2}");
        let h = Harmonic::of_phasor(x2);
        assert!((h.phasor() - x2).norm() < 1e-15);
    }
}
