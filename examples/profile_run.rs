//! One comb run with all three controllers, for profilers (`valgrind --tool=callgrind`);
//! `PROFILE_REPS=n` repeats it n times (for sampling profilers such as `perf record`).
fn main() {
    let reps: usize = std::env::var("PROFILE_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let cfg = auvlab::core::config::Config::preset(auvlab::core::trajectory::Preset::Comb);
    for _ in 0..reps {
        let r = auvlab::core::sim::Simulation::with_recording(&cfg, false)
            .unwrap()
            .run();
        println!("{}", r.lanes[0].metrics.x.mad);
    }
}
