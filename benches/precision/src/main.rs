//! The same vibrated tray in rapier3d (f32) and rapier3d-f64 (what would
//! close the gap?). A standalone crate, not part of flipflow's build:
//!
//! `cd benches/precision && CARGO_TARGET_DIR=../../target cargo run --release -- COUNT STEPS`
//!
//! The tray imitates `flipflow::dem::Tray` (deck √(n/800) × 328 × 150 mm, baffles and
//! end walls on one kinematic body at 9.58 mm / 70 rad/s, the paper's three radii in
//! equal numbers, density 2860 kg/m³, Max-rule friction 0.45/0.48/0.63, restitution
//! 0.5, length unit 9 mm, 15 m/s cap, 3.46 kHz contact softness, 2 substeps), spawned
//! on a jittered lattice in spatial order, settled 0.35 s at dt 1e-3, warmed 50 steps
//! and timed for STEPS steps at dt 2e-4 with the thread's CPU clock. It runs f64, f32,
//! f64 and prints CPU µs per particle-step and the f32/f64 ratio.
/// CPU time of the calling thread, s.
fn cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

macro_rules! tray {
    ($name:ident, $krate:ident) => {
        mod $name {
            use $krate::prelude::*;
            pub fn run(n: usize, steps: usize) -> f64 {
                let radii = [4.5e-3, 7.5e-3, 12.5e-3];
                let s = (n as f64 / 800.0).sqrt();
                let (hl, hw) = (0.164 * s, 0.075 * s);
                let lu = 9e-3;
                let mut ip = IntegrationParameters::default();
                ip.dt = 1e-3 as Real;
                ip.length_unit = lu as Real;
                ip.normalized_max_linear_velocity = (15.0 / lu) as Real;
                ip.num_solver_iterations = 2;
                ip.contact_softness.natural_frequency = 3460.0;
                ip.static_contact_softness.natural_frequency = 3460.0;
                let mut w = PhysicsWorld {
                    gravity: Vector::new(0.0, -9.81, 0.0),
                    integration_parameters: ip,
                    ..PhysicsWorld::default()
                };
                let deck = w.insert_body(RigidBodyBuilder::kinematic_position_based());
                let f = |c: ColliderBuilder, mu: f64| {
                    c.friction(mu as Real)
                        .friction_combine_rule(CoefficientCombineRule::Max)
                        .restitution(0.5)
                        .restitution_combine_rule(CoefficientCombineRule::Max)
                };
                let r = |x: f64| x as Real;
                w.insert_collider(
                    f(
                        ColliderBuilder::cuboid(r(hl), 0.002, r(hw))
                            .translation(Vector::new(0.0, -0.002, 0.0)),
                        0.48,
                    ),
                    Some(deck),
                );
                for side in [-1.0, 1.0] {
                    w.insert_collider(
                        f(
                            ColliderBuilder::cuboid(r(hl), 0.125, 0.005).translation(Vector::new(
                                0.0,
                                0.125,
                                r(side * (hw + 0.005)),
                            )),
                            0.63,
                        ),
                        Some(deck),
                    );
                    w.insert_collider(
                        f(
                            ColliderBuilder::cuboid(0.005, 0.125, r(hw + 0.01))
                                .translation(Vector::new(r(side * (hl + 0.005)), 0.125, 0.0)),
                            0.63,
                        ),
                        Some(deck),
                    );
                }
                // Jittered lattice, cell 26 mm, z fastest then x then y (spatial order).
                let cell = 0.026;
                let (nx, nz) = (((2.0 * hl) / cell) as usize, ((2.0 * hw) / cell) as usize);
                let mut seed: u64 = 12345;
                let mut rnd = || {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (seed >> 11) as f64 / (1u64 << 53) as f64
                };
                let mut bodies = Vec::new();
                for i in 0..n {
                    let (iy, rem) = (i / (nx * nz), i % (nx * nz));
                    let (ix, iz) = (rem / nz, rem % nz);
                    let rad = radii[i % 3];
                    let j = 0.5 * (cell - 2.0 * rad);
                    let p = [
                        -hl + cell * (ix as f64 + 0.5) + j * (2.0 * rnd() - 1.0),
                        0.02 + cell * (iy as f64 + 0.5),
                        -hw + cell * (iz as f64 + 0.5) + j * (2.0 * rnd() - 1.0),
                    ];
                    let b = RigidBodyBuilder::dynamic()
                        .translation(Vector::new(r(p[0]), r(p[1]), r(p[2])))
                        .can_sleep(false);
                    let c = f(ColliderBuilder::ball(r(rad)).density(2860.0), 0.45);
                    bodies.push(w.insert(b, c).0);
                }
                for _ in 0..350 {
                    w.step();
                }
                w.integration_parameters.dt = 2e-4;
                let mut k = 0usize;
                let go = |w: &mut PhysicsWorld, k: &mut usize| {
                    *k += 1;
                    let y = 9.58e-3 * (70.0 * 2e-4 * *k as f64).sin();
                    w.bodies[deck].set_next_kinematic_translation(Vector::new(0.0, r(y), 0.0));
                    w.step();
                };
                for _ in 0..50 {
                    go(&mut w, &mut k);
                }
                let t0 = super::cpu_s();
                for _ in 0..steps {
                    go(&mut w, &mut k);
                }
                let cpu = super::cpu_s() - t0;
                let mean_y: f64 = bodies
                    .iter()
                    .map(|&h| w.bodies[h].translation().y as f64)
                    .sum::<f64>()
                    / n as f64;
                eprintln!(
                    "  {} n {n}: mean y {:.1} mm",
                    stringify!($name),
                    mean_y * 1e3
                );
                cpu / steps as f64 / n as f64 * 1e6
            }
        }
    };
}
tray!(single, rapier3d);
tray!(double, rapier3d_f64);

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (n, steps) = (args[0], args[1]);
    let d = double::run(n, steps);
    let s = single::run(n, steps);
    let d2 = double::run(n, steps);
    println!(
        "n {n}: f64 {d:.3} / {d2:.3} us/ps, f32 {s:.3} us/ps, f32/f64 {:.3}",
        s / (0.5 * (d + d2))
    );
}
