//! Axis ticks at "nice" values (1, 2 or 5 × 10ᵏ apart) and their labels.

/// Ticks of an axis over `[lo, hi]`: the step and the tick values inside the range.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Distance between two ticks.
    pub step: f64,
    /// The tick values, ascending, all within `[lo, hi]`.
    pub values: Vec<f64>,
    /// Decimals a label needs to tell two ticks apart.
    decimals: usize,
    /// Labels in scientific notation (very large or very small values).
    scientific: bool,
}

impl Ticks {
    /// At most `max_count` ticks (at least 2) over `[lo, hi]`, `lo < hi`.
    pub fn new(lo: f64, hi: f64, max_count: usize) -> Self {
        let max_count = max_count.max(2);
        let span = hi - lo;
        if span.is_nan() || span <= 0.0 || !span.is_finite() {
            return Self {
                step: 1.0,
                values: vec![lo],
                decimals: 0,
                scientific: false,
            };
        }
        let raw = span / max_count as f64;
        let mag = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|s| ((span / s).floor() as usize) < max_count)
            .unwrap_or(10.0 * mag);
        let first = (lo / step).ceil() as i64;
        let last = (hi / step).floor() as i64;
        let values: Vec<f64> = (first..=last).map(|k| k as f64 * step).collect();
        let biggest = lo.abs().max(hi.abs());
        let scientific = !(1e-3..1e5).contains(&biggest);
        let decimals = if scientific {
            0
        } else {
            (-(step.log10().floor())).max(0.0) as usize
        };
        Self {
            step,
            values,
            decimals,
            scientific,
        }
    }

    /// The label of tick value `v`.
    pub fn label(&self, v: f64) -> String {
        // A tick at zero is exactly zero, not -1e-17 from the multiplication.
        let v = if v.abs() < self.step * 1e-9 { 0.0 } else { v };
        if self.scientific {
            let digits = (self.step.log10().floor() - v.abs().max(self.step).log10().floor())
                .abs()
                .min(6.0) as usize;
            format!("{v:.digits$e}")
        } else {
            let decimals = if self.step >= 10.0 {
                0
            } else {
                self.decimals.clamp(1, 8)
            };
            format!("{v:.decimals$}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_inside_and_few_enough() {
        let t = Ticks::new(-2.61, 2.55, 11);
        assert_eq!(t.step, 0.5);
        assert_eq!(t.values.first().copied(), Some(-2.5));
        assert_eq!(t.values.last().copied(), Some(2.5));
        assert_eq!(t.label(-2.5), "-2.5");
        assert_eq!(t.label(0.0), "0.0");
        let t = Ticks::new(0.0, 6.0, 10);
        assert_eq!(t.step, 1.0);
        assert_eq!(t.values.len(), 7);
        assert_eq!(t.label(3.0), "3.0");
        for (lo, hi, n) in [
            (0.013, 0.0171, 8),
            (-1e4, 3e6, 6),
            (1e-6, 3e-6, 5),
            (5.0, 5.5, 3),
        ] {
            let t = Ticks::new(lo, hi, n);
            assert!(
                t.values.len() <= n && !t.values.is_empty(),
                "{lo}..{hi}: {t:?}"
            );
            assert!(
                t.values
                    .iter()
                    .all(|v| *v >= lo - 1e-12 * hi.abs() && *v <= hi * (1.0 + 1e-12))
            );
            let labels: Vec<String> = t.values.iter().map(|v| t.label(*v)).collect();
            let mut unique = labels.clone();
            unique.dedup();
            assert_eq!(unique.len(), labels.len(), "{labels:?}");
        }
        assert_eq!(Ticks::new(0.0, 2e-6, 5).label(1e-6), "1.0e-6");
        assert_eq!(Ticks::new(0.0, 100.0, 6).label(40.0), "40");
    }
}
