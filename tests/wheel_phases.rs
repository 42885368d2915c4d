//! The wheel-angle models against independent computations: the expectation over random
//! angles, the worst-case bound, and the earlier (aligned, element-damped) numbers.

use metro_ride::comfort::Parts;
use metro_ride::evaluate::{AxisMetrics, Evaluator, OperatingPoint, RideReport};
use metro_ride::params::{Config, DampingModel, WheelPhases};
use std::f64::consts::PI;

fn report(config: &Config, speed_m_per_s: f64, load_fraction: f64) -> RideReport {
    Evaluator::new(config.clone())
        .expect("evaluator")
        .evaluate(OperatingPoint {
            speed_m_per_s,
            load_fraction,
        })
        .expect("evaluate")
}

fn with_phases(phases: WheelPhases, phase_rad: [f64; 8]) -> Config {
    let mut c = Config::mr73();
    c.wheels.phases = phases;
    c.wheels.phase_rad = phase_rad;
    c
}

/// splitmix64: a reproducible stream of uniform angles for the draws.
struct Angles(u64);

impl Angles {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        2.0 * PI * (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// E|Σ_j a_j e^{iθ_j}|² = Σ_j |a_j|² for independent uniform θ_j; per harmonic the variance is
/// (Σ|a_j|²)² − Σ|a_j|⁴ ≤ (Σ|a_j|²)², and two harmonics are uncorrelated (their angles kθ_j
/// differ), so the mean of N draws of a line sum has a standard error of at most
/// √(Σ_k m_k²/N), m_k the expected mean square of line k.
#[test]
fn independent_is_the_mean_of_given_over_random_angles() {
    let (v, load) = (30.0 / 3.6, 1.0);
    let independent = with_phases(WheelPhases::Independent, [0.0; 8]);
    let expected = report(&independent, v, load).vertical.overall.wheel.powi(2);
    let lines = Evaluator::new(independent)
        .expect("evaluator")
        .spectra(OperatingPoint {
            speed_m_per_s: v,
            load_fraction: load,
        })
        .expect("spectra")
        .wheel_lines[0]
        .clone();
    let per_line: Vec<f64> = lines
        .iter()
        .filter(|l| (0.5..=20.0).contains(&l.freq_hz))
        .map(|l| l.amplitude * l.amplitude / 2.0)
        .collect();
    assert!((per_line.iter().sum::<f64>() - expected).abs() <= 1e-9 * expected);

    let draws = 1500;
    let mut angles = Angles(18);
    let mut sum = 0.0;
    let mut worst_case = 0.0;
    for _ in 0..draws {
        let phase_rad = std::array::from_fn(|_| angles.next());
        let r = report(&with_phases(WheelPhases::Given, phase_rad), v, load);
        sum += r.vertical.overall.wheel.powi(2);
        // No draw exceeds the bound.
        let bound = r.vertical.overall.wheel_worst_case;
        assert!(r.vertical.overall.wheel <= bound * (1.0 + 1e-12));
        worst_case = bound;
    }
    let mean = sum / draws as f64;
    let standard_error = (per_line.iter().map(|m| m * m).sum::<f64>() / draws as f64).sqrt();
    assert!(
        (mean - expected).abs() <= 4.0 * standard_error,
        "mean of {draws} draws {mean} vs expected {expected} (standard error ≤ {standard_error})"
    );
    // The tolerance is tight enough to tell the models apart.
    let aligned = report(&with_phases(WheelPhases::Aligned, [0.0; 8]), v, load)
        .vertical
        .overall
        .wheel
        .powi(2);
    assert!((aligned - expected).abs() > 8.0 * standard_error);
    assert!(worst_case.powi(2) > aligned);
}

/// With one harmonic, angles that turn every wheel's contribution to one phase reach the
/// bound Σ|a_j|. The angles are found from mean squares alone: with wheel 0 at angle 0 and
/// wheel j at φ, |a_0 + a_j e^{−iφ}|² = |a_0|² + |a_j|² + 2|a_0 a_j| cos(γ_j − φ).
#[test]
fn worst_case_bound_is_reached_when_every_wheel_is_in_phase() {
    let (v, load) = (45.0 / 3.6, 1.0);
    let single = |wheels: &[(usize, f64)]| -> f64 {
        let mut c = with_phases(WheelPhases::Given, [0.0; 8]);
        c.wheels.harmonics = 1;
        let (oor, ecc) = (c.wheels.oor_m, c.wheels.eccentricity_m);
        c.wheels.oor_m = [0.0; 8];
        c.wheels.eccentricity_m = [0.0; 8];
        for &(j, phase) in wheels {
            c.wheels.oor_m[j] = oor[j];
            c.wheels.eccentricity_m[j] = ecc[j];
            c.wheels.phase_rad[j] = phase;
        }
        report(&c, v, load).vertical.overall.wheel.powi(2)
    };
    let own: Vec<f64> = (0..8).map(|j| single(&[(j, 0.0)])).collect();
    let mut phase_rad = [0.0; 8];
    for j in 1..8 {
        let base = own[0] + own[j];
        let cos = single(&[(0, 0.0), (j, 0.0)]) - base;
        let sin = single(&[(0, 0.0), (j, PI / 2.0)]) - base;
        phase_rad[j] = sin.atan2(cos);
    }
    let mut c = with_phases(WheelPhases::Given, phase_rad);
    c.wheels.harmonics = 1;
    let aligned_contributions = report(&c, v, load).vertical.overall;
    let bound = own.iter().map(|m| m.sqrt()).sum::<f64>();
    assert!(
        (aligned_contributions.wheel - bound).abs() <= 1e-9 * bound,
        "{} vs Σ|a_j| {bound}",
        aligned_contributions.wheel
    );
    assert!((aligned_contributions.wheel_worst_case - bound).abs() <= 1e-9 * bound);
    // Independent angles: √(Σ|a_j|²), well below the bound for eight similar wheels.
    c.wheels.phases = WheelPhases::Independent;
    let independent = report(&c, v, load).vertical.overall.wheel;
    let own_sum = own.iter().sum::<f64>().sqrt();
    assert!((independent - own_sum).abs() <= 1e-9 * own_sum);
    assert!(independent < 0.6 * bound);
}

/// `--wheel-phases aligned --damping elements` is the model before the two choices existed:
/// tests/data/aligned_elements_reference.json holds what that build printed
/// (`metro_ride rms --format json`) at 32 operating points.
#[test]
fn aligned_angles_with_element_damping_reproduce_the_earlier_numbers_bit_for_bit() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/aligned_elements_reference.json"
    ))
    .expect("reference file");
    let reference: serde_json::Value = serde_json::from_str(&text).expect("json");
    let mut config = Config::mr73();
    config.wheels.phases = WheelPhases::Aligned;
    config.damping.model = DampingModel::Elements;
    let mut e = Evaluator::new(config).expect("evaluator");
    let rows = reference["reports"].as_array().expect("reports");
    assert_eq!(rows.len(), 32);
    for row in rows {
        let op = OperatingPoint {
            speed_m_per_s: row["speed_m_per_s"].as_f64().expect("speed"),
            load_fraction: row["load_fraction"].as_f64().expect("load"),
        };
        let r = e.evaluate(op).expect("evaluate");
        let axes: [(&str, &AxisMetrics); 3] = [
            ("vertical", &r.vertical),
            ("roll", &r.roll),
            ("pitch", &r.pitch),
        ];
        for (name, axis) in axes {
            let metrics: [(&str, &Parts); 3] = [
                ("overall", &axis.overall),
                ("weighted", &axis.weighted),
                ("band", &axis.band),
            ];
            for (metric, parts) in metrics {
                let want = &row[name][metric];
                for (part, got) in [
                    ("track", parts.track),
                    ("wheel", parts.wheel),
                    ("total", parts.total),
                ] {
                    let want = want[part].as_f64().expect("number");
                    assert_eq!(
                        got.to_bits(),
                        want.to_bits(),
                        "{op:?} {name}.{metric}.{part}"
                    );
                }
            }
        }
        let want = row["point_vibration_total_value_m_per_s2"]
            .as_f64()
            .expect("pvtv");
        assert_eq!(
            r.point_vibration_total_value_m_per_s2.to_bits(),
            want.to_bits()
        );
    }
}
