//! The QoS of every endpoint of the node, set explicitly (ros2-client's defaults are not
//! ROS 2's: its publishers keep only 1 sample and its subscriptions are best-effort).
//!
//! How it fits: the DDS node creates each endpoint with the profile named here; the `--record`
//! sink and bag replay write each topic's offered QoS from [`endpoints`] into the bag
//! ([`bag_qos`]).
//!
//! | endpoint | reliability | durability | history |
//! |---|---|---|---|
//! | speed, load (subscriptions) | best effort | volatile | keep last 100 |
//! | `/clock` (subscription, with `use_sim_time`) | best effort | volatile | keep last 1 |
//! | `/ride/comfort`, `/ride/rms`, `/ride/advice`, `/ride/exposure`, `/diagnostics` | reliable | volatile | keep last 10 |
//! | `/ride/modes` | reliable | transient local | keep last 1, at most [`DURABLE_MAX_SAMPLES`] retained |
//! | `/rosout` | reliable | transient local | keep last [`DURABLE_MAX_SAMPLES`], lifespan 10 s |
//! | `--demo` feed of speed and load (publishers) | reliable | volatile | keep last 10 |
//! | the floor IMU (subscription; and the `--demo` IMU publisher) | best effort | volatile | keep last 1000 |
//! | `/ride/measured` | reliable | volatile | keep last 10 |
//! | `/ride/en12299` | reliable | volatile | keep last 10 |
//! | the bogie IMUs (subscriptions) | best effort | volatile | keep last 1000 |
//! | `/ride/tyres` | reliable | volatile | keep last 10 |
//! | the node's services (`~/get_parameters`, ...) | reliable | volatile | keep last 10 |
//! | `--demo` synthetic IMU on `/ride/measured/imu` (publisher; also `metro_ride synth`'s bag, with its bogie IMUs) | best effort | volatile | keep last 1000 |
//!
//! Best-effort readers match both reliable and best-effort writers (`ros2 topic pub` is
//! reliable, sensor drivers are often best-effort). The input depth of 100 holds 100 ms of a
//! 1 kHz feed between two wake-ups of the node, which drains the whole queue every time.
//! `/ride/advice` and `/ride/exposure` are published with every evaluation (at least once per
//! `evaluation_rate_hz` period), like comfort and rms, so they share their profile: a late
//! joiner gets the current values within one period without a latched writer, and the profile
//! is what `ros2 topic echo` and rclcpp subscribers request.
//! RustDDS (0.15) keeps every sample of a transient-local writer that no reader has
//! acknowledged, whatever its keep-last depth, up to 8192 samples; with nobody listening
//! `/rosout` grew the node by about 70 kB a minute (docs/node.md, "Soak"). The resource limit
//! of [`durable_topic`] is what bounds a durable writer: RustDDS cuts its history to
//! `max_samples` every 6 s, and uses the same number as its reliable send window.
//! A reliable writer whose send window is full (a stuck reliable reader) waits at most
//! [`WHEN_FULL_WAIT`] and then drops the sample with an error, so the node never stalls.

use std::time::Duration;

use ros2_client::dds::rustdds::policy::ResourceLimits;
use ros2_client::dds::rustdds::{QosPolicies, QosPolicyBuilder};
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::QosProfile;

use crate::bag::metadata::{self, Qos};
use crate::node_config::settings::Topics;

/// Longest a reliable publish waits for room in the send window.
pub const WHEN_FULL_WAIT: Duration = Duration::from_millis(20);

/// Depth of the input subscriptions.
pub const INPUT_DEPTH: usize = 100;

fn when_full() -> WhenFull {
    WhenFull::Wait(WHEN_FULL_WAIT)
}

fn keep_last(depth: usize) -> History {
    History::KeepLast { depth }
}

/// Speed and load subscriptions.
pub fn input() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(keep_last(INPUT_DEPTH))
}

/// The `/clock` subscription.
pub fn clock() -> QosProfile {
    input().history(keep_last(1))
}

/// `/ride/comfort`, `/ride/rms`, `/ride/advice`, `/ride/exposure`, `/diagnostics`: the rmw
/// default profile.
pub fn output() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(when_full())
        .durability(Durability::Volatile)
        .history(keep_last(10))
}

/// The node's services (requests read, replies written): rmw's services profile, reliable,
/// volatile, keep last 10.
pub fn service() -> QosProfile {
    output()
}

/// `/ride/modes`: latched for late joiners.
pub fn latched() -> QosProfile {
    output()
        .durability(Durability::TransientLocal)
        .history(keep_last(1))
}

/// `/rosout`: rcl's profile for it (reliable, transient local, lifespan 10 s), at the depth
/// that bounds a durable writer ([`DURABLE_MAX_SAMPLES`]; rcl keeps 1000): a reader that joins
/// within the lifespan gets the start-up lines, not only the last record.
pub fn rosout() -> QosProfile {
    QosProfile {
        reliability: Reliability::Reliable {
            when_full: WhenFull::Fail,
        },
        lifespan: Some(ROSOUT_LIFESPAN),
        ..latched().history(keep_last(DURABLE_MAX_SAMPLES as usize))
    }
}

/// How long a `/rosout` record stays valid (rcl's value).
pub const ROSOUT_LIFESPAN: Duration = Duration::from_secs(10);

/// Most samples a transient-local writer retains, and its reliable send window: room for the
/// start-up burst of log lines.
pub const DURABLE_MAX_SAMPLES: i32 = 64;

/// The RustDDS topic QoS for a transient-local endpoint of profile `profile`: the profile
/// with [`DURABLE_MAX_SAMPLES`] as resource limit (a writer takes its topic's limit).
pub fn durable_topic(profile: &QosProfile) -> QosPolicies {
    let limits = QosPolicyBuilder::new()
        .resource_limits(ResourceLimits {
            max_samples: DURABLE_MAX_SAMPLES,
            max_instances: 1,
            max_samples_per_instance: DURABLE_MAX_SAMPLES,
        })
        .build();
    QosPolicies::from(profile).modify_by(&limits)
}

/// The `--demo` feed publishers (what `ros2 topic pub` offers).
pub fn demo_feed() -> QosProfile {
    output()
}

/// Depth of the IMU subscription (best effort, keep last 1000: 1 s at 1 kHz).
pub const IMU_DEPTH: usize = 1000;

/// The IMU subscription: best effort (a sensor stream; it also matches reliable writers),
/// keep last [`IMU_DEPTH`].
pub fn imu_input() -> QosProfile {
    input().history(keep_last(IMU_DEPTH))
}

/// The synthetic IMU publisher of `--demo` (and the offered QoS `metro_ride synth` records):
/// a sensor stream, best effort.
pub fn imu_feed() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(keep_last(IMU_DEPTH))
}

/// Whether the node reads or writes a topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The node subscribes.
    Subscription,
    /// The node publishes.
    Publisher,
}

/// One endpoint of the node.
#[derive(Debug, Clone, PartialEq)]
pub struct Endpoint {
    /// Resolved topic name.
    pub topic: String,
    /// ROS type, `pkg/msg/Type`.
    pub type_name: &'static str,
    /// Subscription or publisher.
    pub role: Role,
    /// Its QoS.
    pub qos: QosProfile,
}

/// The node's endpoints (without the `--demo` feed and the built-in `/rosout` and parameter
/// endpoints of ros2-client).
pub fn endpoints(t: &Topics, use_sim_time: bool) -> Vec<Endpoint> {
    use crate::msg::{
        Clock, DiagnosticArray, Float64, Imu, RideAdvice, RideComfort, RideComfortEn12299,
        RideExposure, RideMeasured, RideModes, RideRms, RideTyres, RosMessage,
    };
    let e = |topic: &str, type_name, role, qos| Endpoint {
        topic: topic.to_string(),
        type_name,
        role,
        qos,
    };
    let mut out = vec![
        e(&t.speed, Float64::TYPE_NAME, Role::Subscription, input()),
        e(&t.load, Float64::TYPE_NAME, Role::Subscription, input()),
        e(
            &t.comfort,
            RideComfort::TYPE_NAME,
            Role::Publisher,
            output(),
        ),
        e(&t.rms, RideRms::TYPE_NAME, Role::Publisher, output()),
        e(&t.advice, RideAdvice::TYPE_NAME, Role::Publisher, output()),
        e(
            &t.exposure,
            RideExposure::TYPE_NAME,
            Role::Publisher,
            output(),
        ),
        e(&t.modes, RideModes::TYPE_NAME, Role::Publisher, latched()),
        e(
            &t.diagnostics,
            DiagnosticArray::TYPE_NAME,
            Role::Publisher,
            output(),
        ),
        e(&t.imu, Imu::TYPE_NAME, Role::Subscription, imu_input()),
        e(
            &t.measured,
            RideMeasured::TYPE_NAME,
            Role::Publisher,
            output(),
        ),
        e(
            &t.en12299,
            RideComfortEn12299::TYPE_NAME,
            Role::Publisher,
            output(),
        ),
        e(
            &t.bogie_front_imu,
            Imu::TYPE_NAME,
            Role::Subscription,
            imu_input(),
        ),
        e(
            &t.bogie_rear_imu,
            Imu::TYPE_NAME,
            Role::Subscription,
            imu_input(),
        ),
        e(&t.tyres, RideTyres::TYPE_NAME, Role::Publisher, output()),
    ];
    if use_sim_time {
        out.push(e(&t.clock, Clock::TYPE_NAME, Role::Subscription, clock()));
    }
    out
}

/// `reliable`/`best_effort`, `volatile`/`transient_local`, `keep_last N`, for logs and docs.
pub fn describe(q: &QosProfile) -> String {
    let r = match q.reliability {
        Reliability::BestEffort => "best_effort",
        Reliability::Reliable { .. } => "reliable",
    };
    let d = match q.durability {
        Durability::Volatile => "volatile",
        Durability::TransientLocal => "transient_local",
    };
    let h = match q.history {
        History::KeepLast { depth } => format!("keep_last {depth}"),
        History::KeepAll => "keep_all".to_string(),
    };
    format!("{r}, {d}, {h}")
}

/// The bag QoS (rosbag2 `offered_qos_profiles`) of a node QoS profile.
pub fn bag_qos(q: &QosProfile) -> Qos {
    let (history, depth) = match q.history {
        History::KeepLast { depth } => (metadata::History::KeepLast, depth as u32),
        History::KeepAll => (metadata::History::KeepAll, 0),
    };
    Qos {
        history,
        depth,
        reliability: match q.reliability {
            Reliability::BestEffort => metadata::Reliability::BestEffort,
            Reliability::Reliable { .. } => metadata::Reliability::Reliable,
        },
        durability: match q.durability {
            Durability::Volatile => metadata::Durability::Volatile,
            Durability::TransientLocal => metadata::Durability::TransientLocal,
        },
        ..Qos::rmw_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles() {
        assert_eq!(describe(&input()), "best_effort, volatile, keep_last 100");
        assert_eq!(describe(&clock()), "best_effort, volatile, keep_last 1");
        assert_eq!(describe(&output()), "reliable, volatile, keep_last 10");
        assert_eq!(
            describe(&latched()),
            "reliable, transient_local, keep_last 1"
        );
        assert_eq!(describe(&demo_feed()), "reliable, volatile, keep_last 10");
    }

    #[test]
    fn endpoint_list() {
        let t = Topics {
            speed: "/s".into(),
            load: "/l".into(),
            clock: "/clock".into(),
            comfort: "/c".into(),
            rms: "/r".into(),
            modes: "/m".into(),
            diagnostics: "/d".into(),
            advice: "/a".into(),
            exposure: "/e".into(),
            imu: "/i".into(),
            measured: "/me".into(),
            en12299: "/en".into(),
            bogie_front_imu: "/bf".into(),
            bogie_rear_imu: "/br".into(),
            tyres: "/ty".into(),
        };
        assert_eq!(endpoints(&t, false).len(), 14);
        let all = endpoints(&t, true);
        assert_eq!(all.len(), 15);
        for (topic, type_name) in [
            ("/a", "ride_msgs/msg/RideAdvice"),
            ("/e", "ride_msgs/msg/RideExposure"),
            ("/me", "ride_msgs/msg/RideMeasured"),
            ("/en", "ride_msgs/msg/RideComfortEn12299"),
            ("/ty", "ride_msgs/msg/RideTyres"),
        ] {
            assert!(all.iter().any(|e| e.topic == topic
                && e.type_name == type_name
                && e.qos == output()
                && e.role == Role::Publisher));
        }
        for topic in ["/i", "/bf", "/br"] {
            assert!(all.iter().any(|e| e.topic == topic
                && e.type_name == "sensor_msgs/msg/Imu"
                && e.qos == imu_input()
                && e.role == Role::Subscription));
        }
        assert!(all
            .iter()
            .any(|e| e.topic == "/clock" && e.type_name == "rosgraph_msgs/msg/Clock"));
        assert!(all
            .iter()
            .any(|e| e.topic == "/m" && e.qos == latched() && e.role == Role::Publisher));
    }
}
