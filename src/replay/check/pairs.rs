//! The pairing both IMU-derived checks share: the messages the bag recorded on one output topic
//! against the ones a fresh meter recomputes from the recorded IMU, by position, with a count
//! check that names how many IMU messages the recomputation saw.

use super::{CheckReport, Compare};

/// Recorded and recomputed messages of one topic, in bag order.
pub(super) struct Pairs<T> {
    imu_count: usize,
    recomputed: Vec<T>,
    recorded: Vec<(u64, T)>,
}

impl<T> Pairs<T> {
    pub(super) fn new() -> Pairs<T> {
        Pairs {
            imu_count: 0,
            recomputed: Vec::new(),
            recorded: Vec::new(),
        }
    }

    /// One IMU message went through the meter and gave `recomputed`.
    pub(super) fn imu(&mut self, recomputed: impl IntoIterator<Item = T>) {
        self.imu_count += 1;
        self.recomputed.extend(recomputed);
    }

    /// One recorded message, logged at `log_time_ns`.
    pub(super) fn recorded_at(&mut self, log_time_ns: u64, msg: T) {
        self.recorded.push((log_time_ns, msg));
    }

    /// Recorded messages so far.
    pub(super) fn recorded(&self) -> usize {
        self.recorded.len()
    }

    /// Checks the counts (as `{noun}_count`, e.g. `window_count`) and calls `each` with the
    /// comparison of the `i`-th recorded message, the message and its recomputed twin, if any.
    pub(super) fn finish(
        &self,
        report: &mut CheckReport,
        tolerance: f64,
        keep: usize,
        topic: &str,
        noun: &str,
        mut each: impl FnMut(&mut Compare<'_>, &T, Option<&T>),
    ) {
        let Some(&(t0, _)) = self.recorded.first() else {
            return;
        };
        if self.recorded.len() != self.recomputed.len() {
            open(report, tolerance, keep, topic, 0, t0).text(
                &format!("{noun}_count"),
                self.recorded.len().to_string(),
                format!(
                    "{} {noun}s from {} IMU messages",
                    self.recomputed.len(),
                    self.imu_count
                ),
            );
        }
        for (i, (t, rec)) in self.recorded.iter().enumerate() {
            let mut c = open(report, tolerance, keep, topic, i, *t);
            each(&mut c, rec, self.recomputed.get(i));
        }
    }
}

/// The comparison of the `i`-th message on `topic`.
fn open<'r>(
    report: &'r mut CheckReport,
    tolerance: f64,
    keep: usize,
    topic: &str,
    i: usize,
    log_time_ns: u64,
) -> Compare<'r> {
    Compare {
        report,
        tolerance,
        keep,
        prefix: format!("{topic}[{i}]"),
        log_time_ns,
    }
}
