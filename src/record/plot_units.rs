//! [`TraceTopics`]: a trace sample on two topics, `/trace` in SI units and `/plot` in
//! the units a reader of a plot expects (millimetres, kilonewtons).
//!
//! Foxglove's Plot panel draws a message field as it is and (in the Studio 1.x line)
//! has no scaling modifier, so a displacement of 0.0096 m plots as "0.0096". Every
//! recording that carries `/trace` therefore also carries `/plot`: the same samples,
//! at the same times, each field converted by [`plot_field`]: `*_m` in m becomes
//! `*_mm` in mm, `*_n` in N becomes `*_kn` in kN, every other field is copied. `/trace`
//! stays the exact SI record (read back by [`read_trace_mcap`](super::read_trace_mcap));
//! `/plot` is for looking at.

use super::{McapRecorder, RecordError, ScalarChannel};

/// Topic of the plot-unit copy of `/trace`.
pub const PLOT_TOPIC: &str = "/plot";
/// Message name (schema `flipflow.Plot`) of [`PLOT_TOPIC`].
pub const PLOT_MESSAGE: &str = "Plot";

/// One field of `/plot`: its name, unit and the factor from the SI value.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotField {
    /// Field name on `/plot` (e.g. `x1_mm`).
    pub name: String,
    /// Unit of the field (e.g. `mm`).
    pub unit: String,
    /// Plot value = SI value × this.
    pub scale: f64,
}

/// The `/plot` field of the SI channel `name` in `unit`: metres (`*_m`, `m`) as
/// millimetres (`*_mm`), newtons (`*_n`, `N`) as kilonewtons (`*_kn`), radians
/// (`*_rad`, `rad`) as milliradians (`*_mrad`); any other channel unchanged.
pub fn plot_field(name: &str, unit: &str) -> PlotField {
    let convert = |suffix: &str, to: &str, new_unit: &str, scale: f64| {
        name.strip_suffix(suffix).map(|stem| PlotField {
            name: format!("{stem}{to}"),
            unit: new_unit.to_string(),
            scale,
        })
    };
    let converted = match unit {
        "m" => convert("_m", "_mm", "mm", 1e3),
        "N" => convert("_n", "_kn", "kN", 1e-3),
        "rad" => convert("_rad", "_mrad", "mrad", 1e3),
        _ => None,
    };
    converted.unwrap_or_else(|| PlotField {
        name: name.to_string(),
        unit: unit.to_string(),
        scale: 1.0,
    })
}

/// A numeric topic in SI units and its plot-unit copy: `/trace` and `/plot` of one
/// recording ([`add`](Self::add)), or any other such pair ([`add_pair`](Self::add_pair)).
#[derive(Debug, Clone)]
pub struct TraceTopics {
    trace: ScalarChannel,
    plot: ScalarChannel,
    scale: Vec<f64>,
    row: Vec<f64>,
}

impl TraceTopics {
    /// Add `/trace` (message `trace_message`, the SI `fields`) and `/plot` to `rec`.
    pub fn add(
        rec: &mut McapRecorder,
        trace_message: &str,
        fields: &[(&str, &str)],
    ) -> Result<Self, RecordError> {
        Self::add_pair(
            rec,
            (super::TRACE_TOPIC, trace_message),
            (PLOT_TOPIC, PLOT_MESSAGE),
            fields,
        )
    }

    /// Add the SI topic `si` = (topic, message name) with `fields` and its plot-unit
    /// copy `plot` = (topic, message name) to `rec`.
    pub fn add_pair(
        rec: &mut McapRecorder,
        si: (&str, &str),
        plot: (&str, &str),
        fields: &[(&str, &str)],
    ) -> Result<Self, RecordError> {
        let trace = rec.add_scalar_channel(si.0, si.1, fields)?;
        let plot_fields: Vec<PlotField> = fields.iter().map(|(n, u)| plot_field(n, u)).collect();
        let pairs: Vec<(&str, &str)> = plot_fields
            .iter()
            .map(|f| (f.name.as_str(), f.unit.as_str()))
            .collect();
        let plot = rec.add_scalar_channel(plot.0, plot.1, &pairs)?;
        Ok(Self {
            trace,
            plot,
            scale: plot_fields.iter().map(|f| f.scale).collect(),
            row: vec![0.0; fields.len()],
        })
    }

    /// Log one sample (SI `values`, in field order) at `t_s` on both topics.
    pub fn log(
        &mut self,
        rec: &mut McapRecorder,
        t_s: f64,
        values: &[f64],
    ) -> Result<(), RecordError> {
        rec.log_scalars(self.trace, t_s, values)?;
        for ((r, v), s) in self.row.iter_mut().zip(values).zip(&self.scale) {
            *r = v * s;
        }
        rec.log_scalars(self.plot, t_s, &self.row)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metres_and_newtons_convert_and_the_rest_is_copied() {
        assert_eq!(
            plot_field("x2_m", "m"),
            PlotField {
                name: "x2_mm".into(),
                unit: "mm".into(),
                scale: 1e3
            }
        );
        let f = plot_field("rss_elastic_force_n", "N");
        assert_eq!(
            (f.name.as_str(), f.unit.as_str(), f.scale),
            ("rss_elastic_force_kn", "kN", 1e-3)
        );
        let v = plot_field("v2_m_s", "m/s");
        assert_eq!(
            (v.name.as_str(), v.unit.as_str(), v.scale),
            ("v2_m_s", "m/s", 1.0)
        );
        let r = plot_field("main_rx_rad", "rad");
        assert_eq!(
            (r.name.as_str(), r.unit.as_str(), r.scale),
            ("main_rx_mrad", "mrad", 1e3)
        );
        // A name without the unit's suffix is not renamed (and so not rescaled).
        assert_eq!(plot_field("gap", "m").scale, 1.0);
        assert_eq!(plot_field("gap", "m").name, "gap");
    }
}
