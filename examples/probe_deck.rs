use flipflow::machine;
use flipflow::scenario::Scenario;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut s = Scenario::load(std::path::Path::new(&args[1])).unwrap();
    let dur: f64 = args[2].parse().unwrap();
    if args.len() > 3 {
        s.particles.count = args[3].parse().unwrap();
    }
    s.testbed.trace_samples_per_period = 1_000_000;
    let (tr, deck, sc) = machine::simulate(&s, Some(dur), |_, _| {}).unwrap();
    let w = s.machine.exciter.omega_rad_s;
    let t = &tr.time_s;
    let n0 = t.partition_point(|&x| x < dur - 1.0);
    for (name, ch) in deck
        .channels
        .iter()
        .map(|c| (c.name.clone(), c.values.clone()))
        .chain(
            tr.channels
                .iter()
                .map(|c| (c.name.clone(), c.values.clone())),
        )
    {
        let (mut a, mut b, mut m) = (0.0, 0.0, 0.0);
        let n = (t.len() - n0) as f64;
        for i in n0..t.len() {
            a += ch[i] * (w * t[i]).cos();
            b += ch[i] * (w * t[i]).sin();
            m += ch[i];
        }
        println!(
            "{name:28} mean {:12.4} first-harmonic amp {:12.4}",
            m / n,
            2.0 * (a * a + b * b).sqrt() / n
        );
    }
    println!("{:?}", sc.passed_total);
}
