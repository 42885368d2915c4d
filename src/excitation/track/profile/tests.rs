use super::super::synthetic::SplitMix64;
use super::super::{welch_psd, TabulatedPsd};
use super::*;
use crate::params::{WelchOptions, Window};

fn csv_error_text(text: &str) -> String {
    match Profile::from_csv_reader(text.as_bytes()) {
        Ok(p) => panic!("expected an error, got {} rows", p.len()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn reads_csv_with_any_spacing_column_order_and_comments() {
    let text = "# measured 2024\nleft_m, x_m ,right_m,extra\n0.001,0.0,0.002,a\n0.003,0.25,0.004,b\n\n-0.001,1.0,0.0,c\n";
    let p = Profile::from_csv_reader(text.as_bytes()).unwrap();
    assert_eq!(p.x_m, vec![0.0, 0.25, 1.0]);
    assert_eq!(p.left_m, vec![0.001, 0.003, -0.001]);
    assert_eq!(p.right_m, vec![0.002, 0.004, 0.0]);
}

#[test]
fn non_monotone_x_names_line_and_values() {
    let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n1,0,0\n0.5,0,0\n");
    assert!(
        err.contains("line 4") && err.contains("x_m = 0.5") && err.contains("previous x_m = 1"),
        "{err}"
    );
    let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n0,0,0\n");
    assert!(err.contains("line 3") && err.contains("x_m = 0 "), "{err}");
}

#[test]
fn line_numbers_count_comments_and_crlf() {
    let err = csv_error_text("# survey 2024\r\nx_m,left_m,right_m\r\n0,0,0\r\n1,0,0\r\n2,1\r\n");
    assert!(err.contains("line 5") && err.contains("`2,1`"), "{err}");
    let err = csv_error_text("# a\n# b\nx_m,left_m,right_m\n0,0,0\n# c\n1,0,0\n0.5,0,0\n");
    assert!(err.contains("line 7") && err.contains("x_m = 0.5"), "{err}");
    let err = csv_error_text("# a\nx_m,right_m\n0,0\n");
    assert!(
        err.contains("line 2: header `x_m,right_m` has no column `left_m`"),
        "{err}"
    );
}

#[test]
fn nan_and_text_values_name_line_column_and_value() {
    let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n1,NaN,0\n");
    assert!(
        err.contains("line 3") && err.contains("`left_m` = `NaN`"),
        "{err}"
    );
    let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n1,0,0.0o2\n");
    assert!(
        err.contains("line 3") && err.contains("`right_m` = `0.0o2`"),
        "{err}"
    );
    let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n1,0,inf\n");
    assert!(err.contains("`right_m` = `inf`"), "{err}");
}

#[test]
fn missing_column_or_field_is_named() {
    let err = csv_error_text("x_m,left_m\n0,0\n1,0\n");
    assert!(
        err.contains("line 1") && err.contains("`right_m`") && err.contains("`x_m,left_m`"),
        "{err}"
    );
    let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n1,0\n");
    assert!(
        err.contains("line 3") && err.contains("`right_m`") && err.contains("`1,0`"),
        "{err}"
    );
}

#[test]
fn empty_or_header_only_files_are_rejected() {
    let err = csv_error_text("");
    assert!(err.contains("<reader>: empty file"), "{err}");
    let err = csv_error_text("x_m,left_m,right_m\n");
    assert!(err.contains("0 data row(s)"), "{err}");
    let err = csv_error_text("x_m,left_m,right_m\n0,0,0\n");
    assert!(err.contains("1 data row(s)"), "{err}");
}

#[test]
fn missing_file_names_the_path() {
    let err = Profile::from_csv_path("/nonexistent/dir/profile.csv")
        .unwrap_err()
        .to_string();
    assert!(err.contains("/nonexistent/dir/profile.csv"), "{err}");
}

#[test]
fn resampling_a_linear_profile_is_exact() {
    let x = vec![0.0, 0.07, 0.31, 0.32, 1.5, 2.9, 3.0];
    let left = x.iter().map(|v| 0.002 * v - 0.001).collect();
    let right = x.iter().map(|v| -0.003 * v + 0.0005).collect();
    let p = Profile::new(x, left, right).unwrap();
    let r = p.resample(0.13).unwrap();
    assert_eq!(r.len(), 24); // 0, 0.13, …, 2.99
    for i in 0..r.len() {
        let xi = i as f64 * 0.13;
        assert!((r.x_m[i] - xi).abs() < 1e-12);
        assert!((r.left_m[i] - (0.002 * xi - 0.001)).abs() < 1e-15);
        assert!((r.right_m[i] - (-0.003 * xi + 0.0005)).abs() < 1e-15);
    }
}

#[test]
fn resample_rejects_bad_step_and_bad_fields() {
    let p = Profile::new(vec![0.0, 1.0], vec![0.0; 2], vec![0.0; 2]).unwrap();
    for dx in [0.0, -0.1, f64::NAN, 1e-12] {
        let err = p.resample(dx).unwrap_err().to_string();
        assert!(err.starts_with("dx_m = "), "{err}");
    }
    let bad = Profile {
        x_m: vec![0.0, 1.0, 1.0],
        left_m: vec![0.0; 3],
        right_m: vec![0.0; 3],
    };
    assert!(bad
        .resample(0.1)
        .unwrap_err()
        .to_string()
        .contains("x_m[2] = 1"));
    let bad = Profile {
        x_m: vec![0.0, 1.0],
        left_m: vec![0.0; 3],
        right_m: vec![0.0; 2],
    };
    assert!(bad
        .resample(0.1)
        .unwrap_err()
        .to_string()
        .contains("left_m has 3 values"));
}

#[test]
fn linear_resampling_attenuates_as_documented() {
    // a unit cosine at 1 cycle/m sampled every 0.1 m, resampled to 0.13 m
    let (dx0, n_tone) = (0.1, 1.0);
    let x: Vec<f64> = (0..40_000).map(|i| i as f64 * dx0).collect();
    let z: Vec<f64> = x
        .iter()
        .map(|x| (2.0 * std::f64::consts::PI * n_tone * x + 0.4).cos())
        .collect();
    let uniform = Profile::new(x, z.clone(), z)
        .unwrap()
        .resample(0.13)
        .unwrap();
    let psd = welch_psd(&uniform.left_m, 0.13, &WelchOptions::default()).unwrap();
    let retained = integral(&psd) / 0.5;
    let theta = 2.0 * std::f64::consts::PI * n_tone * dx0;
    let predicted = 1.0 - (1.0 - theta.cos()) / 3.0; // 0.936
    assert!(
        (retained - predicted).abs() < 0.005,
        "retained {retained}, predicted {predicted}"
    );
}

fn white_noise(count: usize, sigma: f64, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    (0..count).map(|_| sigma * rng.next_gaussian()).collect()
}

fn integral(psd: &TabulatedPsd) -> f64 {
    let n = psd.n_cyc_per_m();
    let dn = n[1] - n[0];
    psd.s_m3().iter().sum::<f64>() * dn
}

#[test]
fn sinusoid_power_is_its_mean_square_for_every_window() {
    let dx = 0.13;
    let nfft = 256;
    let amplitude = 2e-3;
    let n_tone = 20.0 / (nfft as f64 * dx); // on bin 20
    let samples: Vec<f64> = (0..4096)
        .map(|i| amplitude * (2.0 * std::f64::consts::PI * n_tone * i as f64 * dx + 0.3).cos())
        .collect();
    for window in [Window::Hann, Window::Hamming, Window::Rectangular] {
        let opts = WelchOptions {
            nfft,
            window,
            ..WelchOptions::default()
        };
        let psd = welch_psd(&samples, dx, &opts).unwrap();
        let power = integral(&psd);
        assert!(
            (power / (amplitude * amplitude / 2.0) - 1.0).abs() < 1e-3,
            "{window:?}: {power}"
        );
    }
}

#[test]
fn white_noise_level_is_two_sigma_squared_dx() {
    let (dx, sigma) = (0.13, 1e-3);
    let samples = white_noise(1 << 16, sigma, 7);
    let psd = welch_psd(&samples, dx, &WelchOptions::default()).unwrap();
    let level = psd.s_m3().iter().sum::<f64>() / psd.s_m3().len() as f64;
    // 512 bins × ~120 segments: relative scatter of the mean ≈ 1/√(512·120/2) ≈ 0.6 %
    assert!(
        (level / (2.0 * sigma * sigma * dx) - 1.0).abs() < 0.03,
        "level {level}"
    );
    let variance = samples.iter().map(|v| v * v).sum::<f64>() / samples.len() as f64;
    assert!((integral(&psd) / variance - 1.0).abs() < 0.03);
}

#[test]
fn welch_rejects_bad_options_and_short_or_nan_input() {
    let samples = vec![0.0; 100];
    let opts = WelchOptions {
        nfft: 128,
        ..WelchOptions::default()
    };
    let err = welch_psd(&samples, 0.13, &opts).unwrap_err().to_string();
    assert!(
        err.contains("100 samples") && err.contains("nfft = 128"),
        "{err}"
    );
    let opts = WelchOptions {
        overlap: 1.0,
        nfft: 16,
        ..WelchOptions::default()
    };
    assert!(welch_psd(&samples, 0.13, &opts)
        .unwrap_err()
        .to_string()
        .contains("track.welch.overlap = 1"));
    let opts = WelchOptions {
        nfft: 16,
        ..WelchOptions::default()
    };
    assert!(welch_psd(&samples, -1.0, &opts)
        .unwrap_err()
        .to_string()
        .contains("dx_m = -1"));
    let mut with_nan = samples.clone();
    with_nan[42] = f64::NAN;
    assert!(welch_psd(&with_nan, 0.13, &opts)
        .unwrap_err()
        .to_string()
        .contains("samples[42] = NaN"));
}

#[test]
fn hop_follows_overlap() {
    let opts = WelchOptions::default();
    assert_eq!(opts.hop(), 512);
    assert_eq!(
        WelchOptions {
            overlap: 0.75,
            ..opts
        }
        .hop(),
        256
    );
    assert_eq!(
        WelchOptions {
            overlap: 0.0,
            ..opts
        }
        .hop(),
        1024
    );
}
