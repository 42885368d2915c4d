//! The node's tyre estimate: every speed sample and every IMU sample (floor and bogies) into
//! one [`OrderTracker`], and every `tyres.period_s` of IMU stamps a [`tyres::estimate`] against
//! the node's model, published as `RideTyres`.
//!
//! How it fits: beside [`super::measured::MeasuredSide`] and [`super::en12299::En12299Side`],
//! on the same IMU messages and the same rules: a sample whose stamp is not finite, repeats the
//! site's last accepted stamp or comes before it is dropped and counted
//! ([`DropReason`], the floor meter's), and an absent axis ([`sample_of`]'s rule) or a
//! non-finite value is NaN to the tracker (that channel gives no value for the revolution; a
//! non-finite value is counted too). The tracker takes the vertical specific force, the roll
//! rate and the model's pitch rate (nose-up: −`angular_velocity.y`, REP 103).
//!
//! Time: the tracker runs on the IMUs' stamps. A speed message has no stamp, so it is placed on
//! that clock at its arrival: the latest accepted IMU stamp plus the time since that sample
//! arrived. A speed before any IMU sample is not tracked. The model load at a revolution is the
//! model load in force at its middle (the load changes the engine accepted, on the same clock).
//! Method and limits: docs/tyres.md.

use std::collections::VecDeque;
use std::time::Instant;

use ros2_client::builtin_interfaces::Time;

use crate::engine::measured::{model_channels, sample_of};
use crate::evaluate::Evaluator;
use crate::meter::stream::DropReason;
use crate::model::N_WHEEL;
use crate::msg::{Header, Imu, RideTyre, RideTyres};
use crate::node_config::settings::TyresSettings;
use crate::orders::{OrderTracker, SpeedSample};
use crate::response::ImuSite;
use crate::tyres::{self, SiteRevolutions, TyreReport, TyreSettings};

/// Revolutions kept (on the site with the most) before the first estimate: 200 revolutions
/// resolve relative radius differences of 0.5 %, the middle of the tyres' spread.
pub const MIN_REVOLUTIONS: usize = 200;
/// Most load changes remembered (older ones than the oldest kept revolution are dropped
/// first).
const MAX_LOADS: usize = 10_000;

/// What the intake did with one IMU message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Intake {
    /// Tracked (`bad_values`: channels present but not finite, NaN to the tracker).
    Accepted { bad_values: u32 },
    /// Dropped whole and counted; `first_in_burst` on the first of consecutive drops.
    Dropped {
        reason: DropReason,
        first_in_burst: bool,
    },
}

/// One site's intake counts and last accepted stamp.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SiteCounts {
    /// Messages tracked.
    pub accepted: u64,
    /// Messages dropped (stamp rules).
    pub dropped: u64,
    /// Channel values present but not finite.
    pub bad_values: u64,
    last_stamp_s: Option<f64>,
    in_burst: bool,
}

/// The tracker, the intake of each site, the loads and the latest estimate.
pub struct TyreSide {
    settings: TyresSettings,
    estimator: TyreSettings,
    tracker: OrderTracker,
    counts: [SiteCounts; 3],
    /// The latest accepted IMU stamp of any site, and when that sample arrived.
    clock: Option<(f64, Instant)>,
    /// (IMU time, model load) from each change on; the first holds from −∞.
    loads: VecDeque<(f64, f64)>,
    next_due_s: Option<f64>,
    latest: Option<TyreReport>,
    error: Option<String>,
    estimates: u64,
}

/// The index of `site` in the tracker.
fn index(site: ImuSite) -> usize {
    match site {
        ImuSite::Floor => 0,
        ImuSite::BogieFront => 1,
        ImuSite::BogieRear => 2,
    }
}

impl TyreSide {
    /// A tracker for the floor and both bogies, with the model's nominal radius and configured
    /// out-of-roundness, starting at `initial_load`.
    pub fn new(settings: TyresSettings, evaluator: &Evaluator, initial_load: f64) -> TyreSide {
        let estimator = TyreSettings {
            flag_ratio: settings.flag_ratio,
            ..TyreSettings::for_model(evaluator)
        };
        let tracker = OrderTracker::new(
            estimator.tracker(settings.span_s, settings.min_speed_m_per_s),
            ImuSite::ALL.len(),
        );
        TyreSide {
            estimator,
            settings,
            tracker,
            counts: [SiteCounts::default(); 3],
            clock: None,
            loads: VecDeque::from([(f64::NEG_INFINITY, initial_load)]),
            next_due_s: None,
            latest: None,
            error: None,
            estimates: 0,
        }
    }

    /// The IMU clock at `now`: the latest accepted stamp plus the time since it arrived.
    fn imu_time_at(&self, now: Instant) -> Option<f64> {
        self.clock
            .map(|(stamp, at)| stamp + now.saturating_duration_since(at).as_secs_f64())
    }

    /// An accepted speed (m/s) that arrived at `now`.
    pub fn on_speed(&mut self, speed_m_per_s: f64, now: Instant) {
        if let Some(time_s) = self.imu_time_at(now) {
            self.tracker.push_speed(SpeedSample {
                time_s,
                speed_m_per_s,
            });
        }
    }

    /// The model load changed to `load` at `now`.
    pub fn on_load(&mut self, load: f64, now: Instant) {
        let t = self.imu_time_at(now).unwrap_or(f64::NEG_INFINITY);
        if self.loads.back().is_some_and(|&(last, _)| t < last) {
            return;
        }
        self.loads.push_back((t, load));
        while self.loads.len() > MAX_LOADS {
            self.loads.pop_front();
        }
    }

    /// One IMU message of `site` that arrived at `now`: what the intake did, and whether an
    /// estimate is due (a period of stamps since the last one).
    pub fn on_imu(&mut self, site: ImuSite, imu: &Imu, now: Instant) -> (Intake, bool) {
        let sample = sample_of(imu);
        let t = sample.stamp_s;
        let counts = &mut self.counts[index(site)];
        let reason = match counts.last_stamp_s {
            _ if !t.is_finite() => Some(DropReason::NonFiniteStamp),
            Some(last) if t == last => Some(DropReason::Duplicate),
            Some(last) if t < last => Some(DropReason::OutOfOrder),
            _ => None,
        };
        if let Some(reason) = reason {
            counts.dropped += 1;
            let first_in_burst = !counts.in_burst;
            counts.in_burst = true;
            let intake = Intake::Dropped {
                reason,
                first_in_burst,
            };
            return (intake, false);
        }
        counts.in_burst = false;
        counts.accepted += 1;
        counts.last_stamp_s = Some(t);
        let values = model_channels(imu);
        let present = [
            sample.vertical_m_per_s2,
            sample.roll_rate_rad_per_s,
            sample.pitch_rate_rad_per_s,
        ];
        let bad = present.iter().flatten().filter(|x| !x.is_finite()).count() as u32;
        counts.bad_values += u64::from(bad);
        self.tracker.push_imu(index(site), t, values);
        if self.clock.is_none_or(|(latest, _)| t > latest) {
            self.clock = Some((t, now));
        }
        let due = *self.next_due_s.get_or_insert(t + self.settings.period_s);
        let estimate = t >= due;
        if estimate {
            self.next_due_s = Some(t + self.settings.period_s);
        }
        (Intake::Accepted { bad_values: bad }, estimate)
    }

    /// The most revolutions kept on one site.
    pub fn revolutions(&self) -> usize {
        ImuSite::ALL
            .iter()
            .map(|&s| self.tracker.revolutions(index(s)).count())
            .max()
            .unwrap_or(0)
    }

    /// The estimate from the sites that have revolutions, with `evaluator`'s model, as a
    /// message stamped with the latest IMU stamp; `None` while fewer than
    /// [`MIN_REVOLUTIONS`] are kept. An error is kept for the diagnostics (the previous
    /// estimate stays the latest).
    pub fn estimate(&mut self, evaluator: &mut Evaluator, frame_id: &str) -> Option<RideTyres> {
        if self.revolutions() < MIN_REVOLUTIONS {
            return None;
        }
        let sites: Vec<ImuSite> = ImuSite::ALL
            .into_iter()
            .filter(|&s| self.tracker.revolutions(index(s)).next().is_some())
            .collect();
        let revolutions: Vec<SiteRevolutions> = sites
            .iter()
            .map(|&s| SiteRevolutions {
                site: s,
                revolutions: self.tracker.revolutions(index(s)).cloned().collect(),
            })
            .collect();
        self.forget_loads_before(&revolutions);
        let loads = &self.loads;
        let load_at = |t: f64| {
            loads
                .iter()
                .rev()
                .find(|&&(from, _)| from <= t)
                .or(loads.front())
                .map_or(0.0, |&(_, load)| load)
        };
        match tyres::estimate(&revolutions, &load_at, evaluator, &self.estimator) {
            Ok(report) => {
                self.estimates += 1;
                self.error = None;
                let stamp_s = self.clock.map_or(0.0, |(t, _)| t);
                let msg = message(&report, &sites, &self.estimator, stamp_s, frame_id);
                self.latest = Some(report);
                Some(msg)
            }
            Err(e) => {
                self.error = Some(e.to_string());
                None
            }
        }
    }

    /// Drops the load changes superseded before the oldest revolution kept.
    fn forget_loads_before(&mut self, sites: &[SiteRevolutions]) {
        let oldest = sites
            .iter()
            .filter_map(|s| s.revolutions.first().map(|r| r.mid_time_s))
            .fold(f64::INFINITY, f64::min);
        while self.loads.len() > 1 && self.loads[1].0 <= oldest {
            self.loads.pop_front();
        }
    }

    /// The latest estimate.
    pub fn latest(&self) -> Option<&TyreReport> {
        self.latest.as_ref()
    }

    /// The latest estimate's failure (cleared by the next estimate that works).
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Estimates made.
    pub fn estimates(&self) -> u64 {
        self.estimates
    }

    /// Whether any IMU message reached the intake (accepted or dropped).
    pub fn has_samples(&self) -> bool {
        self.counts.iter().any(|c| c.accepted + c.dropped > 0)
    }

    /// The intake counts of `site`.
    pub fn counts(&self, site: ImuSite) -> SiteCounts {
        self.counts[index(site)]
    }

    /// The flagged tyres of the latest estimate, as the diagnostics say them.
    pub fn flagged_text(&self) -> Option<String> {
        let report = self.latest.as_ref()?;
        let texts: Vec<String> = report
            .tyres
            .iter()
            .filter(|t| t.flagged)
            .filter_map(|t| {
                let ratio = t.ratio[1]?;
                Some(format!(
                    "{} out of round: {ratio:.1}× its configured out-of-roundness",
                    t.position
                ))
            })
            .collect();
        (!texts.is_empty()).then(|| texts.join("; "))
    }
}

/// A value or NaN.
fn or_nan(x: Option<f64>) -> f64 {
    x.unwrap_or(f64::NAN)
}

fn time_of(stamp_s: f64) -> Time {
    Time::from_nanos((stamp_s * 1e9).round() as i64)
}

/// The estimate as a `RideTyres`.
fn message(
    report: &TyreReport,
    sites: &[ImuSite],
    settings: &TyreSettings,
    stamp_s: f64,
    frame_id: &str,
) -> RideTyres {
    let count = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
    let tyres = report
        .tyres
        .iter()
        .enumerate()
        .take(N_WHEEL)
        .map(|(p, t)| {
            let line = t
                .line
                .and_then(|l| report.lines.get(l).map(|found| (l, found)));
            let sigma_m =
                |h: usize| t.ratio_sigma[h].map(|s| s * settings.nominal_harmonic_m[h][p]);
            let (h1, h2) = (0, 1);
            RideTyre {
                position: t.position.clone(),
                seen: line.is_some(),
                relative_radius: or_nan(t.relative_radius_m),
                relative_radius_sigma: or_nan(t.relative_radius_sigma_m),
                harmonic1_amplitude: or_nan(t.harmonic_m[h1]),
                harmonic1_amplitude_sigma: or_nan(sigma_m(h1)),
                harmonic2_amplitude: or_nan(t.harmonic_m[h2]),
                harmonic2_amplitude_sigma: or_nan(sigma_m(h2)),
                harmonic1_ratio: or_nan(t.ratio[h1]),
                harmonic1_ratio_sigma: or_nan(t.ratio_sigma[h1]),
                harmonic2_ratio: or_nan(t.ratio[h2]),
                harmonic2_ratio_sigma: or_nan(t.ratio_sigma[h2]),
                flagged: t.flagged,
                line: line.map_or(-1, |(l, _)| i32::try_from(l).unwrap_or(i32::MAX)),
                line_shared: line.is_some_and(|(_, f)| f.tyres.len() > 1),
                line_separable: line.is_some_and(|(_, f)| f.separable),
            }
        })
        .collect();
    RideTyres {
        header: Header {
            stamp: time_of(stamp_s),
            frame_id: frame_id.to_string(),
        },
        revolutions: count(report.revolutions),
        pieces: count(report.pieces),
        resolution: report.resolution,
        sites: sites.iter().map(|s| s.name().to_string()).collect(),
        line_count: count(report.lines.len()),
        tyres,
        worst_tyre: report
            .worst_tyre
            .map_or(-1, |p| i32::try_from(p).unwrap_or(i32::MAX)),
    }
}
