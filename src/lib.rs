//! metro_ride: online prediction of the ride vibration of a rubber-tyred metro car (MR-73).
//!
//! # Layout
//! One bullet per layer, from the ground up in the order the data flows; a module uses only
//! modules of the bullets above its own (`tests/layers.rs` checks this map against the code).
//! - [`limits`], [`units`], [`shutdown`] and `vector_width`: the ground. The stated range of
//!   every input and the resource budgets with the bounded file reads and the output files
//!   renamed into place; SI ↔ km/h at the human edges; SIGINT/SIGTERM as a clean stop; the
//!   grid loops at AVX2 width.
//! - [`plot`]: SVG figures, written through `limits`.
//! - [`orders`]: order tracking on plain samples: the distance run from a sampled speed, the
//!   channels resampled to the nominal wheel's angle, order spectra and their lines.
//! - [`params`]: the YAML configuration, validated against its stated ranges (paths named in
//!   errors); the passenger load enters here as car-body mass and inertias.
//! - [`model`]: the 23 DOFs (`Dof`), the elements (stiffness, damping, deformation vector) and
//!   their assembly into M, C, K, K_F, C_F.
//! - [`modal`]: the 46-state eigen-decomposition with faer, labelled modes, transfer functions
//!   by modal superposition (and the direct solve as reference), other loads by a rank-5 update
//!   of one decomposition, the poles moved to Table 4.3's damping ratios under modal damping.
//! - [`excitation`]: track roughness (power law or Welch on a measured profile, wheel
//!   cross-spectra with axle delays) and wheel defects (out-of-roundness, unbalance) as lines,
//!   with each wheel's own pattern for the independent-angle expectation and the worst case.
//! - [`comfort`]: ISO 2631-1 weightings, band mean squares, comfort classes.
//! - [`meter`]: the measured-vibration meter on plain accelerometer samples: the ISO 8041-1
//!   weightings as digital filters at the sensor's rate, the stamps' time base, the ISO 2631-1
//!   time-domain metrics per window, the measured comfort class by `comfort`'s rule; EN 12299's
//!   continuous and mean comfort (C_C, N_MV) from the three linear accelerations.
//! - [`response`]: the per-load cache of transfer functions on a mode-adapted grid; PSDs and
//!   line amplitudes at the operator point and of the car body, and of any body's DOF on any
//!   frequencies (`bodies`, with the transmissibilities of Figs. 4.1-4.3); the peak finder and
//!   its stated rule (`peaks`).
//! - [`evaluate`]: the one pipeline, operating point → `RideReport`, used by everything above.
//! - [`advice`] and [`exposure`]: the speed band with the lowest predicted rms (with resonance
//!   warnings), and the operator's daily exposure A(8).
//! - [`synthetic`]: synthetic measured IMU records from the model: the track part as a
//!   Gaussian process with the predicted PSD, the wheel lines with drifting wheel angles, over a
//!   speed/load history (gravity and angular rates as an IMU measures them).
//! - [`tyres`]: which tyre: each tyre's out-of-roundness and rolling radius from the
//!   order-tracked IMU channels against each tyre's line in the model.
//! - [`compare`]: measured against predicted: the prediction integrated over the operating
//!   points of a meter window (time-weighted mean squares), the ratio per axis, and the watch
//!   that calls a lasting excess over the worst case a probable defect; the predicted EN 12299
//!   values (vertical; x and y are not in the model).
//! - [`study`]: the parametric study of the thesis's chapter 5 and the optimal parameter sets
//!   (one table row per design parameter in `study::parameter`); it computes, nothing more.
//! - [`thesis`]: the thesis's numeric results (`config/thesis_results.yaml`, their one source),
//!   the chapter-4 figures' stated peaks among them.
//! - [`verdict`]: the rules that judge a model value against a thesis result, each tolerance
//!   with its reason, and when a comparison cannot test the model or restates a calibration.
//! - [`validate`] and [`study_report`]: the model against every thesis number
//!   (`docs/validation.md`); the study's CSV, JSON, Markdown and SVG outputs with the sec. 6.3
//!   conclusions checked against it (`study_report::findings`).
//! - [`msg`]: the ROS 2 message types, generated from `msg/` (fields, constants, schema text,
//!   type hash, the type descriptions of `~/get_type_description`).
//! - [`bag`]: rosbag2 MCAP bags: recording, reading (damaged files too), recovery.
//! - [`node_config`]: the node's `--ros-args`, names and remapping, parameters file, settings
//!   and endpoint QoS.
//! - [`engine`]: the node without I/O: inputs → evaluation → messages (comfort, rms, modes,
//!   advice, exposure, diagnostics) → output sinks.
//! - [`replay`]: a bag's inputs through the engine into a new bag, and the check of a bag's
//!   recorded outputs against the model.
//! - [`fleet`]: the fleet link over Zenoh: each car's outputs on `metro/<line>/<car_id>/...`
//!   keys with rmw_zenoh attachments, mutual TLS with per-car access control, and the control
//!   centre's view of the fleet.
//! - [`dds`]: the `metro_ride_node` runtime: discovery, participant, endpoints (with their type
//!   hashes), the select loop, `~/get_type_description`, the `--record` sink and the `--demo` feed.
//! - [`cli`]: the `metro_ride` command line, one file per command.
#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    reason = "`!(x > 0.0)` is how this crate rejects NaN together with the out-of-range values"
)]

pub mod advice;
pub mod bag;
pub mod cli;
pub mod comfort;
pub mod compare;
pub mod dds;
pub mod engine;
pub mod evaluate;
pub mod excitation;
pub mod exposure;
pub mod fleet;
pub mod limits;
pub mod meter;
pub mod modal;
pub mod model;
pub mod msg;
pub mod node_config;
pub mod orders;
pub mod params;
pub mod plot;
pub mod replay;
pub mod response;
pub mod shutdown;
pub mod study;
pub mod study_report;
pub mod synthetic;
pub mod thesis;
pub mod tyres;
pub mod units;
pub mod validate;
mod vector_width;
pub mod verdict;
