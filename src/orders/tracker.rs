//! The order tracker: each IMU channel integrated against the nominal wheel's angle, one
//! complex value per revolution and harmonic, kept for the last span of motion.
//!
//! The nominal wheel (the configuration's rolling radius r₀) has turned ρ(t) = D(t)/(2πr₀)
//! revolutions when the car has run D(t) ([`super::odometry`]). For revolution m (ρ ∈ [m, m+1))
//! and harmonic k the tracker keeps
//! y_ckm = ∫ (x_c(ρ) − x̄_cm)·e^{−i2πkρ} dρ,
//! trapezoids between the channel's samples, x̄_cm the channel's mean over the revolution (so
//! gravity and sensor offsets drop out exactly). A tyre whose radius is r_p turns
//! (1 + e_p)·ρ with e_p = r₀/r_p − 1, so its harmonic-k line of complex amplitude c shows in
//! y_ckm as ½·c·e^{i2πk·e_p·m}: a slow rotation from revolution to revolution, which the
//! tyre estimator resolves to ~1/M in e_p over M revolutions. Integrating over whole
//! revolutions also nulls the neighbouring harmonics (sinc zeros at the other integer orders).
//!
//! Rules (docs/tyres.md): a revolution counts when its mean speed is at least
//! [`TrackerConfig::min_speed_m_per_s`] and no channel sample gap inside it exceeds
//! [`MAX_SAMPLE_GAP_REV`]; a channel whose value is absent (NaN) anywhere in a revolution
//! gives no value for it. A speed feed silent for more than [`TrackerConfig::max_speed_gap_s`]
//! ends the phase-continuous *piece*: the angle after it cannot be joined to the angle before,
//! so the next revolutions start a new piece (the estimator treats each piece's phase as its
//! own). Memory: per site, a buffer of the samples since the last speed sample and the kept
//! revolutions, at most the span's worth; no sample allocates (fixed-size channels).

use super::odometry::SpeedSample;
use num_complex::Complex64;
use std::collections::VecDeque;
use std::f64::consts::PI;

/// Channels of an IMU site, in this order: vertical specific force (m/s²), roll rate and pitch
/// rate (rad/s; the model's axes, pitch nose-up).
pub const CHANNELS: usize = 3;
/// One sample of an IMU site's channels (NaN where a channel is absent).
pub type ImuValues = [f64; CHANNELS];

/// The harmonics tracked: the tyre's first two, what the car body and bogies see of a rubber
/// tyre's out-of-roundness.
pub const HARMONICS: [usize; 2] = [1, 2];
/// Number of harmonics tracked.
pub const N_HARMONIC: usize = HARMONICS.len();
/// Largest gap between two samples of a site inside a revolution (revolutions): a quarter of
/// harmonic 2's period would be its Nyquist limit; a tenth keeps the trapezoids accurate.
pub const MAX_SAMPLE_GAP_REV: f64 = 0.1;

/// How to track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerConfig {
    /// r₀, the nominal rolling radius (m).
    pub radius_m: f64,
    /// Slowest mean speed over a revolution that counts (m/s).
    pub min_speed_m_per_s: f64,
    /// Motion kept (s): the revolutions of the last `span_s` of counted motion.
    pub span_s: f64,
    /// Longest silence of the speed feed bridged by a straight line (s).
    pub max_speed_gap_s: f64,
}

/// One counted revolution of one site.
#[derive(Debug, Clone, PartialEq)]
pub struct Revolution {
    /// The piece (phase-continuous stretch) it belongs to, counted from 0.
    pub piece: u32,
    /// m: the nominal wheel's revolution number within its piece.
    pub index: u64,
    /// Time at the revolution's middle (s, the stamps' clock).
    pub mid_time_s: f64,
    /// Its duration (s).
    pub duration_s: f64,
    /// Mean speed over it, 2πr₀/duration (m/s).
    pub speed_m_per_s: f64,
    /// y_ckm per channel c and harmonic ([`HARMONICS`] order); `None` where the channel was
    /// absent in the revolution.
    pub values: [Option<[Complex64; N_HARMONIC]>; CHANNELS],
}

/// One channel's running integrals over the current revolution.
#[derive(Debug, Clone, Copy, Default)]
struct Integrals {
    /// ∫x·e^{−i2πkρ}dρ per harmonic.
    signal: [Complex64; N_HARMONIC],
    /// ∫x dρ.
    mean: f64,
    absent: bool,
}

/// The current revolution of a site.
#[derive(Debug, Clone)]
struct Accumulator {
    start_time_s: f64,
    /// ∫e^{−i2πkρ}dρ per harmonic, and ∫dρ, over the covered part.
    basis: [Complex64; N_HARMONIC],
    covered: f64,
    channels: [Integrals; CHANNELS],
}

impl Accumulator {
    fn new(start_time_s: f64) -> Accumulator {
        Accumulator {
            start_time_s,
            basis: [Complex64::new(0.0, 0.0); N_HARMONIC],
            covered: 0.0,
            channels: [Integrals::default(); CHANNELS],
        }
    }
}

/// A sample waiting for the speed sample after it.
#[derive(Debug, Clone, Copy)]
struct Pending {
    time_s: f64,
    values: ImuValues,
}

/// A sample placed on the angle.
#[derive(Debug, Clone, Copy)]
struct Placed {
    time_s: f64,
    rev: f64,
    values: ImuValues,
}

/// One IMU site's stream.
#[derive(Debug, Clone, Default)]
struct Site {
    pending: Vec<Pending>,
    last: Option<Placed>,
    current: Option<(u64, Accumulator)>,
    kept: VecDeque<Revolution>,
    kept_s: f64,
}

/// The nominal angle: the last speed sample and the revolutions run up to it.
#[derive(Debug, Clone, Copy)]
struct Angle {
    piece: u32,
    at: SpeedSample,
    rev: f64,
}

/// The tracker over any number of IMU sites sharing one speed feed.
#[derive(Debug, Clone)]
pub struct OrderTracker {
    config: TrackerConfig,
    angle: Option<Angle>,
    /// The piece the next usable speed sample starts when there is no angle.
    next_piece: u32,
    sites: Vec<Site>,
}

impl OrderTracker {
    /// A tracker for `sites` IMU sites.
    pub fn new(config: TrackerConfig, sites: usize) -> OrderTracker {
        OrderTracker {
            config,
            angle: None,
            next_piece: 0,
            sites: vec![Site::default(); sites],
        }
    }

    pub fn config(&self) -> &TrackerConfig {
        &self.config
    }

    /// The kept revolutions of `site`, oldest first.
    pub fn revolutions(&self, site: usize) -> impl Iterator<Item = &Revolution> {
        self.sites.get(site).into_iter().flat_map(|s| s.kept.iter())
    }

    /// A speed sample (stamps in time order; one not after the last is ignored, a non-finite or
    /// negative speed ends the piece as a silence would).
    pub fn push_speed(&mut self, sample: SpeedSample) {
        let Some(angle) = self.angle else {
            self.start_piece(sample);
            return;
        };
        let span = sample.time_s - angle.at.time_s;
        if !(span > 0.0) {
            return;
        }
        let usable = sample.speed_m_per_s.is_finite() && sample.speed_m_per_s >= 0.0;
        if !usable || span > self.config.max_speed_gap_s {
            self.start_piece(sample);
            return;
        }
        let to_rev = 1.0 / (2.0 * PI * self.config.radius_m);
        let rev_at = |t: f64| angle.rev + angle.at.distance_to(sample, t) * to_rev;
        for s in 0..self.sites.len() {
            // Pending samples are in time order: those up to this speed sample are placed.
            let ready = self.sites[s]
                .pending
                .partition_point(|p| p.time_s <= sample.time_s);
            for i in 0..ready {
                let p = self.sites[s].pending[i];
                let placed = Placed {
                    rev: rev_at(p.time_s),
                    time_s: p.time_s,
                    values: p.values,
                };
                self.place(s, angle.piece, placed);
            }
            self.sites[s].pending.drain(..ready);
        }
        self.angle = Some(Angle {
            piece: angle.piece,
            at: sample,
            rev: rev_at(sample.time_s),
        });
    }

    /// One sample of `site`'s channels. Samples before the first speed sample, or older than
    /// the last speed sample, have no angle and are dropped.
    pub fn push_imu(&mut self, site: usize, time_s: f64, values: ImuValues) {
        let Some(angle) = self.angle else { return };
        let Some(s) = self.sites.get_mut(site) else {
            return;
        };
        // A sample beyond the bridged silence can never be placed: the next speed sample
        // starts a new piece.
        let placeable =
            time_s >= angle.at.time_s && time_s - angle.at.time_s <= self.config.max_speed_gap_s;
        if !placeable {
            return;
        }
        if s.pending.last().is_some_and(|p| p.time_s >= time_s) {
            return;
        }
        s.pending.push(Pending { time_s, values });
    }

    /// Drops every site's open revolution and starts a new piece at `sample` (or none until a
    /// usable one comes).
    fn start_piece(&mut self, sample: SpeedSample) {
        for s in &mut self.sites {
            s.pending.clear();
            s.last = None;
            s.current = None;
        }
        let usable = sample.speed_m_per_s.is_finite() && sample.speed_m_per_s >= 0.0;
        self.angle = usable.then_some(Angle {
            piece: self.next_piece,
            at: sample,
            rev: 0.0,
        });
        if usable {
            self.next_piece += 1;
        }
    }

    /// Integrates `site` from its last placed sample to `b`, closing each revolution it
    /// completes.
    fn place(&mut self, site: usize, piece: u32, b: Placed) {
        let config = self.config;
        let s = &mut self.sites[site];
        let Some(a) = s.last.take() else {
            s.current = Some((b.rev.floor() as u64, Accumulator::new(b.time_s)));
            s.last = Some(b);
            return;
        };
        if b.rev - a.rev > MAX_SAMPLE_GAP_REV {
            s.current = Some((b.rev.floor() as u64, Accumulator::new(b.time_s)));
            s.last = Some(b);
            return;
        }
        let mut lo = a;
        while lo.rev < b.rev {
            let m = lo.rev.floor();
            let boundary = m + 1.0;
            let hi = if b.rev < boundary {
                b
            } else {
                interpolate(&lo, &b, boundary)
            };
            let index = m as u64;
            if s.current.as_ref().is_none_or(|(i, _)| *i != index) {
                s.current = Some((index, Accumulator::new(lo.time_s)));
            }
            if let Some((_, acc)) = s.current.as_mut() {
                add_segment(acc, &lo, &hi);
            }
            if hi.rev >= boundary {
                if let Some((index, acc)) = s.current.take() {
                    if let Some(r) = close(&config, piece, index, acc, hi.time_s) {
                        keep(s, r, config.span_s);
                    }
                }
                s.current = Some((boundary as u64, Accumulator::new(hi.time_s)));
            }
            lo = hi;
        }
        s.last = Some(b);
    }
}

/// The sample on the straight line from `a` to `b` at angle `rev`.
fn interpolate(a: &Placed, b: &Placed, rev: f64) -> Placed {
    let u = (rev - a.rev) / (b.rev - a.rev);
    Placed {
        time_s: a.time_s + u * (b.time_s - a.time_s),
        rev,
        values: std::array::from_fn(|c| a.values[c] + u * (b.values[c] - a.values[c])),
    }
}

/// Adds the trapezoid from `lo` to `hi` (inside one revolution) to `acc`.
fn add_segment(acc: &mut Accumulator, lo: &Placed, hi: &Placed) {
    let width = hi.rev - lo.rev;
    if !(width > 0.0) {
        return;
    }
    let half = 0.5 * width;
    let phasors: [[Complex64; 2]; N_HARMONIC] = std::array::from_fn(|h| {
        let w = 2.0 * PI * HARMONICS[h] as f64;
        [
            Complex64::from_polar(1.0, -w * lo.rev),
            Complex64::from_polar(1.0, -w * hi.rev),
        ]
    });
    for (h, [e0, e1]) in phasors.iter().enumerate() {
        acc.basis[h] += (e0 + e1) * half;
    }
    acc.covered += width;
    for (c, integrals) in acc.channels.iter_mut().enumerate() {
        let (x0, x1) = (lo.values[c], hi.values[c]);
        if !(x0.is_finite() && x1.is_finite()) {
            integrals.absent = true;
            continue;
        }
        integrals.mean += (x0 + x1) * half;
        for (h, [e0, e1]) in phasors.iter().enumerate() {
            integrals.signal[h] += (e0 * x0 + e1 * x1) * half;
        }
    }
}

/// The finished revolution, when it was covered whole and run fast enough.
fn close(
    config: &TrackerConfig,
    piece: u32,
    index: u64,
    acc: Accumulator,
    end_time_s: f64,
) -> Option<Revolution> {
    let duration_s = end_time_s - acc.start_time_s;
    let speed_m_per_s = 2.0 * PI * config.radius_m / duration_s;
    if acc.covered < 1.0 - 1e-9 || !(speed_m_per_s >= config.min_speed_m_per_s) {
        return None;
    }
    let values = acc.channels.map(|c| {
        (!c.absent).then(|| {
            let mean = c.mean / acc.covered;
            std::array::from_fn(|h| c.signal[h] - acc.basis[h] * mean)
        })
    });
    Some(Revolution {
        piece,
        index,
        mid_time_s: 0.5 * (acc.start_time_s + end_time_s),
        duration_s,
        speed_m_per_s,
        values,
    })
}

/// Keeps `r`, dropping the oldest revolutions beyond the span.
fn keep(site: &mut Site, r: Revolution, span_s: f64) {
    site.kept_s += r.duration_s;
    site.kept.push_back(r);
    while site.kept_s > span_s {
        match site.kept.pop_front() {
            Some(old) => site.kept_s -= old.duration_s,
            None => {
                site.kept_s = 0.0;
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orders::spectrum::fft_length;
    use crate::orders::{zoom, SpeedTrace};

    const R: f64 = 0.45;

    fn config() -> TrackerConfig {
        TrackerConfig {
            radius_m: R,
            min_speed_m_per_s: 3.0,
            span_s: 3600.0,
            max_speed_gap_s: 2.0,
        }
    }

    /// Tracks one channel x(ρ) = g + a₁cos(2π·o·ρ + φ) + a₂cos(2π·2o·ρ) at `rate_hz` on the
    /// speed v(t), the feed sampled at 5 Hz.
    fn track(v: impl Fn(f64) -> f64, seconds: f64, rate_hz: f64, order: f64) -> OrderTracker {
        let feed: Vec<SpeedSample> = (0..=(seconds * 5.0) as usize)
            .map(|i| SpeedSample {
                time_s: i as f64 / 5.0,
                speed_m_per_s: v(i as f64 / 5.0),
            })
            .collect();
        let trace = SpeedTrace::new(feed.iter().copied());
        let mut tracker = OrderTracker::new(config(), 1);
        let mut next = 0;
        for n in 0..(seconds * rate_hz) as usize {
            let t = n as f64 / rate_hz;
            while next < feed.len() && feed[next].time_s <= t {
                tracker.push_speed(feed[next]);
                next += 1;
            }
            let rho = trace.distance_m(t) / (2.0 * PI * R);
            let x = 9.8
                + 0.3 * (2.0 * PI * order * rho + 0.5).cos()
                + 0.1 * (2.0 * PI * 2.0 * order * rho).cos();
            tracker.push_imu(0, t, [x, 0.0, 0.0]);
        }
        tracker
    }

    fn peak(tracker: &OrderTracker, h: usize) -> (f64, f64, f64) {
        let seq: Vec<_> = tracker
            .revolutions(0)
            .filter_map(|r| r.values[0].map(|v| (r.index, v[h])))
            .collect();
        let n = fft_length(seq.len() as u64, 8).expect("length");
        let z = zoom(&seq, 0.05, n).expect("spectrum");
        let (j, p) = z
            .values
            .iter()
            .enumerate()
            .max_by(|x, y| x.1.norm().total_cmp(&y.1.norm()))
            .expect("bins");
        (z.offset(j), p.norm() / seq.len() as f64, z.step)
    }

    #[test]
    fn a_pure_tone_is_found_at_its_order_to_the_resolution_while_the_car_accelerates() {
        // 8 → 20 m/s over 300 s: the tone's frequency in time sweeps 2.8-7.1 Hz, its order
        // stays 1.004 (harmonic 2: 2.008).
        let tracker = track(|t| 8.0 + 0.04 * t, 300.0, 400.0, 1.004);
        let m = tracker.revolutions(0).count();
        assert!((1400..1500).contains(&m), "{m} revolutions");
        let (d1, a1, step) = peak(&tracker, 0);
        assert!((d1 - 0.004).abs() <= 0.5 * step, "harmonic 1 at {d1}");
        // ½·a·sinc: the trapezoids and the one-revolution integral cost < 1 %.
        assert!((a1 / 0.15 - 1.0).abs() < 0.01, "harmonic 1 amplitude {a1}");
        let (d2, a2, _) = peak(&tracker, 1);
        assert!((d2 - 0.008).abs() <= 0.5 * step, "harmonic 2 at {d2}");
        assert!((a2 / 0.05 - 1.0).abs() < 0.01, "harmonic 2 amplitude {a2}");
    }

    #[test]
    fn slow_revolutions_do_not_count_and_the_span_bounds_what_is_kept() {
        let tracker = track(|t| if t < 50.0 { 2.0 } else { 10.0 }, 100.0, 200.0, 1.0);
        let revs: Vec<_> = tracker.revolutions(0).collect();
        assert!(revs.iter().all(|r| r.speed_m_per_s >= 3.0));
        // 50 s at 10 m/s is 176.8 revolutions of 2.83 m.
        assert!((175..=177).contains(&revs.len()), "{}", revs.len());
        let mut short = OrderTracker::new(
            TrackerConfig {
                span_s: 10.0,
                ..config()
            },
            1,
        );
        for n in 0..20_000 {
            let t = n as f64 / 200.0;
            if n % 40 == 0 {
                short.push_speed(SpeedSample {
                    time_s: t,
                    speed_m_per_s: 10.0,
                });
            }
            short.push_imu(0, t, [0.0; CHANNELS]);
        }
        let kept: f64 = short.revolutions(0).map(|r| r.duration_s).sum();
        assert!(kept <= 10.0 && kept > 9.5, "{kept} s kept");
    }

    #[test]
    fn a_silent_speed_feed_starts_a_new_piece_and_a_sample_gap_drops_its_revolution() {
        let mut tracker = OrderTracker::new(config(), 1);
        let mut t = 0.0;
        for n in 0..4000 {
            t = n as f64 / 200.0;
            if n % 40 == 0 && !(10.0..14.0).contains(&t) {
                tracker.push_speed(SpeedSample {
                    time_s: t,
                    speed_m_per_s: 10.0,
                });
            }
            // Channel 1 is absent for a second; both miss 0.1 s around t = 15.
            let gap = (15.0..15.1).contains(&t);
            let absent = (5.0..6.0).contains(&t);
            if !gap {
                tracker.push_imu(0, t, [1.0, if absent { f64::NAN } else { 1.0 }, 1.0]);
            }
        }
        assert!(t > 19.9);
        let revs: Vec<_> = tracker.revolutions(0).collect();
        assert_eq!(revs.first().map(|r| r.piece), Some(0));
        assert_eq!(revs.last().map(|r| r.piece), Some(1));
        assert!(revs
            .iter()
            .all(|r| !(r.mid_time_s > 9.9 && r.mid_time_s < 14.0)));
        // A revolution (0.283 s) holding the 0.1 s gap is missing.
        assert!(revs.iter().all(|r| (r.mid_time_s - 15.05).abs() > 0.14));
        let absent: Vec<_> = revs.iter().filter(|r| r.values[1].is_none()).collect();
        assert!((3..=6).contains(&absent.len()), "{}", absent.len());
        assert!(absent.iter().all(|r| r.values[0].is_some()));
    }
}
