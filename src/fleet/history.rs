//! One car's weighted rms over the last hour, in bounded memory: the control centre's plot.
//!
//! How it fits: [`state`](super::state) feeds every received `RideComfort`'s governing
//! weighted rms into its car's [`RmsHistory`]; the fleet page draws
//! [`RmsHistory::points`]. A car publishes at any rate (1 Hz, 10 Hz, more), so the samples
//! are pooled into [`BUCKET`]-long buckets by receive time, each the energy mean
//! (√ of the mean square, as ISO 2631-1 averages) and the maximum of its samples: at most
//! [`MAX_BUCKETS`] buckets per car whatever the rate, 400 cars × 361 × 40 bytes ≈ 6 MB.

use std::collections::VecDeque;
use std::time::Duration;

use serde::Serialize;

/// How far back the history reaches.
pub const SPAN: Duration = Duration::from_secs(3600);

/// The time one bucket pools.
pub const BUCKET: Duration = Duration::from_secs(10);

/// The most buckets a history holds: the span, plus the bucket being filled.
pub const MAX_BUCKETS: usize = (SPAN.as_secs() / BUCKET.as_secs()) as usize + 1;

const NS_PER_S: f64 = 1e9;

/// One plotted point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HistoryPoint {
    /// Receive time of the bucket's last sample, s since the UNIX epoch.
    pub t: f64,
    /// Energy mean of the bucket's weighted rms values, m/s².
    pub a_w: f64,
    /// The highest of them, m/s².
    pub a_w_max: f64,
    /// How many samples the bucket pools.
    pub samples: u32,
}

#[derive(Debug, Clone, Copy)]
struct Bucket {
    /// The bucket's index, receive time / [`BUCKET`].
    index: i64,
    last_ns: i64,
    sum_squares: f64,
    max: f64,
    samples: u32,
}

impl Bucket {
    fn point(&self) -> HistoryPoint {
        HistoryPoint {
            t: self.last_ns as f64 / NS_PER_S,
            a_w: (self.sum_squares / f64::from(self.samples)).sqrt(),
            a_w_max: self.max,
            samples: self.samples,
        }
    }
}

/// One car's pooled weighted rms values, oldest first.
#[derive(Debug, Clone, Default)]
pub struct RmsHistory {
    buckets: VecDeque<Bucket>,
}

impl RmsHistory {
    /// Adds a weighted rms value `a_w` (m/s²) received at `received_ns` (ns since the epoch).
    /// Non-finite or negative values are not rms values and are left out; a value received
    /// before the newest bucket (a clock step back) joins the newest bucket.
    pub fn push(&mut self, received_ns: i64, a_w: f64) {
        if !(a_w >= 0.0) || !a_w.is_finite() {
            return;
        }
        let index = received_ns.div_euclid(bucket_ns());
        match self.buckets.back_mut() {
            Some(last) if last.index >= index => {
                last.last_ns = last.last_ns.max(received_ns);
                last.sum_squares += a_w * a_w;
                last.max = last.max.max(a_w);
                last.samples += 1;
            }
            _ => self.buckets.push_back(Bucket {
                index,
                last_ns: received_ns,
                sum_squares: a_w * a_w,
                max: a_w,
                samples: 1,
            }),
        }
        self.forget_before(received_ns);
    }

    /// The points of the hour before `now_ns`, oldest first.
    pub fn points(&self, now_ns: i64) -> Vec<HistoryPoint> {
        let oldest = oldest_index(now_ns);
        self.buckets
            .iter()
            .filter(|b| b.index >= oldest)
            .map(Bucket::point)
            .collect()
    }

    /// Buckets held (at most [`MAX_BUCKETS`]).
    pub fn len(&self) -> usize {
        self.buckets.len()
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.buckets.is_empty()
    }

    fn forget_before(&mut self, now_ns: i64) {
        let oldest = oldest_index(now_ns);
        while self.buckets.front().is_some_and(|b| b.index < oldest)
            || self.buckets.len() > MAX_BUCKETS
        {
            self.buckets.pop_front();
        }
    }
}

fn bucket_ns() -> i64 {
    BUCKET.as_nanos() as i64
}

fn oldest_index(now_ns: i64) -> i64 {
    (now_ns - SPAN.as_nanos() as i64).div_euclid(bucket_ns())
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: i64 = 1_000_000_000;
    const T0: i64 = 1_766_000_000 * S;

    #[test]
    fn a_bucket_is_the_energy_mean_and_the_maximum() {
        let mut h = RmsHistory::default();
        // 0.3 and 0.4 m/s² in one 10 s bucket: energy mean √((0.09 + 0.16) / 2).
        h.push(T0 + S, 0.3);
        h.push(T0 + 2 * S, 0.4);
        let points = h.points(T0 + 3 * S);
        assert_eq!(points.len(), 1);
        assert!(
            (points[0].a_w - (0.125f64).sqrt()).abs() < 1e-15,
            "{}",
            points[0].a_w
        );
        assert_eq!(points[0].a_w_max, 0.4);
        assert_eq!(points[0].samples, 2);
        assert!((points[0].t - (T0 + 2 * S) as f64 / 1e9).abs() < 1e-6);
    }

    #[test]
    fn memory_stays_bounded_and_old_buckets_go() {
        let mut h = RmsHistory::default();
        // Two hours at 10 Hz: 72 000 samples, at most an hour of 10 s buckets kept.
        for i in 0..72_000 {
            h.push(T0 + i * S / 10, 0.5);
        }
        assert!(h.len() <= MAX_BUCKETS, "{}", h.len());
        let now = T0 + 7_200 * S;
        let points = h.points(now);
        assert!(points.len() >= MAX_BUCKETS - 2, "{}", points.len());
        let first = points.first().map(|p| p.t).unwrap_or(f64::NAN);
        assert!(first >= (now - 3_600 * S) as f64 / 1e9 - 10.0, "{first}");
        // Long after the last sample, nothing of it is within the hour.
        assert!(h.points(now + 3_700 * S).is_empty());
    }

    #[test]
    fn values_that_are_not_rms_are_left_out() {
        let mut h = RmsHistory::default();
        for bad in [f64::NAN, f64::INFINITY, -0.1] {
            h.push(T0, bad);
        }
        assert!(h.is_empty());
    }
}
