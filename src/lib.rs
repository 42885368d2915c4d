//! metro_ride: online prediction of the ride vibration of a rubber-tyred metro car (MR-73).
//!
//! # Layout
//! The modules follow the data flow of `DESIGN.md` §1, each feeding the next:
//! - [`params`]: the YAML configuration, validated (paths named in errors); the passenger load
//!   enters here as car-body mass and inertias.
//! - [`model`]: the 23 DOFs (`Dof`), the elements (stiffness, damping, deformation vector) and
//!   their assembly into M, C, K, K_F, C_F.
//! - [`modal`]: the 46-state eigen-decomposition with faer, labelled modes, transfer functions by
//!   modal superposition (and the direct solve as reference); other loads of the same car by a
//!   rank-5 update of one reference decomposition (`modal::load_update`); the poles moved to
//!   Table 4.3's damping ratios under modal damping (`modal::calibration`).
//! - [`excitation`]: track roughness (power law or Welch on a measured profile, wheel
//!   cross-spectra with axle delays) and wheel defects (out-of-roundness, unbalance) as lines,
//!   with each wheel's own pattern for the independent-angle expectation and the worst case.
//! - [`response`]: the per-load cache of transfer functions on a mode-adapted grid; PSDs and line
//!   amplitudes at the operator point and of the car body.
//! - [`comfort`]: ISO 2631-1 weightings, band mean squares, comfort classes.
//! - [`evaluate`]: the one pipeline, operating point → `RideReport`, used by everything below.
//! - [`advice`] and [`exposure`]: the speed band with the lowest predicted rms (with resonance
//!   warnings), and the operator's daily exposure A(8), both built on `evaluate`.
//! - [`study`]: the parametric study of the thesis's chapter 5 and the optimal parameter sets
//!   (one table row per design parameter in `study::parameter`); it computes, nothing more.
//! - [`thesis`] and [`validate`]: the thesis's numeric results (`config/thesis_results.yaml`,
//!   their one source) and their comparison with the model, `docs/validation.md`.
//! - [`study_report`]: the study's CSV, JSON, Markdown and SVG outputs, with the sec. 6.3
//!   conclusions checked against it (`study_report::findings`); above `study` and `thesis`.
//! - [`ros`]: the ROS 2 interface (messages from `msg/`, `--ros-args`) and the node; its
//!   `ros::advisor` and `ros::dosimeter` turn each evaluation into `/ride/advice` and
//!   `/ride/exposure` for the live node and bag replay alike; [`shutdown`] turns SIGINT/SIGTERM
//!   into a clean stop.
//! - [`bag`]: rosbag2-compatible MCAP recording and reading, replay through the node's logic
//!   (`bag::replay`) and the check of recorded outputs (`bag::check`).
//! - [`cli`] and [`plot`]: the `metro_ride` command line and its SVG figures.
//! - [`limits`]: the stated range of every configuration value and node parameter, the
//!   resource budgets (grid points, file sizes, YAML depth) and the bounded file reads.
//! - `vector_width` (internal): runs the grid loops of `modal` and `response` (per load and
//!   per speed) at AVX2 width when the CPU has it.
#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    reason = "`!(x > 0.0)` is how this crate rejects NaN together with the out-of-range values"
)]

pub mod advice;
pub mod bag;
pub mod cli;
pub mod comfort;
pub mod dds;
pub mod engine;
pub mod evaluate;
pub mod excitation;
pub mod exposure;
pub mod limits;
pub mod modal;
pub mod model;
pub mod msg;
pub mod node_config;
pub mod params;
pub mod plot;
pub mod replay;
pub mod response;
pub mod shutdown;
pub mod study;
pub mod study_report;
pub mod thesis;
pub mod validate;
mod vector_width;
