//! The `--demo` feed: a speed/load profile (a run between two stations) that the node
//! publishes to its own input topics, so a newcomer without a telemetry graph sees the whole
//! DDS path work.
//!
//! How it fits: the node loads a [`Profile`] (the bundled `config/demo_profile.csv`, or the
//! `demo_profile` parameter), and a [`Player`] maps elapsed wall time to profile time (scaled to
//! `demo_duration_s` if given, looping if `demo_loop`). At `demo_rate_hz` the node publishes the
//! speed; it publishes the load when it changes and once a second (so a late match still gets
//! it). The values are not validated here: a profile with bad values is a test of the node's
//! input checks.
//!
//! The demo also publishes a synthetic measured IMU ([`synthetic_imu`]): one record of the
//! profile as played (wall time, looping with it), made at start-up from the node's model by
//! [`crate::synthetic`] at [`DEMO_IMU_RATE_HZ`], so predicted and measured can be seen side by
//! side. The profile is sampled every [`PROFILE_STEP_S`] of wall time and cut into stretches of
//! [`DEMO_IMU_SEGMENT_S`] (`History::from_series`): an acceleration is a staircase of 5 s steps.
//!
//! CSV layout: a header `time_s,speed_m_per_s,load_fraction`, `#` comment lines, then rows with
//! strictly increasing times. Speed is interpolated linearly between rows; load is a step (the
//! value of the last row at or before the time), as passengers board at a station.

use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::evaluate::{Evaluator, OperatingPoint};
use crate::params::Config;
use crate::synthetic::{generate, History, Record, SynthError, SynthSpec, TimedPoint};

/// Sample rate of the demo's synthetic IMU (Hz).
pub const DEMO_IMU_RATE_HZ: f64 = 200.0;
/// Stretch length of the demo's synthetic record (s of wall time).
pub const DEMO_IMU_SEGMENT_S: f64 = 5.0;
/// Step at which the profile is sampled for the record's history (s of wall time).
pub const PROFILE_STEP_S: f64 = 0.5;

/// The bundled profile (accelerate 0 → 70 km/h, cruise, brake, stop, load change).
pub const BUNDLED_PROFILE: &str = include_str!("../../config/demo_profile.csv");

/// Errors reading a profile.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    /// The file cannot be read.
    #[error("demo profile {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The CSV is malformed.
    #[error("demo profile {origin}: {reason}")]
    Format {
        /// File or "bundled".
        origin: String,
        /// What is wrong.
        reason: String,
    },
}

/// One profile row.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
pub struct Row {
    /// Profile time, s.
    pub time_s: f64,
    /// Speed, m/s.
    pub speed_m_per_s: f64,
    /// Load fraction.
    pub load_fraction: f64,
}

/// A speed/load profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    rows: Vec<Row>,
}

impl Profile {
    /// The bundled profile.
    pub fn bundled() -> Result<Profile, DemoError> {
        Profile::parse(BUNDLED_PROFILE, "bundled config/demo_profile.csv")
    }

    /// Reads a CSV file.
    pub fn load(path: &Path) -> Result<Profile, DemoError> {
        let max = crate::limits::read::MAX_DEMO_PROFILE_BYTES;
        let text = crate::limits::read::read_text(path, max).map_err(|source| DemoError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Profile::parse(&text, &path.display().to_string())
    }

    /// Parses CSV text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Profile, DemoError> {
        let bad = |reason: String| DemoError::Format {
            origin: origin.to_string(),
            reason,
        };
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let mut rows: Vec<Row> = Vec::new();
        for (i, record) in reader.deserialize::<Row>().enumerate() {
            let row = record.map_err(|e| bad(format!("row {}: {e}", i + 1)))?;
            let ok = row.time_s.is_finite() && rows.last().is_none_or(|p| row.time_s > p.time_s);
            if !ok {
                return Err(bad(format!(
                    "row {}: time_s {} must be finite and greater than the previous one",
                    i + 1,
                    row.time_s
                )));
            }
            rows.push(row);
        }
        if rows.len() < 2 {
            return Err(bad(format!("needs at least 2 rows, has {}", rows.len())));
        }
        Ok(Profile { rows })
    }

    /// The rows.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// Time from the first row to the last, s.
    pub fn duration_s(&self) -> f64 {
        match (self.rows.first(), self.rows.last()) {
            (Some(a), Some(b)) => b.time_s - a.time_s,
            _ => 0.0,
        }
    }

    /// Speed (interpolated) and load (stepwise) at profile time `t` (clamped to the ends).
    pub fn sample(&self, t: f64) -> (f64, f64) {
        let i = self.rows.partition_point(|r| r.time_s <= t);
        match (
            i.checked_sub(1).and_then(|k| self.rows.get(k)),
            self.rows.get(i),
        ) {
            (Some(a), Some(b)) => {
                let w = (t - a.time_s) / (b.time_s - a.time_s);
                let v = a.speed_m_per_s + w * (b.speed_m_per_s - a.speed_m_per_s);
                (v, a.load_fraction)
            }
            (Some(a), None) => (a.speed_m_per_s, a.load_fraction),
            (None, Some(b)) => (b.speed_m_per_s, b.load_fraction),
            (None, None) => (0.0, 0.0),
        }
    }
}

/// Plays a profile against elapsed wall time.
#[derive(Debug, Clone, PartialEq)]
pub struct Player {
    profile: Profile,
    scale: f64,
    repeat: bool,
}

impl Player {
    /// Plays `profile` in `duration` (`None`: real time), looping if `repeat`.
    pub fn new(profile: Profile, duration: Option<Duration>, repeat: bool) -> Player {
        let length = profile.duration_s();
        let scale = match duration {
            Some(d) if d.as_secs_f64() > 0.0 => length / d.as_secs_f64(),
            _ => 1.0,
        };
        Player {
            profile,
            scale,
            repeat,
        }
    }

    /// Profile seconds per wall second.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The profile.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Speed and load after `elapsed` wall time; `None` once a non-looping profile ended.
    pub fn sample(&self, elapsed: Duration) -> Option<(f64, f64)> {
        let length = self.profile.duration_s();
        let mut t = elapsed.as_secs_f64() * self.scale;
        if t > length {
            if !self.repeat {
                return None;
            }
            t %= length;
        }
        let start = self.profile.rows.first().map_or(0.0, |r| r.time_s);
        Some(self.profile.sample(start + t))
    }
}

impl Player {
    /// The profile as played, in wall time: stretches of [`DEMO_IMU_SEGMENT_S`] at the mean
    /// speed of the profile sampled every [`PROFILE_STEP_S`].
    pub fn history(&self) -> Result<History, SynthError> {
        let wall_s = self.profile.duration_s() / self.scale;
        let start = self.profile.rows.first().map_or(0.0, |r| r.time_s);
        let steps = (wall_s / PROFILE_STEP_S).ceil() as usize;
        let points: Vec<TimedPoint> = (0..=steps)
            .map(|i| {
                let time_s = (i as f64 * PROFILE_STEP_S).min(wall_s);
                let (speed_m_per_s, load_fraction) =
                    self.profile.sample(start + time_s * self.scale);
                TimedPoint {
                    time_s,
                    operating_point: OperatingPoint {
                        speed_m_per_s,
                        load_fraction,
                    },
                }
            })
            .collect();
        History::from_series(&points, wall_s, DEMO_IMU_SEGMENT_S)
    }
}

/// The demo's synthetic IMU record of `player`'s profile with the model of `config` (seed 0).
pub fn synthetic_imu(player: &Player, config: &Config) -> Result<Record, SynthError> {
    let history = player.history()?;
    let mut evaluator = Evaluator::new(config.clone())?;
    let spec = SynthSpec {
        rate_hz: DEMO_IMU_RATE_HZ,
        ..SynthSpec::default()
    };
    generate(&mut evaluator, &history, &spec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_profile_is_a_station_run() {
        let p = Profile::bundled().expect("bundled profile");
        let rows = p.rows();
        assert_eq!(rows[0].speed_m_per_s, 0.0);
        let vmax = rows.iter().map(|r| r.speed_m_per_s).fold(0.0, f64::max);
        assert!(
            (vmax * crate::units::KMH_PER_M_PER_S - 70.0).abs() < 0.1,
            "top speed {vmax} m/s"
        );
        assert_eq!(rows.last().map(|r| r.speed_m_per_s), Some(0.0));
        let loads: Vec<f64> = rows.iter().map(|r| r.load_fraction).collect();
        assert!(loads.windows(2).any(|w| w[0] != w[1]), "a load change");
        // The load changes only while stopped.
        for w in rows.windows(2) {
            if w[0].load_fraction != w[1].load_fraction {
                assert_eq!(w[1].speed_m_per_s, 0.0);
            }
        }
        // Every value is valid for the MR-73 configuration.
        let e = crate::evaluate::Evaluator::new(crate::params::Config::mr73()).expect("ev");
        for r in rows {
            let op = crate::evaluate::OperatingPoint {
                speed_m_per_s: r.speed_m_per_s,
                load_fraction: r.load_fraction,
            };
            assert!(e.check(op).is_ok(), "{r:?}");
        }
    }

    #[test]
    fn sampling_interpolates_speed_and_steps_load() {
        let p = Profile::parse(
            "# comment\ntime_s,speed_m_per_s,load_fraction\n0,0,0.5\n10,10,0.5\n20,10,0.9\n",
            "test",
        )
        .expect("parse");
        assert_eq!(p.duration_s(), 20.0);
        assert_eq!(p.sample(-1.0), (0.0, 0.5));
        assert_eq!(p.sample(5.0), (5.0, 0.5));
        assert_eq!(p.sample(15.0), (10.0, 0.5));
        assert_eq!(p.sample(20.0), (10.0, 0.9));
        assert_eq!(p.sample(99.0), (10.0, 0.9));
        let fast = Player::new(p.clone(), Some(Duration::from_secs(2)), true);
        assert_eq!(fast.scale(), 10.0);
        assert_eq!(fast.sample(Duration::from_millis(500)), Some((5.0, 0.5)));
        assert_eq!(fast.sample(Duration::from_millis(2500)), Some((5.0, 0.5)));
        let once = Player::new(p, None, false);
        assert_eq!(once.sample(Duration::from_secs(21)), None);
        assert_eq!(once.sample(Duration::from_secs(5)), Some((5.0, 0.5)));
    }

    #[test]
    fn bad_values_pass_through_bad_layout_does_not() {
        let p = Profile::parse(
            "time_s,speed_m_per_s,load_fraction\n0,NaN,2\n1,-3,0.5\n",
            "t",
        )
        .expect("values are not checked here");
        assert!(p.sample(0.0).0.is_nan());
        for (text, want) in [
            ("time_s,speed_m_per_s,load_fraction\n0,1,1\n", "at least 2"),
            (
                "time_s,speed_m_per_s,load_fraction\n0,1,1\n0,2,1\n",
                "greater",
            ),
            (
                "time_s,speed_m_per_s,load_fraction\nNaN,1,1\n1,2,1\n",
                "finite",
            ),
            (
                "time_s,speed_m_per_s,load_fraction\n0,x,1\n1,2,1\n",
                "row 1",
            ),
            ("a,b\n0,1\n1,2\n", "row 1"),
        ] {
            let e = Profile::parse(text, "t").expect_err(text).to_string();
            assert!(e.contains(want), "{text:?}: {e}");
        }
        assert!(Profile::load(Path::new("/nonexistent/p.csv"))
            .expect_err("missing")
            .to_string()
            .contains("/nonexistent/p.csv"));
    }

    #[test]
    fn the_bundled_profile_gives_a_synthetic_record_of_its_length() {
        let player = Player::new(Profile::bundled().expect("profile"), None, true);
        let record = synthetic_imu(&player, &Config::mr73()).expect("record");
        let want = (player.profile().duration_s() * DEMO_IMU_RATE_HZ).round() as usize;
        assert_eq!(record.len(), want);
        // Standing for the first 6 s: the first 5 s stretch is gravity alone (no track part
        // at v = 0, no wheel lines), exactly.
        let g = crate::synthetic::STANDARD_GRAVITY_M_PER_S2;
        let first = (DEMO_IMU_SEGMENT_S * DEMO_IMU_RATE_HZ) as usize;
        assert!(record.vertical_m_per_s2[..first].iter().all(|&a| a == g));
        assert!(record.vertical_m_per_s2[first..].iter().any(|&a| a != g));
    }
}
