//! The measured-vibration meter end to end on analytic signals and on everything real sensors
//! do wrong (issue 19: sinusoids at one-third-octave centres, VDV, MTVV of a burst, crest
//! factor; jitter, drops, gaps, out-of-order and duplicate stamps, rate change, NaN, absent
//! axes).
//!
//! Tolerances: the filters' gain error against the analog |W(f)| is bounded by the design
//! (docs/meter.md): 2 % below 1 kHz, 1e-5 at 1 kHz (`GAIN_BOUND_*`), inside ISO 8041-1's ±1 dB.

use metro_ride::comfort::weighting::Weighting;
use metro_ride::comfort::{assess, point_vibration_total_value};
use metro_ride::meter::filter::{guaranteed_top_hz, third_octave_centres};
use metro_ride::meter::stream::{DropReason, Restart, Sample, StreamConfig, RETUNE_STEPS};
use metro_ride::meter::{
    Meter, MeterConfig, Pushed, Refusal, WindowReport, MAX_QUICK_RATE_CHANGES, STABLE_SAMPLES,
};
use std::f64::consts::TAU;

const G: f64 = 9.81;
const GAIN_BOUND_BELOW_1_KHZ: f64 = 0.02;
const GAIN_BOUND_1_KHZ: f64 = 1e-5;

fn gain_bound(rate: f64) -> f64 {
    if rate >= 1000.0 {
        GAIN_BOUND_1_KHZ
    } else {
        GAIN_BOUND_BELOW_1_KHZ
    }
}

fn meter() -> Meter {
    Meter::new(MeterConfig::default()).expect("default settings are valid")
}

/// Vertical A·sin(2πft) on gravity, roll rate whose derivative is A·sin(2πft), pitch rate 0.
fn sine_sample(t: f64, a: f64, f: f64) -> Sample {
    let w = TAU * f;
    Sample {
        stamp_s: t,
        vertical_m_per_s2: Some(G + a * (w * t).sin()),
        roll_rate_rad_per_s: Some(-a / w * (w * t).cos()),
        pitch_rate_rad_per_s: Some(0.0),
    }
}

fn push_all(m: &mut Meter, samples: impl IntoIterator<Item = Sample>) -> Vec<Pushed> {
    samples.into_iter().map(|s| m.push(s)).collect()
}

/// `settle_s` of the signal (window discarded), then `whole periods ≥ measure_s` measured.
fn settled_window(rate: f64, f: f64, a: f64, settle_s: f64, measure_s: f64) -> WindowReport {
    let mut m = meter();
    let n_settle = (settle_s * rate).round() as usize;
    let periods = (measure_s * f).ceil();
    let n_measure = (periods / f * rate).round() as usize;
    let at = |i: usize| sine_sample(i as f64 / rate, a, f);
    push_all(&mut m, (0..n_settle).map(at));
    m.close_window();
    push_all(&mut m, (n_settle..n_settle + n_measure).map(at));
    m.close_window()
}

fn rel(got: f64, expected: f64) -> f64 {
    got / expected - 1.0
}

#[test]
fn sinusoids_at_third_octave_centres_give_w_a_over_root_two() {
    let a = 0.8;
    // 100 Hz: the guaranteed band ends at 40 Hz (0.8·Nyquist).
    for rate in [100.0, 200.0, 1000.0] {
        for f in third_octave_centres(guaranteed_top_hz(rate)) {
            let r = settled_window(rate, f, a, 20.0, 50.0);
            let z = r.vertical.metrics.expect("vertical measured");
            let roll = r.roll.metrics.expect("roll measured");
            let ez = rel(z.weighted_rms, Weighting::Wk.magnitude(f) * a / 2f64.sqrt());
            let er = rel(
                roll.weighted_rms,
                Weighting::We.magnitude(f) * a / 2f64.sqrt(),
            );
            // Whole periods to the nearest sample: the mean of sin² over them is off by at
            // most 1/(2n) relative (half a sample of 2ωT against 4ωT), 1/(4n) in rms; 1/n kept.
            let tol = gain_bound(rate) + 1.0 / z.sample_count as f64;
            assert!(ez.abs() <= tol, "Wk {f} Hz at {rate} Hz: {ez}");
            assert!(er.abs() <= tol, "We (rates) {f} Hz at {rate} Hz: {er}");
        }
    }
}

/// VDV of a weighted sinusoid of amplitude A|W| over T = whole periods is A|W|(3T/8)^¼; the
/// VDV scales with the gain, so the gain bound holds for it too.
#[test]
fn vdv_of_a_sinusoid() {
    let (a, f, rate) = (1.5, 6.3096, 1000.0);
    let r = settled_window(rate, f, a, 20.0, 30.0);
    let z = r.vertical.metrics.unwrap();
    let expected = a * Weighting::Wk.magnitude(f) * (3.0 * z.duration_s / 8.0).powf(0.25);
    let e = rel(z.vdv, expected);
    // Plus the nearest-sample rounding of whole periods, as for the rms: 1/n.
    assert!(
        e.abs() <= GAIN_BOUND_1_KHZ + 1.0 / z.sample_count as f64,
        "{e}"
    );
    // 6.3.3: a steady sinusoid needs no additional method (ratios 1 and 1.107).
    assert!(!z.checks.additional_method_required);
}

/// Crest factor of a weighted sinusoid = √2: the sampled peak is at least A·cos(πf/rate), a
/// relative 1 − cos(π·4/1000) = 7.9e-5 below.
#[test]
fn crest_factor_of_a_sinusoid_is_root_two() {
    let (f, rate) = (4.0, 1000.0);
    let r = settled_window(rate, f, 1.0, 20.0, 10.0);
    let cf = r.vertical.metrics.unwrap().crest_factor.unwrap();
    let sampling = 1.0 - (std::f64::consts::PI * f / rate).cos();
    assert!((cf / 2f64.sqrt() - 1.0).abs() <= sampling + 1e-6, "{cf}");
}

/// A 1 s burst (16 Hz, 1 m/s²) in 59 s of quiet: MTVV = |W|·A/√2 up to the energy the
/// weighting's transients move out of the best 1 s window at the burst's edges, and the 6.3.3
/// check MTVV/a_w ≈ √60 calls for the additional method.
#[test]
fn mtvv_of_a_one_second_burst() {
    let (rate, f, a) = (1000.0, 15.849, 1.0);
    let mut m = meter();
    let burst = |t: f64| {
        if (30.0..31.0).contains(&t) {
            a * (TAU * f * t).sin()
        } else {
            0.0
        }
    };
    push_all(
        &mut m,
        (0..(60.0 * rate) as usize).map(|i| {
            let t = i as f64 / rate;
            Sample {
                stamp_s: t,
                vertical_m_per_s2: Some(G + burst(t)),
                roll_rate_rad_per_s: None,
                pitch_rate_rad_per_s: None,
            }
        }),
    );
    let z = m.close_window().vertical.metrics.unwrap();
    let steady = Weighting::Wk.magnitude(f) * a / 2f64.sqrt();
    let e = rel(z.mtvv, steady);
    // The transients' energy: the slowest in-band poles (Hs, 3.35 Hz, Q 0.91) decay with
    // 1/(ζω) = 0.087 s; at 16 Hz they are excited at |Hs − 1| ≈ 3 %, so ≤ 1 % of the 1 s
    // window's energy moves: 0.5 % in rms; 1 % allowed.
    assert!(e.abs() < 0.01, "MTVV {} vs {steady}: {e}", z.mtvv);
    let ratio = z.checks.mtvv_ratio.unwrap();
    assert!((ratio / 60f64.sqrt() - 1.0).abs() < 0.02, "{ratio}");
    assert!(z.checks.additional_method_required);
}

/// Clean reference run at 200 Hz, 5 Hz sinusoid: the report of the window after 20 s.
fn reference() -> WindowReport {
    settled_window(200.0, 5.0, 1.0, 20.0, 20.0)
}

/// The same signal with a stamp transform and a sample filter, windows as in [`reference`].
fn perturbed(
    stamp: impl Fn(usize, f64) -> f64,
    keep: impl Fn(usize) -> bool,
    value: impl Fn(usize, Sample) -> Sample,
) -> (WindowReport, Vec<Pushed>) {
    let rate = 200.0;
    let mut m = meter();
    let n_settle = 4000;
    let n_measure = 4000;
    let make = |i: usize| {
        let t = i as f64 / rate;
        let mut s = value(i, sine_sample(t, 1.0, 5.0));
        s.stamp_s = stamp(i, t);
        s
    };
    push_all(&mut m, (0..n_settle).filter(|&i| keep(i)).map(make));
    m.close_window();
    let pushed = push_all(
        &mut m,
        (n_settle..n_settle + n_measure)
            .filter(|&i| keep(i))
            .map(make),
    );
    (m.close_window(), pushed)
}

fn vertical_rms(r: &WindowReport) -> f64 {
    r.vertical.metrics.unwrap().weighted_rms
}

/// Stamps jittered by up to ±10 % of T (a deterministic pseudo-random sequence): the filters
/// run on the nominal period, learnt roughly at start-up and re-measured after 2000 steps to
/// ±2·0.1/2000 = 1e-4; a rate off by 1e-4 moves the gain by ≤ 2e-4 (slopes ≤ 40 dB/decade),
/// so the rms is the clean run's within 1e-3.
#[test]
fn jitter_changes_nothing() {
    let jitter = |i: usize, t: f64| {
        let u = ((i as u64).wrapping_mul(2654435761) % 1000) as f64 / 1000.0;
        t + (u - 0.5) * 0.2 / 200.0
    };
    let (r, _) = perturbed(jitter, |_| true, |_, s| s);
    assert_eq!(r.stream.missing, 0);
    assert_eq!(r.stream.rate_changes, 0);
    assert_eq!(r.stream.accepted, 4000);
    // Retuned once in the settling window; the measure window's re-measurement agrees.
    assert_eq!(r.stream.retunes, 0);
    let e = rel(vertical_rms(&r), vertical_rms(&reference()));
    assert!(e.abs() < 1e-3, "{e}");
}

/// Every 50th sample lost: 80 missing, bridged; the rms of the counted samples stays within
/// the interpolation's effect (one bridged step of a 5 Hz sine at 200 Hz is off by
/// (ωT)²/8 = 0.3 % of A, and its filter output is not counted): 1e-3 relative.
#[test]
fn dropped_samples_are_bridged_and_counted() {
    let (r, pushed) = perturbed(|_, t| t, |i| i % 50 != 0, |_, s| s);
    assert_eq!(r.stream.missing, 80);
    assert_eq!(
        pushed
            .iter()
            .filter(|p| **p == Pushed::Accepted { steps: 2 })
            .count(),
        80
    );
    assert_eq!(r.vertical.metrics.unwrap().sample_count, 4000 - 80);
    let e = rel(vertical_rms(&r), vertical_rms(&reference()));
    assert!(e.abs() < 1e-3, "{e}");
}

/// A 1 s hole (> the 0.25 s gap limit): one gap, the filters restart at the next sample.
/// The restart seeds at that sample's value (gravity plus up to A of vibration), so a step of
/// ≤ A rings through the 0.4 Hz high pass for ~2 s: the 19 s window's rms moves by less than
/// that step's energy share, ≤ 5 %.
#[test]
fn gap_restarts_the_filters_and_is_counted() {
    let (r, pushed) = perturbed(|_, t| t, |i| !(5000..5200).contains(&i), |_, s| s);
    assert_eq!(r.stream.gaps, 1);
    let restarts: Vec<_> = pushed
        .iter()
        .filter(|p| matches!(p, Pushed::Restarted(Restart::Gap { .. })))
        .collect();
    assert_eq!(restarts.len(), 1);
    if let Pushed::Restarted(Restart::Gap { gap_s }) = restarts[0] {
        assert!((gap_s - 1.005).abs() < 1e-9, "{gap_s}");
    }
    let e = rel(vertical_rms(&r), vertical_rms(&reference()));
    assert!(e.abs() < 0.05, "{e}");
}

/// Duplicates (every 100th sample sent twice) and out-of-order stamps (every 333rd sample
/// stamped 0.5 s back, sent after its successor): dropped, counted, one burst each, and the
/// metrics exactly those of the clean run (a dropped sample touches no state).
#[test]
fn duplicates_and_out_of_order_are_dropped_in_bursts() {
    let rate = 200.0;
    let mut clean = meter();
    let mut dirty = meter();
    let mut pushed = Vec::new();
    for i in 0..8000usize {
        let s = sine_sample(i as f64 / rate, 1.0, 5.0);
        clean.push(s);
        pushed.push(dirty.push(s));
        if i % 100 == 0 {
            pushed.push(dirty.push(s));
        }
        if i % 333 == 0 {
            let mut old = s;
            old.stamp_s -= 0.5;
            pushed.push(dirty.push(old));
            pushed.push(dirty.push(old));
        }
    }
    let (c, d) = (clean.close_window(), dirty.close_window());
    assert_eq!(d.stream.duplicates, 80);
    // Each old sample twice, both earlier than the last accepted stamp.
    assert_eq!(d.stream.out_of_order, 2 * 25);
    let first_in_bursts = pushed
        .iter()
        .filter(|p| {
            matches!(
                p,
                Pushed::Dropped {
                    first_in_burst: true,
                    ..
                }
            )
        })
        .count() as u64;
    assert_eq!(d.stream.drop_bursts, first_in_bursts);
    // i = 0 (and every multiple of 33300) sends a duplicate and then two old ones: one burst.
    assert_eq!(first_in_bursts, 80 + 25 - 1);
    assert!(pushed.contains(&Pushed::Dropped {
        reason: DropReason::OutOfOrder,
        first_in_burst: false
    }));
    assert_eq!(d.vertical.metrics, c.vertical.metrics);
    assert_eq!(d.roll.metrics, c.roll.metrics);
}

/// 200 Hz for 20 s, then 1 kHz: one rate change after 16 intervals, filters designed anew;
/// the window after another 20 s has the 1 kHz gain (bound 1e-5 plus the rms of whole
/// periods).
#[test]
fn rate_change_redesigns_the_filters() {
    let mut m = meter();
    let (f, a) = (8.0, 1.0);
    let mut pushed = push_all(
        &mut m,
        (0..4000).map(|i| sine_sample(i as f64 / 200.0, a, f)),
    );
    pushed.extend(push_all(
        &mut m,
        (1..=20_000).map(|i| sine_sample(20.0 + i as f64 / 1000.0, a, f)),
    ));
    let first = m.close_window();
    assert_eq!(first.stream.rate_changes, 1);
    let change = pushed
        .iter()
        .find_map(|p| match p {
            Pushed::Restarted(Restart::RateChange { from_hz, to_hz }) => Some((*from_hz, *to_hz)),
            _ => None,
        })
        .expect("a rate change");
    assert!(
        (change.0 - 200.0).abs() < 1e-6 && (change.1 - 1000.0).abs() < 1e-6,
        "{change:?}"
    );
    assert!((m.rate_hz().unwrap() - 1000.0).abs() < 1e-6);
    push_all(
        &mut m,
        (20_001..=40_000).map(|i| sine_sample(20.0 + i as f64 / 1000.0, a, f)),
    );
    let r = m.close_window();
    let e = rel(
        vertical_rms(&r),
        Weighting::Wk.magnitude(f) * a / 2f64.sqrt(),
    );
    assert!(e.abs() < GAIN_BOUND_1_KHZ + 1e-9, "{e}");
}

/// NaN and ∞ in single fields drop that axis's value only (counted, bridged, never in a
/// metric); the other axes are untouched and the rms within the bridging's 1e-3.
#[test]
fn non_finite_values_drop_the_axis_sample_only() {
    let (r, _) = perturbed(
        |_, t| t,
        |_| true,
        |i, mut s| {
            if i % 97 == 0 {
                s.vertical_m_per_s2 = Some(f64::NAN);
            }
            if i % 89 == 0 {
                s.roll_rate_rad_per_s = Some(f64::INFINITY);
            }
            s
        },
    );
    let reference = reference();
    let bad_z = (4000..8000).filter(|i| i % 97 == 0).count() as u64;
    let bad_r = (4000..8000).filter(|i| i % 89 == 0).count() as u64;
    assert_eq!(r.vertical.counts.invalid, bad_z);
    assert_eq!(r.vertical.counts.bridged, bad_z);
    assert_eq!(r.roll.counts.invalid, bad_r);
    assert_eq!(r.vertical.metrics.unwrap().sample_count, 4000 - bad_z);
    assert_eq!(r.pitch.metrics, reference.pitch.metrics);
    let e = rel(vertical_rms(&r), vertical_rms(&reference));
    assert!(e.abs() < 1e-3, "{e}");
    let roll = r.roll.metrics.unwrap().weighted_rms;
    let e = rel(roll, reference.roll.metrics.unwrap().weighted_rms);
    assert!(e.abs() < 1e-3, "roll {e}");
    assert!(r.vertical.metrics.unwrap().vdv.is_finite());
}

/// An absent axis (None throughout) is absent in the report, not zero, and the point total
/// says it left it out; a window whose values are all bad reports the axis absent, not the
/// previous window's value.
#[test]
fn absent_axis_and_all_bad_window_are_absent_not_stale() {
    let (r, _) = perturbed(
        |_, t| t,
        |_| true,
        |_, mut s| {
            s.pitch_rate_rad_per_s = None;
            s
        },
    );
    assert!(r.pitch.metrics.is_none());
    assert_eq!(r.pitch.counts.absent, 4000);
    let total = r.point_total.clone().unwrap();
    assert!(total.roll_included && !total.pitch_included);

    let mut m = meter();
    push_all(
        &mut m,
        (0..2000).map(|i| sine_sample(i as f64 / 200.0, 1.0, 5.0)),
    );
    assert!(m.close_window().vertical.metrics.is_some());
    push_all(
        &mut m,
        (2000..2400).map(|i| {
            let mut s = sine_sample(i as f64 / 200.0, 1.0, 5.0);
            s.vertical_m_per_s2 = Some(f64::NAN);
            s
        }),
    );
    let r = m.close_window();
    assert!(r.vertical.metrics.is_none() && r.point_total.is_none());
    assert_eq!(r.vertical.counts.invalid, 400);
    assert!(r.roll.metrics.is_some());
}

/// The point vibration total value and the class come from the prediction's functions.
#[test]
fn point_total_uses_the_prediction_rule() {
    let r = reference();
    let total = r.point_total.clone().unwrap();
    let [z, roll, pitch] =
        [&r.vertical, &r.roll, &r.pitch].map(|w| w.metrics.unwrap().weighted_rms);
    assert_eq!(
        total.value_m_per_s2,
        point_vibration_total_value(z, roll, pitch)
    );
    assert_eq!(total.comfort, assess(total.value_m_per_s2).unwrap());
}

/// Garbage in (stamps NaN, backwards, repeated, huge jumps; values NaN, ±∞, ±1e300, None):
/// no panic, every reported metric finite.
#[test]
fn garbage_never_panics_nor_reports_non_finite_metrics() {
    let mut m = meter();
    let mut x: u64 = 0x2545F4914F6CDD1D;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let specials = [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -1e300, 0.0];
    let mut t = 0.0;
    for i in 0..200_000 {
        let r = next();
        t += match r % 10 {
            0 => -0.3,
            1 => 0.0,
            2 => 5.0,
            3 => 0.0003,
            _ => 0.005,
        };
        let value = |k: u64| match k % 7 {
            0 => None,
            1 => Some(specials[(k / 7 % 6) as usize]),
            _ => Some((k % 1000) as f64 / 100.0),
        };
        let stamp = if r % 997 == 0 { f64::NAN } else { t };
        m.push(Sample {
            stamp_s: stamp,
            vertical_m_per_s2: value(next()),
            roll_rate_rad_per_s: value(next()),
            pitch_rate_rad_per_s: value(next()),
        });
        if i % 20_000 == 0 {
            let rep = m.close_window();
            for axis in [&rep.vertical, &rep.roll, &rep.pitch] {
                if let Some(a) = axis.metrics {
                    let values = [a.weighted_rms, a.vdv, a.mtvv, a.mtvv_exponential, a.peak];
                    assert!(values.iter().all(|v| v.is_finite()), "{a:?}");
                }
            }
        }
    }
}

/// Stamps 1/30 000 s apart: a rate beyond the meter's 25 kHz. Said once (not re-learnt and
/// refused every nine samples, as on main), counted once, no filter designed, nothing
/// measured, the window says why; when the stamps change to 1 kHz the meter follows and
/// measures right.
#[test]
fn unsupported_rate_is_refused_once_and_designs_nothing() {
    let mut m = meter();
    let pushed = push_all(
        &mut m,
        (0..30_000).map(|i| sine_sample(i as f64 / 30_000.0, 1.0, 5.0)),
    );
    let rates: Vec<f64> = pushed
        .iter()
        .filter_map(|p| match p {
            Pushed::RateUnsupported { rate_hz } => Some(*rate_hz),
            _ => None,
        })
        .collect();
    assert_eq!(rates.len(), 1, "said once: {rates:?}");
    assert!((rates[0] / 30_000.0 - 1.0).abs() < 1e-6, "{rates:?}");
    // 8 intervals learn it; every later sample is refused.
    assert!(pushed[9..].iter().all(|p| *p == Pushed::Refused));
    let r = m.close_window();
    assert_eq!(r.stream.unsupported_rates, 1);
    assert_eq!(r.stream.designs, 0);
    assert!(r.vertical.metrics.is_none() && r.rate_hz.is_none());
    assert!(matches!(
        r.refused,
        Some(Refusal::Unsupported { rate_hz }) if (rate_hz / 30_000.0 - 1.0).abs() < 1e-6
    ));
    // The sensor switches to 1 kHz: one rate change, one design, measured.
    let (f, a) = (8.0, 1.0);
    let pushed = push_all(
        &mut m,
        (1..=40_000).map(|i| sine_sample(1.0 + i as f64 / 1000.0, a, f)),
    );
    assert_eq!(
        pushed
            .iter()
            .filter(|p| matches!(p, Pushed::Restarted(Restart::RateChange { .. })))
            .count(),
        1
    );
    m.close_window();
    push_all(
        &mut m,
        (40_001..=60_000).map(|i| sine_sample(1.0 + i as f64 / 1000.0, a, f)),
    );
    let r = m.close_window();
    assert!(r.refused.is_none());
    let e = rel(
        vertical_rms(&r),
        Weighting::Wk.magnitude(f) * a / 2f64.sqrt(),
    );
    assert!(e.abs() < GAIN_BOUND_1_KHZ + 1e-4, "{e}");
}

/// Stamps whose rate wanders: every 20 samples a new rate, log-uniform in 50 Hz-5 kHz (a
/// garbage clock). On main each of the ~10 000 "rate changes" redesigned the filters (~0.6 ms
/// each). Here the third quick change judges the stream unstable, said once and counted once;
/// at most MAX_QUICK_RATE_CHANGES designs (the start and two followed changes). When the clock
/// settles at 1 kHz for STABLE_SAMPLES samples the meter designs once more and measures right.
#[test]
fn a_wandering_rate_is_judged_once_not_redesigned_per_sample() {
    let mut m = meter();
    let mut x: u64 = 0x9E3779B97F4A7C15;
    let mut uniform = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut t = 0.0;
    let mut period = 1e-3;
    let mut pushed = Vec::new();
    for i in 0..200_000 {
        if i % 20 == 0 {
            period = 1.0 / (50.0 * 100f64.powf(uniform()));
        }
        t += period;
        pushed.push(m.push(sine_sample(t, 1.0, 4.0)));
    }
    let r = m.close_window();
    let count = |what: fn(&Pushed) -> bool| pushed.iter().filter(|p| what(p)).count();
    assert_eq!(count(|p| matches!(p, Pushed::RateUnstable { .. })), 1);
    let followed = count(|p| matches!(p, Pushed::Restarted(Restart::RateChange { .. })));
    assert!(
        followed < MAX_QUICK_RATE_CHANGES as usize,
        "{followed} rate changes followed"
    );
    assert_eq!(r.stream.unstable_rates, 1);
    assert!(
        r.stream.designs <= u64::from(MAX_QUICK_RATE_CHANGES),
        "{} designs",
        r.stream.designs
    );
    assert!(r.stream.rate_changes > 5000, "{}", r.stream.rate_changes);
    assert!(matches!(r.refused, Some(Refusal::Unstable { .. })));
    assert!(r.rate_hz.is_none());
    // The clock settles at 1 kHz: 16 intervals make the rate change (refused, still
    // unstable), STABLE_SAMPLES later the meter resumes with one design.
    let (f, a) = (8.0, 1.0);
    let t0 = t;
    let stable = 30_000;
    let pushed = push_all(
        &mut m,
        (1..=stable).map(|i| sine_sample(t0 + i as f64 / 1000.0, a, f)),
    );
    let started = pushed
        .iter()
        .position(|p| matches!(p, Pushed::Started { .. }))
        .expect("resumed");
    assert!(
        (STABLE_SAMPLES as usize..STABLE_SAMPLES as usize + 20).contains(&started),
        "resumed at sample {started}"
    );
    let r = m.close_window();
    assert_eq!(r.stream.designs, 1);
    assert_eq!(r.stream.unstable_rates, 0);
    push_all(
        &mut m,
        (stable + 1..=stable + 20_000).map(|i| sine_sample(t0 + i as f64 / 1000.0, a, f)),
    );
    let r = m.close_window();
    assert!(r.refused.is_none() && r.stream.designs == 0);
    let e = rel(
        vertical_rms(&r),
        Weighting::Wk.magnitude(f) * a / 2f64.sqrt(),
    );
    assert!(e.abs() < GAIN_BOUND_1_KHZ + 1e-4, "{e}");
}

/// Intervals uniformly random in 0.1-10 ms (no rate at all), 500 000 of them: judged unstable
/// once; designs only until then (the start, two followed changes, and the retunes of the
/// steps measured meanwhile, one per RETUNE_STEPS), however long it lasts. On main: 640
/// followed rate changes, each a design.
#[test]
fn random_intervals_design_a_bounded_number_of_times() {
    let mut m = meter();
    let mut x: u64 = 0x2545F4914F6CDD1D;
    let mut t = 0.0;
    let mut unstable = 0;
    for _ in 0..500_000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        t += 1e-4 + 9.9e-3 * ((x >> 11) as f64 / (1u64 << 53) as f64);
        if let Pushed::RateUnstable { .. } = m.push(sine_sample(t, 1.0, 4.0)) {
            unstable += 1;
        }
    }
    let r = m.close_window();
    assert_eq!(unstable, 1);
    let c = r.stream;
    assert!(
        c.retunes <= (c.accepted + c.missing) / RETUNE_STEPS,
        "{c:?}"
    );
    assert!(
        c.designs <= u64::from(MAX_QUICK_RATE_CHANGES) + c.retunes && c.accepted < 10_000,
        "{c:?}"
    );
}

/// A 2 Hz sensor with the default 0.25 s gap limit: every interval is a gap, so no rate can
/// be learnt. On main every sample "restarted the filters" (a warning per sample, throttled);
/// here it is said once after `startup_intervals` gaps, counted once, nothing designed. With a
/// gap limit above its period the same sensor is measured, and within the design bound (2 %
/// below 500 Hz) at 0.5 Hz; at 1 Hz (below the range) it is refused once, naming the rate.
#[test]
fn slow_sensors_are_measured_or_refused_once() {
    let mut m = meter();
    let pushed = push_all(
        &mut m,
        (0..1000).map(|i| sine_sample(i as f64 * 0.5, 1.0, 0.5)),
    );
    let said: Vec<&Pushed> = pushed
        .iter()
        .filter(|p| !matches!(p, Pushed::Restarted(_) | Pushed::Refused | Pushed::Buffered))
        .collect();
    assert_eq!(
        said,
        [&Pushed::IntervalsAboveGapLimit {
            interval_s: 0.5,
            gap_limit_s: 0.25
        }]
    );
    assert!(pushed[20..].iter().all(|p| *p == Pushed::Refused));
    let r = m.close_window();
    assert_eq!((r.stream.unsupported_rates, r.stream.designs), (1, 0));

    let slow = |gap_limit_s: f64| {
        let config = MeterConfig {
            stream: StreamConfig {
                gap_limit_s,
                ..StreamConfig::default()
            },
            ..MeterConfig::default()
        };
        Meter::new(config).expect("valid settings")
    };
    let (rate, f, a) = (2.0, 0.5012, 1.0);
    let mut m = slow(1.0);
    let at = |i: usize| sine_sample(i as f64 / rate, a, f);
    push_all(&mut m, (0..120).map(at));
    m.close_window();
    let periods = 100.0;
    let n = (periods / f * rate).round() as usize;
    push_all(&mut m, (120..120 + n).map(at));
    let r = m.close_window();
    let z = r.vertical.metrics.expect("measured");
    let e = rel(z.weighted_rms, Weighting::Wk.magnitude(f) * a / 2f64.sqrt());
    assert!(e.abs() <= 0.02 + 1.0 / n as f64, "{e}");

    let mut m = slow(2.0);
    let pushed = push_all(&mut m, (0..100).map(|i| sine_sample(i as f64, 1.0, 0.2)));
    let rates: Vec<f64> = pushed
        .iter()
        .filter_map(|p| match p {
            Pushed::RateUnsupported { rate_hz } => Some(*rate_hz),
            _ => None,
        })
        .collect();
    assert_eq!(rates, [1.0]);
    let err = metro_ride::meter::filter::check_rate(rates[0]).unwrap_err();
    assert!(err.to_string().contains("rate_hz = 1 Hz"), "{err}");
}

/// A 20 kHz sensor stamped in f64 seconds since the epoch (as the node's `sample_of` makes
/// them): the stamps are quantised to 2.4e-7 s, 0.5 % of the period, so the learnt rate can
/// read up to 20.1 kHz; it is measured (the retune after 2000 steps takes the exact span), not
/// refused, and a 15.85 Hz sinusoid weighs within 1e-4 (the first 0.1 s at a rate 0.5 % off
/// lies in the settling window).
#[test]
fn a_20_khz_sensor_on_epoch_stamps_is_measured() {
    let (rate, f, a) = (20_000.0, 15.849, 1.0);
    let t0 = 1_798_186_769.0;
    let mut m = meter();
    let at = |i: usize| {
        let t = i as f64 / rate;
        let mut s = sine_sample(t, a, f);
        s.stamp_s = t0 + t;
        s
    };
    let settle = 20 * 20_000;
    let pushed = push_all(&mut m, (0..settle).map(at));
    assert!(pushed
        .iter()
        .all(|p| !matches!(p, Pushed::RateUnsupported { .. } | Pushed::Refused)));
    m.close_window();
    let n = (200.0 / f * rate).round() as usize;
    push_all(&mut m, (settle..settle + n).map(at));
    let r = m.close_window();
    assert!(
        (r.rate_hz.unwrap() / rate - 1.0).abs() < 1e-4,
        "{:?}",
        r.rate_hz
    );
    let e = rel(
        vertical_rms(&r),
        Weighting::Wk.magnitude(f) * a / 2f64.sqrt(),
    );
    assert!(e.abs() < 1e-4, "{e}");
}

/// The rates where main failed (We on rates +110 % at 5 kHz, +178 % at 7 kHz, not designable
/// from 7.5 kHz so every sample was refused and re-learnt): sinusoids from 0.5 Hz to 80 Hz,
/// vertical and roll, give |W(f)|·A/√2 within the design bound (1e-5 from 1 kHz) plus the
/// whole-period rounding 1/n, and the window has a point total.
#[test]
fn high_rates_measure_vertical_and_roll_right() {
    let a = 0.8;
    for rate in [2000.0, 5000.0, 7000.0, 7500.0, 10_000.0, 20_000.0] {
        for f in [0.5012, 1.0, 3.981, 15.85, 79.43] {
            let r = settled_window(rate, f, a, 20.0, 10.0);
            assert!(
                r.refused.is_none() && r.point_total.is_some(),
                "{rate} Hz: {r:?}"
            );
            assert!((r.rate_hz.unwrap() / rate - 1.0).abs() < 1e-6);
            let z = r.vertical.metrics.expect("vertical measured");
            let roll = r.roll.metrics.expect("roll measured");
            let ez = rel(z.weighted_rms, Weighting::Wk.magnitude(f) * a / 2f64.sqrt());
            let er = rel(
                roll.weighted_rms,
                Weighting::We.magnitude(f) * a / 2f64.sqrt(),
            );
            let tol = gain_bound(rate) + 1.0 / z.sample_count as f64;
            assert!(ez.abs() <= tol, "Wk {f} Hz at {rate} Hz: {ez}");
            assert!(er.abs() <= tol, "We (rates) {f} Hz at {rate} Hz: {er}");
        }
    }
}

/// MSDV of a 0.25 Hz vertical sine (Wf's pass band): |Wf(f)|·A/√2·√T over whole periods, to
/// Wf's design bound (2 %, at its 100 Hz block rate) plus the block mean's loss (1e-5 at
/// 0.25 Hz) and the whole-period rounding (1/n). Wf's slowest poles (0.0625-0.1 Hz, ζ 0.63)
/// decay with 1/(ζω) ≈ 2.5 s: 80 s of settling leaves e^{-32}.
#[test]
fn msdv_of_a_slow_sinusoid() {
    let (rate, f, a) = (1000.0, 0.25, 1.0);
    let r = settled_window(rate, f, a, 80.0, 40.0);
    let z = r.vertical.metrics.unwrap();
    let msdv = z.msdv.expect("vertical has the MSDV");
    let expected = Weighting::Wf.magnitude(f) * a / 2f64.sqrt() * z.duration_s.sqrt();
    let e = rel(msdv, expected);
    assert!(
        e.abs() <= GAIN_BOUND_BELOW_1_KHZ + 1e-5 + 1.0 / z.sample_count as f64,
        "{e}"
    );
    assert!(r.roll.metrics.unwrap().msdv.is_none());
}

/// A line probe across a gap: the phasor is reseeded from the stamp, so the samples after the
/// gap add in phase with those before. 6.25 Hz and a 1.005 s gap: a probe that only turned
/// one step would be a quarter turn off after it, and read about half the mean square. With
/// the reseed it reads (|W|A)²/2 to the gain bound plus the leakage of two segments that are
/// not whole periods (≤ 1/(2π·f·T_segment) ≈ 3e-3 relative): 1e-2.
#[test]
fn line_probe_keeps_its_phase_across_a_gap() {
    let (rate, f, a) = (1000.0, 6.25, 1.0);
    let mut m = meter();
    m.set_line_frequencies(&[f]).unwrap();
    push_all(
        &mut m,
        (0..20_000).map(|i| sine_sample(i as f64 / rate, a, f)),
    );
    m.close_window();
    let measured = (20_000..30_000).chain(31_005..41_005);
    push_all(&mut m, measured.map(|i| sine_sample(i as f64 / rate, a, f)));
    let r = m.close_window();
    assert_eq!(r.stream.gaps, 1);
    let line = r.vertical.lines[0];
    let expected = (Weighting::Wk.magnitude(f) * a).powi(2) / 2.0;
    let e = rel(line.mean_square, expected);
    assert!(e.abs() < 1e-2, "{} vs {expected}: {e}", line.mean_square);
}
