//! Benchmarks of the lumped model for `flipflow bench`.

use crate::bench::{Figure, median_seconds};
use crate::scenario::{FractionalMethod, Scenario};

use super::simulate;
use super::sweep::sweep;
use crate::numeric::linspace;

/// The lumped figures: one 6 s baseline run at 512 steps per period (fast and
/// reference fractional methods) and a 91-point sweep on all cores.
pub fn figures() -> anyhow::Result<Vec<Figure>> {
    let s = Scenario::default();
    s.validate()?;
    let mut out = Vec::new();
    let t = median_seconds(15, || {
        simulate(&s, crate::engine::RunOptions::motion()).expect("baseline runs");
    });
    out.push(Figure::new(
        "lumped: 6 s baseline, 512 steps/period (SOE)",
        t * 1e3,
        "ms",
        "<= 5 ms",
    ));
    let t = median_seconds(15, || {
        simulate(&s, crate::engine::RunOptions::default()).expect("baseline runs");
    });
    out.push(Figure::new(
        "lumped: same, full trace (11 channels)",
        t * 1e3,
        "ms",
        "",
    ));
    let mut gl = s.clone();
    gl.machine.shear_springs.viscous.method = FractionalMethod::GrunwaldLetnikov;
    let t = median_seconds(1, || {
        simulate(&gl, crate::engine::RunOptions::motion()).expect("baseline runs");
    });
    out.push(Figure::new(
        "lumped: same, full Grünwald–Letnikov memory",
        t * 1e3,
        "ms",
        "reference",
    ));
    let omegas = linspace(40.0, 130.0, 91);
    let t = median_seconds(3, || {
        sweep(&s, &omegas, &|| {}).expect("sweep runs");
    });
    out.push(Figure::new(
        "lumped: 91-point sweep 40–130 rad/s",
        t,
        "s",
        "<= 1 s",
    ));
    Ok(out)
}
