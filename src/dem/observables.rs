//! Observables of a vibrated bed in steady vibration, from its trace: the centre of
//! mass's mean height above the deck, the kinetic energy per particle, the COM's
//! oscillation at ω/2 and ω (least-squares harmonics), the phase lag of its ω
//! component behind the deck, and its half peak-to-peak height per period (the throw).
//!
//! The definitions are those of the LIGGGHTS comparison in docs/dem.md, so a run's
//! figures can be put next to that table: lab-frame COM height `y_c(t)` fitted as
//! `c₀ + Σ_h (a_h sin hωt + b_h cos hωt)` for h = ½, 1, 2; amplitude `√(a² + b²)`;
//! lag φ from `y_c ∼ sin(ωt − φ)`, wrapped to [0°, 360°); throw = mean over the whole
//! periods (t measured from the start of vibration) of half the COM's range.

/// The harmonics fitted, in multiples of ω.
const HARMONICS: [f64; 3] = [0.5, 1.0, 2.0];
/// Fewest samples a period needs to count in the throw.
const MIN_SAMPLES_PER_PERIOD: usize = 10;

/// Steady-vibration observables of a bed (SI units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BedObservables {
    /// Samples used.
    pub samples: usize,
    /// Start of the window, s.
    pub from_s: f64,
    /// Mass-weighted centre height above the deck's top face, mean, m.
    pub com_height_above_deck_m: f64,
    /// Kinetic energy per particle (translation + rotation, lab frame), mean, J.
    pub ke_per_particle_j: f64,
    /// Amplitude of the COM height's ω/2 component (period doubling), m.
    pub com_half_omega_amp_m: f64,
    /// Amplitude of the COM height's ω component, m.
    pub com_omega_amp_m: f64,
    /// Phase lag of the ω component behind the deck's `A sin ωt`, degrees.
    pub com_phase_lag_deg: f64,
    /// Half the COM's peak-to-peak height per period, mean over the periods, m.
    pub com_half_peak_to_peak_m: f64,
}

/// The observables of samples `(t_s, com_y_m, com_above_deck_m, ke_per_particle_j)`
/// at `t_s >= from_s`, for a deck vibrating at `omega_rad_s`; `None` with fewer than
/// 8 samples in the window (the fit has 7 unknowns).
pub fn bed_observables(
    t_s: &[f64],
    com_y_m: &[f64],
    com_above_deck_m: &[f64],
    ke_per_particle_j: &[f64],
    omega_rad_s: f64,
    from_s: f64,
) -> Option<BedObservables> {
    let rows: Vec<usize> = (0..t_s.len()).filter(|&i| t_s[i] >= from_s).collect();
    if rows.len() < 8 {
        return None;
    }
    let n = rows.len() as f64;
    let mean = |x: &[f64]| rows.iter().map(|&i| x[i]).sum::<f64>() / n;
    // Normal equations of the harmonic fit.
    const K: usize = 1 + 2 * HARMONICS.len();
    let basis = |t: f64| {
        let mut b = [0.0; K];
        b[0] = 1.0;
        for (j, h) in HARMONICS.iter().enumerate() {
            b[1 + 2 * j] = (h * omega_rad_s * t).sin();
            b[2 + 2 * j] = (h * omega_rad_s * t).cos();
        }
        b
    };
    let mut a = [[0.0; K]; K];
    let mut rhs = [0.0; K];
    for &i in &rows {
        let b = basis(t_s[i]);
        for r in 0..K {
            rhs[r] += b[r] * com_y_m[i];
            for c in 0..K {
                a[r][c] += b[r] * b[c];
            }
        }
    }
    let co = solve(a, rhs)?;
    let amp = |j: usize| co[1 + 2 * j].hypot(co[2 + 2 * j]);
    let (s1, c1) = (co[3], co[4]);
    let lag = (-c1.atan2(s1)).rem_euclid(std::f64::consts::TAU);
    let period = std::f64::consts::TAU / omega_rad_s;
    let mut throws = Vec::new();
    let mut k = 0;
    while k < rows.len() {
        let p = (t_s[rows[k]] / period).floor();
        let (mut lo, mut hi, mut m) = (f64::INFINITY, f64::NEG_INFINITY, 0);
        while k < rows.len() && (t_s[rows[k]] / period).floor() == p {
            let y = com_y_m[rows[k]];
            lo = lo.min(y);
            hi = hi.max(y);
            m += 1;
            k += 1;
        }
        if m >= MIN_SAMPLES_PER_PERIOD {
            throws.push(0.5 * (hi - lo));
        }
    }
    let throw = if throws.is_empty() {
        f64::NAN
    } else {
        throws.iter().sum::<f64>() / throws.len() as f64
    };
    Some(BedObservables {
        samples: rows.len(),
        from_s,
        com_height_above_deck_m: mean(com_above_deck_m),
        ke_per_particle_j: mean(ke_per_particle_j),
        com_half_omega_amp_m: amp(0),
        com_omega_amp_m: amp(1),
        com_phase_lag_deg: lag.to_degrees(),
        com_half_peak_to_peak_m: throw,
    })
}

/// Solve `a x = b` by Gaussian elimination with partial pivoting; `None` if singular.
fn solve<const K: usize>(mut a: [[f64; K]; K], mut b: [f64; K]) -> Option<[f64; K]> {
    for col in 0..K {
        let p = (col..K).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[p][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, p);
        b.swap(col, p);
        for r in col + 1..K {
            let f = a[r][col] / a[col][col];
            for c in col..K {
                a[r][c] -= f * a[col][c];
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; K];
    for r in (0..K).rev() {
        let s: f64 = (r + 1..K).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic COM height with known harmonics gives them back: amplitudes, the
    /// lag of the ω term, the mean height and the per-period throw.
    #[test]
    fn harmonics_lag_and_throw_of_a_synthetic_signal() {
        let w = 70.0;
        let lag = 35f64.to_radians();
        let (mut t, mut y, mut h, mut ke) = (vec![], vec![], vec![], vec![]);
        for i in 0..3000 {
            let ti = i as f64 * 1e-3;
            let yi = 0.06 + 0.014 * (0.5 * w * ti + 0.3).sin() + 0.003 * (w * ti - lag).sin();
            t.push(ti);
            y.push(yi);
            h.push(yi - 0.00958 * (w * ti).sin());
            ke.push(1e-3);
        }
        let o = bed_observables(&t, &y, &h, &ke, w, 1.0).unwrap();
        assert!((o.com_half_omega_amp_m - 0.014).abs() < 1e-9, "{o:?}");
        assert!((o.com_omega_amp_m - 0.003).abs() < 1e-9, "{o:?}");
        assert!((o.com_phase_lag_deg - 35.0).abs() < 1e-6, "{o:?}");
        let direct = h[1000..].iter().sum::<f64>() / 2000.0;
        assert!((o.com_height_above_deck_m - direct).abs() < 1e-12, "{o:?}");
        assert!((o.ke_per_particle_j - 1e-3).abs() < 1e-15, "{o:?}");
        // The ω term alone, 90 samples in each of 22 whole periods: half its range in
        // every period is its amplitude (to the sampling, cos(π/90)).
        let period = std::f64::consts::TAU / w;
        let tp: Vec<f64> = (0..33 * 90)
            .map(|i| (i as f64 + 0.5) * period / 90.0)
            .collect();
        let pure: Vec<f64> = tp
            .iter()
            .map(|&ti| 0.06 + 0.003 * (w * ti - lag).sin())
            .collect();
        let kp = vec![0.0; tp.len()];
        let p = bed_observables(&tp, &pure, &pure, &kp, w, 11.0 * period).unwrap();
        assert!((p.com_half_peak_to_peak_m - 0.003).abs() < 5e-6, "{p:?}");
        assert!(p.com_half_omega_amp_m < 1e-12, "{p:?}");
        assert_eq!(o.samples, 2000);
        assert!(bed_observables(&t[..5], &y[..5], &h[..5], &ke[..5], w, 0.0).is_none());
    }
}
