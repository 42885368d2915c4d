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
//!
//! Security: with a keystore the link is mutual TLS ([`tls`]) and each side enforces Zenoh
//! access-control rules ([`acl`]): a car publishes under its own prefix only, the centre sends
//! a car no sample, reply or token (only declarations and queries, to read its cache).
//!
//! The control centre (`metro_ride fleet`): [`centre`] runs the embedded router and the loop,
//! [`received`] decodes a sample into a [`message`], [`checks`] bounds every field a car sends, [`state`] is the
//! fleet state and summary without I/O (with
//! [`history`], a car's last hour of weighted rms), [`recording`] the `--record` bag and
//! [`web`] the fleet page and JSON API, reading the shared [`view`]. [`zenoh_error`] words
//! Zenoh's errors for the operator, on both sides.

pub mod acl;
pub mod attachment;
pub mod car;
pub mod centre;
pub mod checks;
pub mod history;
pub mod keys;
pub mod message;
pub mod queue;
pub mod received;
pub mod recording;
pub mod session;
pub mod sink;
pub mod state;
pub mod tls;
pub mod view;
pub mod web;
pub mod zenoh_error;
