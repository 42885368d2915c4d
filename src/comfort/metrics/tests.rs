use super::*;

fn assert_rel(got: f64, expected: f64, tol: f64) {
    let rel = (got - expected).abs() / expected.abs();
    assert!(rel <= tol, "got {got}, expected {expected}, rel {rel}");
}

fn uniform_grid(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = ((hi - lo) / step).round() as usize;
    (0..=n).map(|i| lo + step * i as f64).collect()
}

#[test]
fn single_sinusoid_gives_weighted_rms_w_a_over_root_two() {
    let (f, a) = (6.0, 0.3);
    let lines = [Line {
        freq_hz: f,
        amplitude: a,
    }];
    for w in Weighting::ALL {
        let ms = line_mean_square(&lines, Band::OVERALL, Some(w)).unwrap();
        assert_rel(ms.sqrt(), w.magnitude(f) * a / 2f64.sqrt(), 1e-14);
    }
    let ms = line_mean_square(&lines, Band::OVERALL, None).unwrap();
    assert_rel(ms.sqrt(), a / 2f64.sqrt(), 1e-14);
}

#[test]
fn lines_outside_the_band_are_not_counted() {
    let lines = [
        Line {
            freq_hz: 3.99,
            amplitude: 10.0,
        },
        Line {
            freq_hz: 4.0,
            amplitude: 1.0,
        },
        Line {
            freq_hz: 8.0,
            amplitude: 2.0,
        },
        Line {
            freq_hz: 8.01,
            amplitude: 10.0,
        },
    ];
    let ms = line_mean_square(&lines, Band::BAND_4_8, None).unwrap();
    assert_rel(ms, 0.5 * (1.0 + 4.0), 1e-15);
    let outside = [Line {
        freq_hz: 25.0,
        amplitude: 1.0,
    }];
    assert_eq!(
        line_mean_square(&outside, Band::OVERALL, Some(Weighting::Wk)).unwrap(),
        0.0
    );
}

#[test]
fn flat_psd_gives_root_s0_delta_f_on_a_uniform_grid() {
    let s0 = 2.5e-3;
    let freq = uniform_grid(0.0, 30.0, 0.1);
    let psd = vec![s0; freq.len()];
    let spectrum = Spectrum::new(&freq, &psd).unwrap();
    for band in [
        Band::OVERALL,
        Band::BAND_4_8,
        Band {
            lo_hz: 0.55,
            hi_hz: 19.97,
        },
    ] {
        let rms = mean_square(spectrum, band, None).unwrap().sqrt();
        assert_rel(rms, (s0 * (band.hi_hz - band.lo_hz)).sqrt(), 1e-12);
    }
}

#[test]
fn flat_psd_gives_root_s0_delta_f_on_a_non_uniform_grid() {
    let s0 = 4.0e-4;
    // Geometric grid: no point falls on 0.5, 4, 8 or 20 Hz.
    let freq: Vec<f64> = (0..200).map(|i| 0.3 * 1.023f64.powi(i)).collect();
    let psd = vec![s0; freq.len()];
    let spectrum = Spectrum::new(&freq, &psd).unwrap();
    for band in [Band::OVERALL, Band::BAND_4_8] {
        let rms = mean_square(spectrum, band, None).unwrap().sqrt();
        assert_rel(rms, (s0 * (band.hi_hz - band.lo_hz)).sqrt(), 1e-12);
    }
}

#[test]
fn linear_psd_is_integrated_exactly_with_edge_interpolation() {
    // S = f is linear, so trapezoid + linear edge interpolation is exact.
    let freq = [0.0, 1.3, 2.0, 7.1, 9.0, 25.0];
    let spectrum = Spectrum::new(&freq, &freq).unwrap();
    let ms = mean_square(spectrum, Band::BAND_4_8, None).unwrap();
    assert_rel(ms, 0.5 * (8.0 * 8.0 - 4.0 * 4.0), 1e-13);
}

/// A smooth, resonant, track-like acceleration PSD.
fn smooth_psd(f: f64) -> f64 {
    let resonance = 1.0 / (1.0 + ((f - 1.2) / 0.4).powi(2));
    let bogie = 0.3 / (1.0 + ((f - 6.0) / 1.0).powi(2));
    1e-3 * (resonance + bogie)
}

#[test]
fn halving_the_grid_step_changes_rms_by_less_than_1e_4() {
    let weightings = [None, Some(Weighting::Wk), Some(Weighting::We)];
    for w in weightings {
        for band in [Band::OVERALL, Band::BAND_4_8] {
            let coarse = rms_on_grid(0.02, band, w);
            let fine = rms_on_grid(0.01, band, w);
            let rel = (coarse - fine).abs() / fine;
            assert!(rel < 1e-4, "{w:?} {band:?}: rel change {rel}");
        }
    }
}

fn rms_on_grid(step: f64, band: Band, w: Option<Weighting>) -> f64 {
    let freq = uniform_grid(0.0, 25.0, step);
    let psd: Vec<f64> = freq.iter().map(|&f| smooth_psd(f)).collect();
    let spectrum = Spectrum::new(&freq, &psd).unwrap();
    mean_square(spectrum, band, w).unwrap().sqrt()
}

#[test]
fn bad_spectra_and_bands_are_errors() {
    let f = [0.0, 10.0, 30.0];
    let s = [1.0, 1.0, 1.0];
    let ok = Spectrum {
        freq_hz: &f,
        psd: &s,
    };
    let short = Spectrum {
        freq_hz: &f,
        psd: &s[..2],
    };
    assert!(matches!(
        mean_square(short, Band::OVERALL, None),
        Err(ComfortError::LengthMismatch { .. })
    ));
    let unsorted = [0.0, 30.0, 10.0];
    let bad = Spectrum {
        freq_hz: &unsorted,
        psd: &s,
    };
    assert!(matches!(
        mean_square(bad, Band::OVERALL, None),
        Err(ComfortError::GridNotIncreasing { index: 2, .. })
    ));
    let negative = [1.0, -1.0, 1.0];
    let bad = Spectrum {
        freq_hz: &f,
        psd: &negative,
    };
    assert!(matches!(
        mean_square(bad, Band::OVERALL, None),
        Err(ComfortError::NegativePsd { index: 1, .. })
    ));
    let nan = [1.0, f64::NAN, 1.0];
    let bad = Spectrum {
        freq_hz: &f,
        psd: &nan,
    };
    assert!(matches!(
        mean_square(bad, Band::OVERALL, None),
        Err(ComfortError::NonFinite { .. })
    ));
    let narrow = Band {
        lo_hz: 0.5,
        hi_hz: 40.0,
    };
    assert!(matches!(
        mean_square(ok, narrow, None),
        Err(ComfortError::BandNotCovered { .. })
    ));
    let inverted = Band {
        lo_hz: 8.0,
        hi_hz: 4.0,
    };
    assert!(matches!(
        mean_square(ok, inverted, None),
        Err(ComfortError::InvalidBand { .. })
    ));
    let one = Spectrum {
        freq_hz: &f[..1],
        psd: &s[..1],
    };
    assert!(matches!(
        mean_square(one, Band::OVERALL, None),
        Err(ComfortError::TooFewPoints { len: 1 })
    ));
    let lines = [Line {
        freq_hz: 5.0,
        amplitude: f64::NAN,
    }];
    assert!(matches!(
        line_mean_square(&lines, Band::OVERALL, None),
        Err(ComfortError::InvalidLine { index: 0, .. })
    ));
}

#[test]
fn parts_add_in_mean_square() {
    let parts = Parts::from_mean_squares(9.0, 16.0, 40.0).unwrap();
    assert_eq!(
        parts,
        Parts {
            track: 3.0,
            wheel: 4.0,
            total: 5.0,
            wheel_worst_case: 40f64.sqrt(),
            total_worst_case: 7.0,
        }
    );
    assert!(Parts::from_mean_squares(-1.0, 1.0, 1.0).is_err());
    assert!(Parts::from_mean_squares(1.0, f64::NAN, 1.0).is_err());
    assert!(Parts::from_mean_squares(1.0, 1.0, -1.0).is_err());
}

#[test]
fn point_vibration_total_value_uses_the_comfort_factors() {
    assert_eq!(point_vibration_total_value(0.3, 0.0, 0.0), 0.3);
    assert_rel(point_vibration_total_value(0.0, 1.0, 0.0), 0.63, 1e-15);
    assert_rel(point_vibration_total_value(0.0, 0.0, 1.0), 0.40, 1e-15);
    let expected = (0.5f64.powi(2) + (0.63f64 * 0.2).powi(2) + (0.4f64 * 0.1).powi(2)).sqrt();
    assert_rel(point_vibration_total_value(0.5, 0.2, 0.1), expected, 1e-15);
}
