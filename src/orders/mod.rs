//! Order tracking: the car's accelerometer channels seen in the angle of its nominal wheel
//! rather than in time, so that a tyre's out-of-roundness, one line at its own rotation rate,
//! stays one line while the car accelerates, cruises and brakes.
//!
//! How it fits: plain samples in (speed, IMU channels; no ROS types, no model), below the
//! physics that names the tyres. [`odometry`] reads a speed feed as the distance run (the
//! synthetic records' wheel angles use the same reading, so synthesis and tracking agree);
//! [`tracker`] integrates each IMU channel over each revolution of the nominal wheel at the
//! tyre's first two harmonics; [`spectrum`] turns one value per revolution into a zoom order
//! spectrum around a harmonic.
//! The method and its limits are in docs/tyres.md.

pub mod odometry;
pub mod spectrum;
pub mod tracker;

pub use odometry::{SpeedSample, SpeedTrace};
pub use spectrum::{fft_length, zoom, ZoomSpectrum};
pub use tracker::{
    ImuValues, OrderTracker, Revolution, TrackerConfig, CHANNELS, HARMONICS, N_HARMONIC,
};
