//! The headless numeric core: plant, current, delay, trajectories, guidance, controllers,
//! observer, metrics and the simulation runner.
//!
//! Rules this module keeps, so that results are reproducible and the GUI stays a thin layer:
//! * no GUI, browser or clock APIs: simulated time is an argument everywhere;
//! * no threads and no heap allocation inside a simulation step (buffers are sized once);
//! * transcendental functions come from [`libm`] (see [`math`]) so that native and wasm32
//!   builds give the same numbers.
//!
//! Frames and units (SI throughout, angles in radians unless a name ends in `_deg`):
//! * inertial frame: `x`, `y` in metres in the horizontal plane, heading ψ measured from the
//!   x axis towards the y axis (the paper's η = [x, y, ψ]ᵀ, eq 3);
//! * body frame: surge `u` forward, sway `v` to starboard, yaw rate `r` (ν = [u, v, r]ᵀ);
//! * inputs τ = [F_u, F_v, M_r]ᵀ in N, N, N·m (eq 2).

// Every public item of the numeric core is documented, with its units and frame.
#![deny(missing_docs)]

pub mod ablation;
pub mod batch;
pub mod config;
pub mod control;
pub mod current;
pub mod delay;
pub mod divergence;
pub mod error;
pub mod guidance;
pub mod lmi;
pub mod math;
pub mod metrics;
pub mod observer;
pub mod params;
pub mod plant;
pub mod result;
pub mod ring;
pub mod rng;
pub mod series;
pub mod sim;
pub mod stability;
pub mod trajectory;
pub mod valid;

/// A 3-vector of f64 (η, ν, τ or a normalised signal).
pub type Vec3 = nalgebra::Vector3<f64>;
/// A 2-vector of f64 (a horizontal position or velocity in the inertial frame).
pub type Vec2 = nalgebra::Vector2<f64>;
/// A 3×3 matrix of f64 (inertia, damping, a pseudo-Jacobian matrix).
pub type Mat3 = nalgebra::Matrix3<f64>;

pub use config::{Config, ControllerKind};
pub use error::{ConfigError, FieldError};
pub use result::RunResult;
pub use sim::Simulation;
pub use valid::ValidConfig;
