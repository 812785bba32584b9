//! Closed-form estimates of the loaded panel's end stiffness, to check the rig's K
//! against something independent of rapier.
//!
//! **Axial inertia of the panel** (two ports, ISO 10846): with the panel stretched
//! uniformly, its centre of mass moves half the drive, so the two clamp forces differ
//! by the panel's inertia `m ω² x / 2`: transfer − driving-point stiffness
//! `= m_panel ω² / 2` ([`axial_inertia_split_n_per_m`]), whatever the mass distribution
//! along a uniformly stretched span.
//!
//! **Sag and bed inertia** ([`sag_inertia_stiffness_n_per_m`]): the loaded panel is a
//! taut cable of span L and tension T carrying a bed of mass m (weight W) spread over
//! it. With the parabolic sag shape φ(x) = 4x(L − x)/L² and its mid-span sag δ as the
//! coordinate (Rayleigh–Ritz): excess length 8δ²/(3L), generalised load 2W/3,
//! generalised mass 8m/15, so statically δ = WL/(8T). Linearised about (T, δ) at
//! frequency ω, the span change is the elastic stretch dT/k less the length the sag
//! change takes up, (16δ/(3L)) dδ, with dδ from the bed's equation of motion:
//!
//! `1/K = 1/k + (16δ/(3L))² / (16T/(3L) − (8/15) m ω²)`.
//!
//! At ω = 0 this is Irvine's sag softening `1/K = 1/k + W²L/(12T³)`. Below the bed's
//! bounce resonance ω_b² = 10T/(mL) the sag softens K; **above it the bed's inertia
//! resists the sag change and K rises above k**. The paper's 70 rad/s is above ω_b for
//! more than ~170 of its particles on our 4 %-pretensioned panel, so K rises with the
//! load there (docs/panel.md). The estimate treats the bed as a mass that follows the
//! panel vertically (it does not when thrown above 1 g) and ignores friction.
//!
//! ## References
//! - H. M. Irvine, *Cable Structures*, MIT Press 1981, §2.4 (sag and the elastic
//!   stiffness of a flat cable).
//! - ISO 10846-1:2008 (driving-point and transfer dynamic stiffness).

/// Transfer minus driving-point dynamic stiffness due to the axial inertia of a
/// uniformly stretched panel of mass `mass_kg` at `omega_rad_s`: `m ω² / 2`, N/m.
pub fn axial_inertia_split_n_per_m(mass_kg: f64, omega_rad_s: f64) -> f64 {
    0.5 * mass_kg * omega_rad_s * omega_rad_s
}

/// Mid-span sag of a flat cable of `span_m` under tension `tension_n` carrying a
/// uniformly spread weight `weight_n`: δ = W L / (8 T), m.
pub fn parabolic_sag_m(weight_n: f64, span_m: f64, tension_n: f64) -> f64 {
    weight_n * span_m / (8.0 * tension_n)
}

/// End stiffness of the loaded panel (see the module doc): elastic stiffness
/// `elastic_n_per_m` (the bare panel's K), span `span_m`, mean tension `tension_n`, bed
/// mass `bed_mass_kg` with weight `bed_mass_kg · gravity_m_s2`, at `omega_rad_s`, N/m.
pub fn sag_inertia_stiffness_n_per_m(
    elastic_n_per_m: f64,
    span_m: f64,
    tension_n: f64,
    bed_mass_kg: f64,
    gravity_m_s2: f64,
    omega_rad_s: f64,
) -> f64 {
    let sag = parabolic_sag_m(bed_mass_kg * gravity_m_s2, span_m, tension_n);
    let coupling = 16.0 * sag / (3.0 * span_m);
    let dynamic =
        16.0 * tension_n / (3.0 * span_m) - 8.0 / 15.0 * bed_mass_kg * omega_rad_s * omega_rad_s;
    1.0 / (1.0 / elastic_n_per_m + coupling * coupling / dynamic)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_limit_is_irvines_sag_softening() {
        let (k, l, t, m, g): (f64, f64, f64, f64, f64) = (30e3, 0.34, 300.0, 4.0, 9.81);
        let w: f64 = m * g;
        let irvine = 1.0 / (1.0 / k + w * w * l / (12.0 * t.powi(3)));
        let got = sag_inertia_stiffness_n_per_m(k, l, t, m, g, 0.0);
        assert!((got - irvine).abs() < 1e-9 * irvine, "{got} vs {irvine}");
    }

    #[test]
    fn softens_below_and_stiffens_above_the_bounce_resonance() {
        let (k, l, t, m, g): (f64, f64, f64, f64, f64) = (30e3, 0.34, 300.0, 4.0, 9.81);
        let bounce = (10.0 * t / (m * l)).sqrt();
        assert!(sag_inertia_stiffness_n_per_m(k, l, t, m, g, 0.5 * bounce) < k);
        assert!(sag_inertia_stiffness_n_per_m(k, l, t, m, g, 2.0 * bounce) > k);
        // Without a bed there is no sag and K is the elastic stiffness.
        let bare = sag_inertia_stiffness_n_per_m(k, l, t, 0.0, g, 70.0);
        assert!((bare - k).abs() < 1e-12 * k);
    }
}
