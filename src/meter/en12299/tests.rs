use super::*;
use std::f64::consts::{SQRT_2, TAU};

const G: f64 = 9.80665;

/// A tone per axis: amplitude (m/s²) and frequency (Hz); None: the axis is absent.
#[derive(Clone, Copy)]
struct Tone {
    amplitude: f64,
    freq_hz: f64,
}

struct Record {
    rate_hz: f64,
    seconds: f64,
    x: Option<Tone>,
    y: Option<Tone>,
    z: Option<Tone>,
}

impl Record {
    /// Samples at k/rate from 0, z with gravity; `gain(t)` scales every tone.
    fn run(&self, meter: &mut En12299Meter, gain: impl Fn(f64) -> f64) {
        let n = (self.seconds * self.rate_hz).round() as u64;
        for i in 0..n {
            let t = i as f64 / self.rate_hz;
            let v = |tone: Option<Tone>| {
                tone.map(|w| gain(t) * w.amplitude * (TAU * w.freq_hz * t).sin())
            };
            meter.push(LinearSample {
                stamp_s: t,
                longitudinal_m_per_s2: v(self.x),
                lateral_m_per_s2: v(self.y),
                vertical_m_per_s2: v(self.z).map(|a| a + G),
            });
        }
    }
}

fn meter() -> En12299Meter {
    En12299Meter::new(StreamConfig::default()).expect("default stream")
}

/// The rms of a tone through the analog ISO 8041-1 weighting: A/√2·|W(f)|.
fn expected(tone: Tone, weighting: Weighting) -> f64 {
    tone.amplitude / SQRT_2 * weighting.magnitude(tone.freq_hz)
}

const X: Tone = Tone {
    amplitude: 0.3,
    freq_hz: 1.0,
};
const Y: Tone = Tone {
    amplitude: 0.5,
    freq_hz: 4.0,
};
const Z: Tone = Tone {
    amplitude: 0.8,
    freq_hz: 8.0,
};

/// Tones of whole periods in every 1 s block, at 1 kHz: each C_C reading after the filters'
/// start-up is A/√2·|W(f)| within the design bound at 1 kHz (1e-5 on the gain), Wd on x and
/// y, Wb on z (gravity on z removed). An N s record from 0 closes N − 1 blocks, so N − 5
/// readings.
#[test]
fn a_tone_reads_its_weighted_rms_on_each_axis() {
    let record = Record {
        rate_hz: 1000.0,
        seconds: 40.0,
        x: Some(X),
        y: Some(Y),
        z: Some(Z),
    };
    let mut m = meter();
    record.run(&mut m, |_| 1.0);
    let r = m.take_report();
    assert_eq!(r.rate_hz, Some(1000.0));
    assert_eq!(r.continuous.len(), 35);
    let want = [
        (Axis::Longitudinal, expected(X, Weighting::Wd)),
        (Axis::Lateral, expected(Y, Weighting::Wd)),
        (Axis::Vertical, expected(Z, Weighting::Wb)),
    ];
    // Wd and Wb differ at these frequencies: the test tells the two apart.
    assert!((Weighting::Wd.magnitude(8.0) / Weighting::Wb.magnitude(8.0) - 1.0).abs() > 0.5);
    for c in r.continuous.iter().filter(|c| c.end_stamp_s >= 20.0) {
        for (axis, want) in want {
            let got = c.c_c_m_per_s2.get(axis).expect("axis present");
            assert!(
                (got / want - 1.0).abs() < 2e-5,
                "{axis:?} at {}: {got} vs {want}",
                c.end_stamp_s
            );
        }
    }
    assert!(r.zones.is_empty(), "40 s hold no 5-minute zone");
    assert_eq!(
        r.incomplete_zone_values, 7,
        "39 blocks make 7 whole 5 s values"
    );
}

/// 310 s of constant tones: one zone of 60 equal values, so each a_P95 is that value and
/// N_MV = 6·√(Σ (A/√2·|W|)²), from the analog weightings; 200 Hz (the synthetic IMU's rate),
/// where the bound at these frequencies is far inside the 2 % and 4 % stated near 0.8·Nyquist.
#[test]
fn constant_tones_give_the_mean_comfort_of_their_weighted_rms() {
    let record = Record {
        rate_hz: 200.0,
        seconds: 310.0,
        x: Some(X),
        y: Some(Y),
        z: Some(Z),
    };
    let mut m = meter();
    record.run(&mut m, |_| 1.0);
    let r = m.take_report();
    assert_eq!(r.zones.len(), 1);
    let zone = &r.zones[0];
    assert_eq!((zone.start_stamp_s, zone.end_stamp_s), (0.0, 300.0));
    let (x, y, z) = (
        expected(X, Weighting::Wd),
        expected(Y, Weighting::Wd),
        expected(Z, Weighting::Wb),
    );
    let n = 6.0 * (x * x + y * y + z * z).sqrt();
    let got = zone.mean_comfort.expect("all three axes");
    assert!((got.n_mv / n - 1.0).abs() < 2e-3, "{} vs {n}", got.n_mv);
    assert_eq!(got.scale, ComfortScale::of(n));
    assert!(zone.n_mv_lower_bound.is_none());
    // 1 s blocks: 309 closed, 61 whole 5 s values, 60 in the zone, 1 in the next.
    assert_eq!(r.incomplete_zone_values, 1);
}

/// An absent axis stays absent: no C_Cx, no a_XP95, no N_MV; the lower bound from y and z.
#[test]
fn an_absent_axis_is_never_zero() {
    let record = Record {
        rate_hz: 200.0,
        seconds: 302.0,
        x: None,
        y: Some(Y),
        z: Some(Z),
    };
    let mut m = meter();
    record.run(&mut m, |_| 1.0);
    let r = m.take_report();
    assert!(r
        .continuous
        .iter()
        .all(|c| c.c_c_m_per_s2.longitudinal.is_none() && c.c_c_m_per_s2.vertical.is_some()));
    let zone = &r.zones[0];
    assert!(zone.mean_comfort.is_none());
    assert!(zone.p95_m_per_s2.longitudinal.is_none());
    let (y, z) = (expected(Y, Weighting::Wd), expected(Z, Weighting::Wb));
    let bound = zone.n_mv_lower_bound.expect("y and z present");
    let want = 6.0 * (y * y + z * z).sqrt();
    assert!((bound / want - 1.0).abs() < 2e-3, "{bound} vs {want}");
}

/// The zone takes the non-overlapping 5 s values (readings at blocks 5, 10, …) and their 95th
/// percentile: three of its 60 values loud (z three times louder in [100, 105), [150, 155),
/// [200, 205) s), so the sorted values' index 56.05 sits 5 % of the way from the largest quiet
/// value to the smallest loud one.
#[test]
fn the_zone_takes_the_95th_percentile_of_its_non_overlapping_values() {
    let record = Record {
        rate_hz: 200.0,
        seconds: 301.0,
        x: Some(X),
        y: Some(Y),
        z: Some(Z),
    };
    let loud = |t: f64| {
        [100.0, 150.0, 200.0]
            .iter()
            .any(|s| (*s..s + 5.0).contains(&t))
    };
    let mut m = meter();
    record.run(&mut m, |t| if loud(t) { 3.0 } else { 1.0 });
    let r = m.take_report();
    let zone = &r.zones[0];
    let values: Vec<f64> = r
        .continuous
        .iter()
        .filter(|c| (c.end_stamp_s % 5.0) == 0.0 && c.end_stamp_s <= 300.0)
        .filter_map(|c| c.c_c_m_per_s2.vertical)
        .collect();
    assert_eq!(values.len(), 60);
    let mut sorted = values.clone();
    sorted.sort_by(f64::total_cmp);
    // The three loud values are the three largest, about three times the others.
    assert!(sorted[57] > 2.5 * sorted[56], "{:?}", &sorted[55..]);
    let want = sorted[56] + 0.05 * (sorted[57] - sorted[56]);
    let got = zone.p95_m_per_s2.vertical.expect("z present");
    assert!((got / want - 1.0).abs() < 1e-12, "{got} vs {want}");
    // Nearest rank (the 57th smallest) would read sorted[56]: the rule makes a difference.
    assert!(got > sorted[56] * 1.05);
}

/// Hand-computed: sorted 1, 2, 3, 10, p = 0.95: h = 3·0.95 = 2.85, 3 + 0.85·(10 − 3) = 8.95;
/// 1..=60 (any order): h = 56.05, 57 + 0.05 = 57.05; the ends are the extremes.
#[test]
fn percentile_by_linear_interpolation_hand_cases() {
    let p = |v: &[f64], q: f64| percentile(v, q).expect("valid");
    assert!((p(&[10.0, 2.0, 1.0, 3.0], 0.95) - 8.95).abs() < 1e-12);
    let mut v: Vec<f64> = (1..=60).map(f64::from).collect();
    v.reverse();
    assert!((p(&v, 0.95) - 57.05).abs() < 1e-12);
    assert_eq!(p(&v, 0.0), 1.0);
    assert_eq!(p(&v, 1.0), 60.0);
    assert_eq!(p(&[4.0], 0.95), 4.0);
    assert_eq!(percentile(&[], 0.95), Err(En12299Error::NoValues));
    assert!(matches!(
        percentile(&[1.0, f64::NAN], 0.5),
        Err(En12299Error::NonFiniteValue { index: 1, .. })
    ));
    assert!(matches!(
        percentile(&[1.0], 1.5),
        Err(En12299Error::InvalidFraction { .. })
    ));
}

/// EN 12299's scale: < 1, [1, 2), [2, 4), [4, 5), ≥ 5.
#[test]
fn the_scale_words_at_their_bounds() {
    use ComfortScale::*;
    for (n, scale) in [
        (0.0, VeryComfortable),
        (0.999, VeryComfortable),
        (1.0, Comfortable),
        (1.999, Comfortable),
        (2.0, Medium),
        (3.999, Medium),
        (4.0, Uncomfortable),
        (4.999, Uncomfortable),
        (5.0, VeryUncomfortable),
        (f64::NAN, VeryUncomfortable),
    ] {
        assert_eq!(ComfortScale::of(n), scale, "N = {n}");
    }
    assert_eq!(Medium.words(), "medium");
}

/// A 1 s hole in the stamps (beyond the 0.25 s gap limit) ends the run: its 39 values are not
/// a zone; the next run's zone starts at its first stamp and is reported after 300 s more.
#[test]
fn a_gap_ends_the_incomplete_zone() {
    let rate = 200.0;
    let mut m = meter();
    let tone = |t: f64| Z.amplitude * (TAU * Z.freq_hz * t).sin() + G;
    let sample = |t: f64| LinearSample {
        stamp_s: t,
        longitudinal_m_per_s2: None,
        lateral_m_per_s2: None,
        vertical_m_per_s2: Some(tone(t)),
    };
    for i in 0..(200.0 * rate) as u64 {
        m.push(sample(i as f64 / rate));
    }
    let restart = 201.0;
    for i in 0..(302.0 * rate) as u64 {
        m.push(sample(restart + i as f64 / rate));
    }
    let r = m.take_report();
    assert_eq!(r.counts.gaps, 1);
    assert_eq!(r.zones.len(), 1);
    assert_eq!(r.zones[0].start_stamp_s, restart);
    // First run: 199 blocks, 39 values; second: 301 blocks, 60 in the zone and 0 after.
    assert_eq!(r.incomplete_zone_values, 39);
    let z = r.zones[0].p95_m_per_s2.vertical.expect("z");
    let want = expected(Z, Weighting::Wb);
    assert!((z / want - 1.0).abs() < 2e-3, "{z} vs {want}");
}
