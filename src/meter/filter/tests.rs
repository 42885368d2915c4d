use super::*;

/// ISO 8041-1's frequency-weighting acceptance limit the meter is held to, as a gain ratio:
/// ±1 dB (+12.2 %/−10.9 %) inside the nominal range (docs/meter.md says where it comes from
/// and how sure we are of it).
const ISO_8041_UPPER: f64 = 0.122;
const ISO_8041_LOWER: f64 = -0.109;

/// The design's own bound on |H_digital/|W| − 1| at the one-third-octave centres up to the
/// guaranteed top (docs/meter.md's tables): the fit's residual, measured when the design was
/// made; a regression in the fit or the sections shows here first.
fn design_bound(rate_hz: f64) -> f64 {
    if rate_hz >= 1000.0 {
        1e-5
    } else {
        0.02
    }
}

fn chains() -> [(Weighting, Input); 4] {
    [
        (Weighting::Wk, Input::Acceleration),
        (Weighting::We, Input::Acceleration),
        (Weighting::We, Input::DifferencedRate),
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
                worst <= design_bound(rate),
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
                e.abs() <= design_bound(rate),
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
        assert!(e.abs() < design_bound(rate) + 1e-4, "{f} Hz: {e}");
    }
}

#[test]
fn rates_outside_the_range_are_errors_naming_the_rate() {
    for rate in [0.5, f64::NAN, 50_000.0] {
        let err = DigitalWeighting::design(Weighting::Wk, Input::Acceleration, rate).unwrap_err();
        assert!(err.to_string().contains(&rate.to_string()), "{err}");
    }
}
