//! A synthetic record through the order tracker as the car's IMUs and speed feed would give
//! it (the record's own speed samples, every IMU sample in its model axes): how the accuracy
//! script, the benchmark and the tests estimate the tyres of a record.

use super::SiteRevolutions;
use crate::orders::{OrderTracker, SpeedSample, TrackerConfig};
use crate::response::ImuSite;
use crate::synthetic::Record;

/// The kept revolutions of each of `sites` (a bogie site the record lacks gives none).
pub fn track_record(
    record: &Record,
    sites: &[ImuSite],
    config: TrackerConfig,
) -> Vec<SiteRevolutions> {
    let mut tracker = OrderTracker::new(config, sites.len());
    let mut inputs = record.inputs.iter().peekable();
    for i in 0..record.len() {
        let t = record.time_s(i);
        while let Some(p) = inputs.next_if(|p| p.time_s <= t) {
            tracker.push_speed(SpeedSample {
                time_s: p.time_s,
                speed_m_per_s: p.operating_point.speed_m_per_s,
            });
        }
        for (k, &site) in sites.iter().enumerate() {
            if let Some(values) = record.imu_values(site, i) {
                tracker.push_imu(k, t, values);
            }
        }
    }
    sites
        .iter()
        .enumerate()
        .map(|(k, &site)| SiteRevolutions {
            site,
            revolutions: tracker.revolutions(k).cloned().collect(),
        })
        .collect()
}
