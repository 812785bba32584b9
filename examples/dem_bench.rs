//! Print the DEM benchmark figures (the `dem` part of `flipflow bench`):
//! `cargo run --release --example dem_bench`.

fn main() {
    for f in flipflow::dem::bench_figures() {
        println!(
            "{:<78} {:>10.3} {:<4} {}",
            f.name, f.value, f.unit, f.target
        );
    }
}
