//! The fleet link: every car's ride outputs reach a control centre over Zenoh.
//!
//! How it fits: the node keeps its ROS 2 graph on local DDS and also puts its outputs on
//! Zenoh-native keys, one car per `metro/<line>/<car_id>` prefix ([`keys`]), each sample with
//! rmw_zenoh's 33-byte attachment ([`attachment`]). The payloads are the messages' CDR exactly
//! as on DDS and in a bag, so the control centre decodes them with the [`msg`](crate::msg)
//! types and records them with the bag writer. The wire layout is in `docs/fleet.md`.
//!
//! The car side: [`sink`] takes the engine's messages, [`queue`] holds them without ever
//! making the engine wait, [`car`] puts them on the car's Zenoh session, configured by
//! [`session`].

pub mod attachment;
pub mod car;
pub mod keys;
pub mod queue;
pub mod session;
pub mod sink;
