use super::*;
use crate::params::Config;

fn analysis() -> Analysis {
    Config::mr73().analysis
}

/// Peaks of Table 4.3's car modes with the thesis's damping: the car-and-bogie lateral pair
/// (ζ = 0.01 at 1.55 Hz), car roll, and car vertical (ζ = 0.05), which at h = 0.02 Hz needs no
/// refinement.
const PEAKS: [Resonance; 4] = [
    Resonance {
        frequency_hz: 1.5516,
        half_width_hz: 0.0155,
    },
    Resonance {
        frequency_hz: 1.5517,
        half_width_hz: 0.0155,
    },
    Resonance {
        frequency_hz: 1.04,
        half_width_hz: 0.063,
    },
    Resonance {
        frequency_hz: 2.32,
        half_width_hz: 0.117,
    },
];

fn integrate(weights: &[f64], nodes: &[f64], g: impl Fn(f64) -> f64) -> f64 {
    weights.iter().zip(nodes).map(|(w, &f)| w * g(f)).sum()
}

fn band(lo_hz: f64, hi_hz: f64) -> Band {
    Band { lo_hz, hi_hz }
}

/// Gregory's rule is exact for cubics, so on a grid without refined modes (all intervals
/// uniform) a cubic PSD integrates to round-off over every band.
#[test]
fn a_cubic_integrates_exactly_on_uniform_intervals() {
    let grid = FrequencyGrid::from_resonances(&analysis(), &[]);
    let g = |f: f64| 2.0 - f + 0.3 * f * f + 0.01 * f * f * f;
    let antiderivative = |f: f64| 2.0 * f - f * f / 2.0 + 0.1 * f.powi(3) + 0.0025 * f.powi(4);
    for (lo, hi) in [(0.5, 20.0), (4.0, 8.0)] {
        let w = grid.band_weights(band(lo, hi), None).expect("weights");
        let exact = antiderivative(hi) - antiderivative(lo);
        let got = integrate(&w, &grid.nodes_hz, g);
        assert!(
            (got - exact).abs() <= 1e-12 * exact,
            "{lo}-{hi} Hz: {got} vs {exact}"
        );
    }
}

/// A resonance as narrow as the lateral modes' (γ < h) plus a smooth spectrum: the mapped
/// windows integrate each Lorentzian γ/((f − f_m)² + γ²) to its closed form
/// atan((b − f_m)/γ) − atan((a − f_m)/γ). It comes out at about 5e-9; the tolerance, 1e-7, is
/// 1000 times below the 1e-4 that halving the step may change an rms by.
#[test]
fn narrow_resonances_integrate_to_their_closed_form() {
    let grid = FrequencyGrid::from_resonances(&analysis(), &PEAKS);
    let lorentz = |f: f64| {
        PEAKS
            .iter()
            .map(|p| p.half_width_hz / ((f - p.frequency_hz).powi(2) + p.half_width_hz.powi(2)))
            .sum::<f64>()
    };
    let smooth = |f: f64| f * f * (-f / 5.0).exp();
    let exact = |a: f64, b: f64| {
        let peaks: f64 = PEAKS
            .iter()
            .map(|p| {
                ((b - p.frequency_hz) / p.half_width_hz).atan()
                    - ((a - p.frequency_hz) / p.half_width_hz).atan()
            })
            .sum();
        let primitive = |f: f64| -5.0 * (-f / 5.0).exp() * (f * f + 10.0 * f + 50.0);
        peaks + primitive(b) - primitive(a)
    };
    for (lo, hi) in [(0.5, 20.0), (4.0, 8.0)] {
        let w = grid.band_weights(band(lo, hi), None).expect("weights");
        let got = integrate(&w, &grid.nodes_hz, |f| lorentz(f) + smooth(f));
        let want = exact(lo, hi);
        assert!(
            (got - want).abs() <= 1e-7 * want,
            "{lo}-{hi} Hz: {got} vs {want}"
        );
    }
}

/// The speed-only path rotates the delay phasors along uniform runs, so away from the refined
/// modes' windows the steps must be equal (to 1e-12) and at most h; mapped intervals lie within
/// a window of a refined mode, and every band edge is a node.
#[test]
fn the_grid_is_uniform_away_from_the_refined_modes() {
    let a = analysis();
    let grid = FrequencyGrid::from_resonances(&a, &PEAKS);
    let h = a.max_step_hz;
    let reach = WINDOW_STEPS * h;
    for edge in [0.5, 4.0, 8.0, 20.0] {
        assert!(grid.nodes_hz.contains(&edge), "{edge} Hz is not a node");
    }
    let refined: Vec<f64> = PEAKS
        .iter()
        .filter(|p| p.half_width_hz < REFINED_BELOW * h)
        .map(|p| p.frequency_hz)
        .collect();
    assert_eq!(
        refined.len(),
        3,
        "the car-vertical peak needs no refinement"
    );
    let mut uniform_nodes = 0;
    for i in &grid.intervals {
        let nodes = &grid.nodes_hz[i.first..=i.last];
        let steps: Vec<f64> = nodes.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(steps.iter().all(|&s| s > 0.0));
        let uniform = steps.iter().all(|&s| (s - steps[0]).abs() <= 1e-12);
        let near_refined = refined
            .iter()
            .any(|&f| nodes[0] <= f + reach + 1e-12 && f - reach - 1e-12 <= nodes[nodes.len() - 1]);
        if uniform {
            assert!(steps[0] <= h + 1e-15);
            uniform_nodes += nodes.len();
        } else {
            assert!(
                near_refined,
                "mapped interval {}-{} Hz",
                nodes[0],
                nodes[nodes.len() - 1]
            );
        }
    }
    assert!(
        uniform_nodes > grid.nodes_hz.len() * 4 / 5,
        "{uniform_nodes} of {}",
        grid.nodes_hz.len()
    );
}

#[test]
fn a_band_between_nodes_that_are_not_edges_is_refused() {
    let grid = FrequencyGrid::from_resonances(&analysis(), &PEAKS);
    assert!(matches!(
        grid.band_weights(band(1.0, 3.0), None),
        Err(ComfortError::BandNotCovered { .. })
    ));
}

/// A window end a hair from a band edge, and a window that only grazes the range, leave no
/// sliver interval: the nodes stay strictly increasing with steps of a sensible size.
#[test]
fn window_ends_near_band_edges_leave_no_slivers() {
    let a = analysis();
    let reach = WINDOW_STEPS * a.max_step_hz;
    let narrow = |frequency_hz: f64| Resonance {
        frequency_hz,
        half_width_hz: 0.01,
    };
    let peaks = [
        narrow(4.0 - reach - 1e-13),
        narrow(8.0 + reach + 1e-13),
        narrow(a.band_low_hz - reach + 1e-12),
        narrow(a.band_high_hz + reach - 1e-12),
    ];
    let grid = FrequencyGrid::from_resonances(&a, &peaks);
    let smallest = grid
        .nodes_hz
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    // The finest legitimate step is res·γ at a peak (0.0025 Hz here).
    assert!(smallest > 1e-4, "smallest step {smallest} Hz");
    for edge in [0.5, 4.0, 8.0, 20.0] {
        assert!(grid.nodes_hz.contains(&edge), "{edge} Hz is not a node");
    }
}
