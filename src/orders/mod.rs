//! Order tracking: the car's accelerometer channels seen in the angle of its nominal wheel
//! rather than in time, so that a tyre's out-of-roundness, one line at its own rotation rate,
//! stays one line while the car accelerates, cruises and brakes.
//!
//! How it fits: plain samples in (speed, IMU channels; no ROS types, no model), below the
//! physics that names the tyres. [`odometry`] reads a speed feed as the distance run (the
//! synthetic records' wheel angles use the same reading, so synthesis and tracking agree).
//! The method and its limits are in docs/tyres.md.

pub mod odometry;

pub use odometry::{SpeedSample, SpeedTrace};
