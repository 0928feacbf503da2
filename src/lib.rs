//! # auvlab
//!
//! An interactive laboratory for data-driven trajectory tracking of an autonomous underwater
//! vehicle, after Wu et al., *Data-Driven Tracking Control via Fuzzy-State Observer for AUV
//! under Uncertain Disturbance and Time-Delay*, JMSE 11(1):207, 2023
//! (doi [10.3390/jmse11010207](https://doi.org/10.3390/jmse11010207)).
//!
//! Equation numbers in this crate's docs refer to that paper.
//!
//! * [`core`] is the headless numeric core: plant, controllers, observer, trajectories,
//!   metrics and the simulation runner. It never touches a GUI, the browser or a clock.
//! * [`lessons`] are the guided lessons (data in `assets/lessons/`), answered from each run.
//! * `app` is the egui/eframe dashboard (feature `gui`), a thin layer over the core.
//! * `cli` is the command line (native only); `web` the browser entry and JS API (wasm32).
//! * [`parallel`] runs batches of independent runs on every core (natively), for the CLI and the
//!   dashboard.

/// The headless numeric core (the `auvlab-core` crate in `crates/auvlab-core/`).
pub use auvlab_core as core;
pub mod figures;
pub mod lessons;
pub mod parallel;
pub mod report;
pub mod text;

#[cfg(feature = "gui")]
pub mod app;

#[cfg(not(target_arch = "wasm32"))]
pub mod cli;

#[cfg(all(feature = "gui", not(target_arch = "wasm32")))]
pub mod desktop;

#[cfg(target_arch = "wasm32")]
pub mod web;
