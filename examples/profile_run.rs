//! One comb run with all three controllers, for profilers (`valgrind --tool=callgrind`).
fn main() {
    let cfg = auvlab::core::config::Config::preset(auvlab::core::trajectory::Preset::Comb);
    let r = auvlab::core::sim::Simulation::with_recording(&cfg, false)
        .unwrap()
        .run();
    println!("{}", r.lanes[0].metrics.x.mad);
}
