//! The synthetic IMU record ([`crate::synthetic`]) as `sensor_msgs/msg/Imu` messages, for
//! `metro_ride synth` (a bag) and the node's `--demo` feed (published).
//!
//! Axes as REP-103 and the model (x forward, y left, z up): `linear_acceleration.z` is the
//! vertical specific force (gravity included), `angular_velocity.x` the roll rate θ̇ (about +x,
//! as the model's θ), `angular_velocity.y` = −φ̇, the model's pitch φ being nose-up while a
//! right-handed rate about +y is nose-down. The orientation is not estimated, so
//! `orientation_covariance[0] = −1` (Imu.msg: "no estimate") and `orientation` is the identity.
//! The absent axes (acceleration x and y, yaw rate z) cannot be flagged that way: element 0 = −1
//! disregards the whole vector, and element 0 is also the x variance, so it would drop the
//! vertical (or the roll rate) too. They are sent as 0 with the variance
//! [`ABSENT_AXIS_VARIANCE`] on their diagonal, "no information" to any estimator, while the
//! synthesised axes carry variance 0 (the synthetic value has no measurement error).
//!
//! A bogie IMU's messages ([`bogie_imu_message`]) are built the same way, on the bogie's frame:
//! its vertical at the sensor point, the bogie's roll rate and −(pitch rate).

use ros2_client::builtin_interfaces::Time;

use crate::msg::{Header, Imu, Quaternion, Vector3};
use crate::response::ImuSite;
use crate::synthetic::{ImuSeries, Record};

/// The variance of an axis the record does not hold ((m/s²)² or (rad/s)²): σ = 10⁶ units, far
/// beyond any physical value, so the axis gets no weight.
pub const ABSENT_AXIS_VARIANCE: f64 = 1.0e12;

/// The frame of the IMU's messages: the operator's floor point.
pub const IMU_FRAME: &str = "operator_floor";

pub use crate::node_config::parameters::imu_topic;
/// The measured-IMU topic a synthetic record is written on (the node's default `imu_topic`).
pub use crate::node_config::parameters::DEFAULT_IMU_TOPIC as IMU_TOPIC;

/// The frame of each IMU site's messages.
pub fn imu_frame(site: ImuSite) -> &'static str {
    match site {
        ImuSite::Floor => IMU_FRAME,
        ImuSite::BogieFront => "front_bogie",
        ImuSite::BogieRear => "rear_bogie",
    }
}

/// Sample `i` of `record` as the floor IMU sends it, stamped `stamp_ns`.
pub fn imu_message(record: &Record, i: usize, stamp_ns: u64) -> Imu {
    let sample = [
        record.vertical_m_per_s2[i],
        record.roll_rate_rad_per_s[i],
        record.pitch_rate_rad_per_s[i],
    ];
    message(IMU_FRAME, sample, stamp_ns)
}

/// Sample `i` of a bogie IMU's `series` (`site` one of [`ImuSite::BOGIES`]) as it sends it.
pub fn bogie_imu_message(series: &ImuSeries, site: ImuSite, i: usize, stamp_ns: u64) -> Imu {
    let sample = [
        series.vertical_m_per_s2[i],
        series.roll_rate_rad_per_s[i],
        series.pitch_rate_rad_per_s[i],
    ];
    message(imu_frame(site), sample, stamp_ns)
}

/// [vertical, roll rate, pitch rate] on `frame`.
fn message(frame: &str, [vertical, roll, pitch]: [f64; 3], stamp_ns: u64) -> Imu {
    let mut orientation_covariance = [0.0; 9];
    orientation_covariance[0] = -1.0;
    Imu {
        header: Header {
            stamp: Time::from_nanos(stamp_ns as i64),
            frame_id: frame.to_string(),
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        },
        orientation_covariance,
        angular_velocity: Vector3 {
            x: roll,
            // REP-103: a positive rate about +y (y left) is nose-down; the model's φ is nose-up.
            y: -pitch,
            z: 0.0,
        },
        angular_velocity_covariance: diagonal([0.0, 0.0, ABSENT_AXIS_VARIANCE]),
        linear_acceleration: Vector3 {
            x: 0.0,
            y: 0.0,
            z: vertical,
        },
        linear_acceleration_covariance: diagonal([ABSENT_AXIS_VARIANCE, ABSENT_AXIS_VARIANCE, 0.0]),
    }
}

/// A row-major 3×3 covariance with `d` on its diagonal.
fn diagonal(d: [f64; 3]) -> [f64; 9] {
    let mut m = [0.0; 9];
    for (k, v) in d.into_iter().enumerate() {
        m[4 * k] = v;
    }
    m
}
