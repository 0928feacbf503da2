//! The dashboard's panels, one per file.

pub mod analysis;
pub mod batch;
pub mod controls;
pub mod editor;
pub mod lessons;
pub mod metrics_table;
pub mod paths;
pub mod plots;
