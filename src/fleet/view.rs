//! What the centre's loop shares with the fleet page: the state and the latest summary, and the
//! one wall clock both stamp with.
//!
//! How it fits: [`super::centre`]'s loop owns the updates; [`super::web`] only reads.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::{SystemTime, UNIX_EPOCH};

use tokio::sync::watch;

use super::state::Fleet;
use crate::msg::FleetSummary;

/// What the HTTP side reads: the fleet state and the latest summary.
pub struct View {
    /// The state (the loop holds the lock only while it applies one event).
    pub fleet: Mutex<Fleet>,
    /// The latest summary; the page's event stream follows it.
    pub summary: watch::Receiver<Arc<FleetSummary>>,
}

impl View {
    /// The state, even after a panic elsewhere held the lock (it is only ever updated whole).
    pub fn fleet(&self) -> std::sync::MutexGuard<'_, Fleet> {
        self.fleet.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The wall clock, ns since the UNIX epoch.
pub fn now_ns() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
}
