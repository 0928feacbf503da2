//! The simulation step allocates nothing: buffers are sized when the simulation is built.
//! A counting global allocator watches every allocation made while stepping.
// A global allocator is unsafe to implement; this test is the one place that does.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use auvlab::core::config::Config;
use auvlab::core::sim::Simulation;
use auvlab::core::trajectory::Preset;

struct Counting;

thread_local! {
    // Only the stepping thread counts: the test harness's own threads may allocate meanwhile
    // (a run under load once counted 4 of theirs). A const-initialised Cell never allocates.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_while_stepping(cfg: &Config, record: bool) -> usize {
    let mut sim = Simulation::with_recording(cfg, record).unwrap();
    ALLOCS.store(0, Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    while sim.step() {}
    COUNTING.with(|c| c.set(false));
    ALLOCS.load(Ordering::SeqCst)
}

// One test function so that no other test thread allocates while counting.
#[test]
fn stepping_allocates_nothing() {
    // The counter itself works.
    COUNTING.with(|c| c.set(true));
    let v: Vec<u8> = std::hint::black_box(Vec::with_capacity(64));
    COUNTING.with(|c| c.set(false));
    drop(v);
    assert!(ALLOCS.load(Ordering::SeqCst) > 0);
    for preset in [Preset::Comb, Preset::Hexagon] {
        let mut cfg = Config::preset(preset);
        assert_eq!(
            allocations_while_stepping(&cfg, false),
            0,
            "{preset:?}, metrics only"
        );
        assert_eq!(
            allocations_while_stepping(&cfg, true),
            0,
            "{preset:?}, recording"
        );
        cfg.current.variation = Some(Default::default());
        cfg.delay.jitter_seconds = 0.3;
        cfg.sensors.noise_std = [0.1; 6];
        cfg.controllers.law = auvlab::core::control::ControlLaw::Eq22;
        // Every built-in controller of the list, the classical references included (a script
        // controller allocates by design: control/script).
        let built_in: Vec<_> = auvlab::core::config::ControllerKind::ALL
            .into_iter()
            .filter(|k| !k.is_script())
            .collect();
        cfg.controllers.enabled = auvlab::core::control::Enabled::only(&built_in);
        assert_eq!(
            allocations_while_stepping(&cfg, true),
            0,
            "{preset:?}, with disturbances"
        );
    }
}
