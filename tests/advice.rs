//! Speed advice: at a load where the bogie vertical mode meets f_w at some speed v* in the
//! operating range, the advised band excludes v* and the resonance warning fires within the
//! margin around v*; the band is the warning-free neighbourhood of the lowest predicted rms.

use metro_ride::advice::{advise, advise_at, resonance_at, AdviceSettings};
use metro_ride::engine::convert;
use metro_ride::evaluate::{Evaluator, OperatingPoint};
use metro_ride::modal::{Family, Mode};
use metro_ride::msg::Header;
use metro_ride::params::Config;
use std::f64::consts::PI;

fn evaluator() -> Evaluator {
    Evaluator::new(Config::mr73()).expect("evaluator")
}

/// The lowest mode whose dominant family is bogie vertical, and v* = 2πr·f_n (k = 1).
fn bogie_vertical(e: &mut Evaluator, load: f64) -> (usize, Mode, f64) {
    let r = e.config().vehicle.tyre.radius_m;
    let modes = e.modes(load).expect("modes");
    let (i, m) = modes
        .iter()
        .enumerate()
        .find(|(_, m)| m.family == Family::BogieVertical)
        .expect("a bogie vertical mode");
    (i + 1, m.clone(), 2.0 * PI * r * m.natural_frequency_hz)
}

#[test]
fn band_excludes_the_bogie_vertical_resonance_and_the_warning_fires_around_it() {
    let settings = AdviceSettings::default();
    for load in [1.0, 0.5] {
        let mut e = evaluator();
        let (number, mode, v_star) = bogie_vertical(&mut e, load);
        assert!(mode.damping_ratio <= settings.max_damping_ratio);
        assert!(
            (settings.from_m_per_s..=settings.to_m_per_s).contains(&v_star),
            "v* = {:.1} km/h outside the range",
            v_star * 3.6
        );
        let advice = advise_at(
            &mut e,
            OperatingPoint {
                speed_m_per_s: v_star,
                load_fraction: load,
            },
            &settings,
        )
        .expect("advice");
        println!(
            "load {load}: v* = {:.1} km/h ({} at {:.2} Hz); band {:.1}-{:.1} km/h",
            v_star * 3.6,
            mode.label,
            mode.natural_frequency_hz,
            advice.band_min_m_per_s * 3.6,
            advice.band_max_m_per_s * 3.6
        );
        assert!(advice.warning_free);
        assert!(!advice.contains(v_star), "band contains v*");
        // The whole margin around v* is outside the band.
        let m = settings.resonance_margin;
        assert!(!advice.contains(v_star * (1.0 - m)) || !advice.contains(v_star * (1.0 + m)));
        assert!(
            advice.band_max_m_per_s < v_star * (1.0 - m)
                || advice.band_min_m_per_s > v_star * (1.0 + m)
        );
        // At v* the warning names the bogie vertical mode, at k = 1.
        let now = advice.now.as_ref().expect("now");
        let r = now.resonance.as_ref().expect("warning at v*");
        assert_eq!((r.mode, r.harmonic), (number, 1));
        assert!(r.detuning.abs() < 1e-9);
        assert!(!now.in_band);
        // Within the margin on both sides it still fires; v* is listed.
        for x in [-0.9, -0.5, 0.5, 0.9] {
            assert!(
                advice.resonance(v_star * (1.0 + x * m)).is_some(),
                "no warning at {x}·margin"
            );
        }
        assert!(advice.resonance_speeds.iter().any(|s| s.mode == number
            && s.harmonic == 1
            && (s.speed_m_per_s - v_star).abs() < 1e-9));
        // The message carries it.
        let msg = convert::advice(Header::default(), &advice);
        assert!(msg.resonance_warning);
        assert_eq!(msg.excited_mode_number as usize, number);
        assert_eq!(msg.excited_mode.label, mode.label);
        assert_eq!(msg.current_speed, v_star);
    }
}

#[test]
fn band_is_the_warning_free_neighbourhood_of_the_lowest_rms() {
    let settings = AdviceSettings::default();
    let mut e = evaluator();
    let advice = advise(&mut e, 1.0, &settings).expect("advice");
    assert!(advice.now.is_none());
    let sweep = &advice.sweep;
    assert_eq!(
        sweep.first().map(|p| p.speed_m_per_s),
        Some(settings.from_m_per_s)
    );
    assert!((sweep.last().map_or(0.0, |p| p.speed_m_per_s) - settings.to_m_per_s).abs() < 1e-12);
    let free_min = sweep
        .iter()
        .filter(|p| !p.warning)
        .map(|p| p.weighted_vertical_rms)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(advice.best.weighted_vertical_rms, free_min);
    assert!(advice.contains(advice.best.speed_m_per_s));
    let inside: Vec<_> = sweep
        .iter()
        .filter(|p| advice.contains(p.speed_m_per_s))
        .collect();
    assert!(!inside.is_empty());
    for p in &inside {
        assert!(
            !p.warning,
            "warned speed {:.1} km/h in the band",
            p.speed_m_per_s * 3.6
        );
        assert!(p.weighted_vertical_rms <= free_min * (1.0 + settings.band_tolerance));
    }
    // Maximal: the neighbours just outside break a condition.
    for edge in [advice.band_min_m_per_s, advice.band_max_m_per_s] {
        let i = sweep
            .iter()
            .position(|p| p.speed_m_per_s == edge)
            .expect("edge on the grid");
        let outer = if edge == advice.band_min_m_per_s {
            i.checked_sub(1)
        } else {
            Some(i + 1).filter(|j| *j < sweep.len())
        };
        if let Some(j) = outer {
            let p = sweep[j];
            assert!(
                p.warning || p.weighted_vertical_rms > free_min * (1.0 + settings.band_tolerance)
            );
        }
    }
    // The sweep's rms is the evaluator's.
    let p = sweep[sweep.len() / 2];
    let r = e
        .evaluate(OperatingPoint {
            speed_m_per_s: p.speed_m_per_s,
            load_fraction: 1.0,
        })
        .expect("evaluate");
    assert_eq!(r.vertical.weighted.total, p.weighted_vertical_rms);
}

#[test]
fn warning_fires_exactly_when_a_light_mode_is_within_the_margin() {
    let settings = AdviceSettings::default();
    let mut e = evaluator();
    let r = e.config().vehicle.tyre.radius_m;
    let modes = e.modes(1.0).expect("modes").to_vec();
    for i in 0..=500 {
        let v = 5.0 + 0.04 * i as f64;
        let fw = v / (2.0 * PI * r);
        let expected = modes.iter().any(|m| {
            m.damping_ratio <= settings.max_damping_ratio
                && m.natural_frequency_hz <= settings.max_mode_hz
                && (1..=settings.harmonics).any(|k| {
                    (k as f64 * fw / m.natural_frequency_hz - 1.0).abs()
                        <= settings.resonance_margin
                })
        });
        let got = resonance_at(&modes, fw, &settings);
        assert_eq!(got.is_some(), expected, "v = {v}");
        if let Some(res) = got {
            assert!(res.detuning.abs() <= settings.resonance_margin);
            assert!(res.damping_ratio <= settings.max_damping_ratio);
        }
    }
    // Heavily damped modes never warn: the bogie roll modes near 9.8 Hz at ζ 0.2 (about what
    // the element-built dampers give them).
    let mut config = Config::mr73();
    config.damping.modal_ratios.bogie_roll = vec![0.2, 0.2];
    let modes = Evaluator::new(config)
        .expect("evaluator")
        .modes(1.0)
        .expect("modes")
        .to_vec();
    let roll = modes
        .iter()
        .find(|m| m.damping_ratio > 0.15 && m.natural_frequency_hz < 20.0)
        .expect("a heavily damped mode");
    let warn = resonance_at(&modes, roll.natural_frequency_hz, &settings);
    assert!(warn.is_none_or(|w| w.label != roll.label));
}

#[test]
fn settings_are_checked() {
    let mut e = evaluator();
    for bad in [
        AdviceSettings {
            from_m_per_s: 20.0,
            to_m_per_s: 10.0,
            ..AdviceSettings::default()
        },
        AdviceSettings {
            step_m_per_s: 0.0,
            ..AdviceSettings::default()
        },
        AdviceSettings {
            harmonics: 0,
            ..AdviceSettings::default()
        },
    ] {
        assert!(advise(&mut e, 1.0, &bad).is_err());
    }
    // A speed above the configured maximum is an evaluation error, not a panic.
    let too_fast = AdviceSettings {
        to_m_per_s: 40.0,
        ..AdviceSettings::default()
    };
    assert!(advise(&mut e, 1.0, &too_fast).is_err());
}
