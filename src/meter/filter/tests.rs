use super::*;

/// ISO 8041-1's frequency-weighting acceptance limit the meter is held to, as a gain ratio:
/// ±1 dB (+12.2 %/−10.9 %) inside the nominal range (docs/meter.md says where it comes from
/// and how sure we are of it).
const ISO_8041_UPPER: f64 = 0.122;
const ISO_8041_LOWER: f64 = -0.109;

fn chains() -> [(Weighting, Input); 4] {
    [
        (Weighting::Wk, Input::Acceleration),
        (Weighting::We, Input::Acceleration),
        (Weighting::We, Input::Rate),
        (Weighting::Wd, Input::Acceleration),
    ]
}

/// The error table of docs/meter.md (`cargo test --release --lib meter::filter -- --nocapture`
/// prints it).
#[test]
fn gain_error_at_third_octave_centres_within_iso_8041_and_the_design_bound() {
    for rate in [100.0, 200.0, 1000.0] {
        let top = guaranteed_top_hz(rate);
        for (w, input) in chains() {
            let d = DigitalWeighting::design(w, input, rate).unwrap();
            let mut row = format!("{rate:>6} Hz {w:?} {input:?}:");
            let mut worst = 0.0f64;
            for f in third_octave_centres(top) {
                let e = d.relative_error(f);
                row += &format!(" {f:.3}:{:+.2e}", e);
                assert!(
                    (ISO_8041_LOWER..=ISO_8041_UPPER).contains(&e),
                    "{w:?} {input:?} at {rate} Hz, {f} Hz: {e}"
                );
                worst = worst.max(e.abs());
            }
            eprintln!("{row} | max {worst:.2e}");
            assert!(
                worst <= design_bound(w, rate),
                "{w:?} {input:?} at {rate} Hz: worst {worst}"
            );
        }
    }
}

/// Wf (MSDV) on its own band 0.1-0.63 Hz at the rates the channel runs it at (≤ 100 Hz block
/// means), same limits.
#[test]
fn wf_within_the_design_bound_on_its_band() {
    for rate in [50.0, 66.7, 100.0] {
        let d = DigitalWeighting::design(Weighting::Wf, Input::Acceleration, rate).unwrap();
        for f in [0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63] {
            let e = d.relative_error(f);
            assert!(
                e.abs() <= design_bound(Weighting::Wf, rate),
                "Wf at {rate} Hz, {f} Hz: {e}"
            );
        }
    }
}

/// Settled at 9.81 m/s², a constant input gives zero out: the high pass's double zero at DC is
/// exact to rounding (b0 + b1 + b2 ≈ 1e-16·b0), amplified by the pole's 1/(1 + a1 + a2) ≈ 1e5
/// at 1 kHz: ≤ 1e-9 m/s², six orders below a perceptible 1e-3 m/s².
#[test]
fn gravity_settled_filter_outputs_nothing() {
    for rate in [100.0, 1000.0] {
        let mut d = DigitalWeighting::design(Weighting::Wk, Input::Acceleration, rate).unwrap();
        d.settle_at(9.81);
        let mut worst = 0.0f64;
        for _ in 0..(10.0 * rate) as usize {
            worst = worst.max(d.process(9.81).abs());
        }
        assert!(worst < 1e-9, "{rate} Hz: {worst}");
    }
}

/// An unsettled filter shows why settling matters: a 9.81 step into Wk rings at ≈ 1 m/s².
#[test]
fn unsettled_gravity_step_would_dominate() {
    let mut d = DigitalWeighting::design(Weighting::Wk, Input::Acceleration, 200.0).unwrap();
    let peak = (0..400).map(|_| d.process(9.81).abs()).fold(0.0, f64::max);
    assert!(peak > 0.5, "{peak}");
}

/// Sinusoids at one-third-octave centres through the filter in time (1000 Hz; steady state
/// after 20 s of settling, rms over whole periods of the next 20 s): |W(f)|·A/√2 within the
/// design bound plus the rms estimate's leakage (< 1e-4 over ≥ 10 periods).
#[test]
fn time_domain_sinusoid_gain_matches_the_magnitude() {
    let rate = 1000.0;
    for f in [0.5012f64, 1.0, 3.981, 10.0, 25.12, 63.1] {
        let mut d = DigitalWeighting::design(Weighting::Wk, Input::Acceleration, rate).unwrap();
        let periods = (20.0 * f).ceil();
        let n = (periods / f * rate).round() as usize;
        let x = |i: usize| (std::f64::consts::TAU * f * i as f64 / rate).sin();
        (0..n).for_each(|i| {
            d.process(x(i));
        });
        let ms: f64 = (n..2 * n).map(|i| d.process(x(i)).powi(2)).sum::<f64>() / n as f64;
        let expected = Weighting::Wk.magnitude(f) / 2f64.sqrt();
        let e = ms.sqrt() / expected - 1.0;
        assert!(
            e.abs() < design_bound(Weighting::Wk, rate) + 1e-4,
            "{f} Hz: {e}"
        );
    }
}

#[test]
fn rates_outside_the_range_are_errors_naming_the_rate() {
    for rate in [0.5, 1.0, 1.2, f64::NAN, f64::INFINITY, 25_001.0, 50_000.0] {
        let err = DigitalWeighting::design(Weighting::Wk, Input::Acceleration, rate).unwrap_err();
        assert!(err.to_string().contains(&rate.to_string()), "{err}");
    }
}

/// Rates the sweep designs at: the round ones of the issue, the synthetic record's 10 kHz
/// top, the range's ends, and 400 log-spaced over the whole accepted range (so no rate between them is special).
fn sweep_rates() -> Vec<f64> {
    let [lo, hi] = RATE_RANGE_HZ;
    let mut rates = vec![
        1.25, 2.0, 5.0, 10.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 4000.0, 5000.0, 7000.0,
        7500.0, 10_000.0, 20_000.0, 25_000.0,
    ];
    rates.extend((0..400).map(|i| lo * (hi / lo).powf(f64::from(i) / 399.0)));
    rates.into_iter().map(|r: f64| r.clamp(lo, hi)).collect()
}

/// Worst |H_digital(f)/W(f)| − 1 over 400 log-spaced frequencies of the guaranteed band and
/// its one-third-octave centres (others than the 64 the design checks itself on), and where.
fn worst_in_band(d: &DigitalWeighting) -> (f64, f64) {
    let [lo, hi] = guaranteed_band(d.weighting(), d.rate_hz());
    let mut freqs: Vec<f64> = (0..400)
        .map(|i| lo * (hi / lo).powf((f64::from(i) + 0.5) / 400.0))
        .collect();
    freqs.extend(third_octave_centres(hi).into_iter().filter(|&f| f >= lo));
    freqs.push(hi);
    freqs
        .into_iter()
        .map(|f| (d.relative_error(f), f))
        .fold((0.0, 0.0), |w, (e, f)| {
            if e.abs() > w.0.abs() || e.is_nan() {
                (e, f)
            } else {
                w
            }
        })
}

/// Every rate the meter accepts, every weighting it can run (Wk, Wd, We on accelerations and
/// on rates, Wb, the thesis's Wk, and Wf at the block rate the vertical channel runs it at):
/// the design succeeds and its gain is within the stated bound, and ISO 8041-1's ±1 dB, of the
/// analog weighting over the guaranteed band. On main before the fix, We on rates failed from
/// 2 kHz (4.8e-4), was +133 % at 5 kHz and could not be designed from 7.5 kHz.
/// `cargo test --release --lib meter::filter::tests::every_accepted -- --nocapture` prints the
/// worst error per rate (docs/meter.md's sweep table).
#[test]
fn every_accepted_rate_holds_the_design_bound_against_the_analog_weighting() {
    let chains = [
        (Weighting::Wk, Input::Acceleration),
        (Weighting::We, Input::Acceleration),
        (Weighting::We, Input::Rate),
        (Weighting::Wd, Input::Acceleration),
        (Weighting::Wb, Input::Acceleration),
        (Weighting::WkThesisEq511, Input::Acceleration),
    ];
    let mut worst_overall = [(0.0f64, 0.0f64); 7];
    for rate in sweep_rates() {
        let block_rate = rate / (rate / 100.0).ceil().max(1.0);
        let mut row = format!("{rate:>9.2} Hz:");
        let designs = chains.iter().map(|&(w, input)| (w, input, rate)).chain([(
            Weighting::Wf,
            Input::Acceleration,
            block_rate,
        )]);
        for (k, (w, input, r)) in designs.enumerate() {
            let d = DigitalWeighting::design(w, input, r)
                .unwrap_or_else(|e| panic!("{w:?} {input:?} at {r} Hz: {e}"));
            let (e, f) = worst_in_band(&d);
            let bound = design_bound(w, r);
            assert!(
                e.abs() <= bound && (ISO_8041_LOWER..=ISO_8041_UPPER).contains(&e),
                "{w:?} {input:?} at {r} Hz, {f} Hz: {e} (bound {bound})"
            );
            row += &format!(" {w:?}/{input:?} {e:+.1e}");
            if e.abs() > worst_overall[k].0.abs() {
                worst_overall[k] = (e, r);
            }
        }
        eprintln!("{row}");
    }
    eprintln!("worst (error, rate): {worst_overall:?}");
}

/// A design that misses its bound is refused, not run: Wf's sub-hertz poles at 20 kHz (the
/// meter runs Wf on ≤ 100 Hz block means; asked for it at the full rate, it says no).
#[test]
fn a_design_missing_its_bound_is_refused() {
    let err = DigitalWeighting::design(Weighting::Wf, Input::Acceleration, 20_000.0).unwrap_err();
    assert_eq!(
        err,
        MeterError::Design {
            weighting: Weighting::Wf,
            rate_hz: 20_000.0
        }
    );
}
