//! The peaks of a spectrum, by a stated rule ([`PeakRule`]):
//!
//! 1. a peak is a local maximum of the values on the grid, inside it (a value above its left
//!    neighbour and not below its right one; the ends are not peaks: the curve may still rise
//!    beyond them);
//! 2. its prominence is 10·log10(value / col) dB, the col being the higher of the two lowest
//!    values between the peak and the nearest higher value on each side (or the grid's end): how
//!    far one has to descend from the peak before climbing to something higher. A peak is kept
//!    when its prominence is at least [`PeakRule::min_prominence_db`];
//! 3. of the kept peaks closer than [`PeakRule::resolution_hz`] only the highest stays.
//!
//! Discrete lines (the wheel lines, [`Line`]) are added by [`with_lines`]: a line is a peak of
//! the total when its mean square spread over one resolution (A²/2 / resolution) stands the
//! minimum prominence above the continuous PSD at its frequency, which is what a spectrum
//! analysed at that resolution would show.

use crate::comfort::Line;

/// A peak of a spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    pub freq_hz: f64,
    /// The spectrum's value there (its unit).
    pub value: f64,
    /// dB above its col (infinite when the col is zero).
    pub prominence_db: f64,
}

/// The rule a peak must pass (the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakRule {
    pub min_prominence_db: f64,
    pub resolution_hz: f64,
}

impl PeakRule {
    /// How the thesis's chapter-4 peaks are read here. 3 dB: the half-power criterion of the
    /// validation's mode rows (their ±ζ·f), a bump that does not fall to half its power before
    /// something higher is a shoulder of that, not a peak with a frequency of its own. 0.1 Hz:
    /// the finest step the text prints its peak frequencies in ("2.3", "26.6 Hz"), so two
    /// maxima closer than that are one peak to its reader.
    pub const THESIS_TEXT: PeakRule = PeakRule {
        min_prominence_db: 3.0,
        resolution_hz: 0.1,
    };
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PeakError {
    #[error("peaks: {freqs} frequencies but {values} values")]
    Lengths { freqs: usize, values: usize },
    #[error("peaks: the frequencies must be finite and increasing (at index {index})")]
    Grid { index: usize },
    #[error("peaks: the values must be finite and not negative (at index {index})")]
    Value { index: usize },
    #[error("peaks: the prominence must be finite and not negative, the resolution positive")]
    Rule,
}

fn check(freq_hz: &[f64], values: &[f64], rule: &PeakRule) -> Result<(), PeakError> {
    if freq_hz.len() != values.len() {
        return Err(PeakError::Lengths {
            freqs: freq_hz.len(),
            values: values.len(),
        });
    }
    if !(rule.min_prominence_db >= 0.0
        && rule.min_prominence_db.is_finite()
        && rule.resolution_hz > 0.0
        && rule.resolution_hz.is_finite())
    {
        return Err(PeakError::Rule);
    }
    for (i, f) in freq_hz.iter().enumerate() {
        let increasing = i == 0 || *f > freq_hz[i - 1];
        if !(f.is_finite() && increasing) {
            return Err(PeakError::Grid { index: i });
        }
    }
    if let Some(index) = values.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
        return Err(PeakError::Value { index });
    }
    Ok(())
}

/// The peaks of `values` on `freq_hz` by `rule`, in frequency order.
pub fn find(freq_hz: &[f64], values: &[f64], rule: &PeakRule) -> Result<Vec<Peak>, PeakError> {
    check(freq_hz, values, rule)?;
    let n = values.len();
    let mut kept = Vec::new();
    for i in 1..n.saturating_sub(1) {
        let v = values[i];
        if !(v > values[i - 1] && v >= values[i + 1] && v > 0.0) {
            continue;
        }
        // Lowest value on each side before something higher (or the end).
        let side_min = |range: &mut dyn Iterator<Item = usize>| {
            let mut low = v;
            for k in range {
                if values[k] > v {
                    break;
                }
                low = low.min(values[k]);
            }
            low
        };
        let left = side_min(&mut (0..i).rev());
        let right = side_min(&mut (i + 1..n));
        let col = left.max(right);
        let prominence_db = if col > 0.0 {
            10.0 * (v / col).log10()
        } else {
            f64::INFINITY
        };
        if prominence_db >= rule.min_prominence_db {
            kept.push(Peak {
                freq_hz: freq_hz[i],
                value: v,
                prominence_db,
            });
        }
    }
    Ok(merge(kept, rule.resolution_hz))
}

/// The highest of each group of peaks closer than `resolution_hz`, in frequency order.
fn merge(mut peaks: Vec<Peak>, resolution_hz: f64) -> Vec<Peak> {
    peaks.sort_by(|a, b| b.value.total_cmp(&a.value));
    let mut out: Vec<Peak> = Vec::with_capacity(peaks.len());
    for p in peaks {
        if out
            .iter()
            .all(|q| (q.freq_hz - p.freq_hz).abs() >= resolution_hz)
        {
            out.push(p);
        }
    }
    out.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    out
}

/// The peaks of a PSD with discrete lines on top: `find`'s peaks of `psd`, and each line whose
/// mean square per resolution, A²/(2·resolution), is at least the minimum prominence above the
/// PSD at its frequency (linearly interpolated; lines outside the grid are left out), then merged
/// as `find` merges. A line's value is that equivalent PSD.
pub fn with_lines(
    freq_hz: &[f64],
    psd: &[f64],
    lines: &[Line],
    rule: &PeakRule,
) -> Result<Vec<Peak>, PeakError> {
    let mut peaks = find(freq_hz, psd, rule)?;
    for line in lines {
        let Some(under) = interpolate(freq_hz, psd, line.freq_hz) else {
            continue;
        };
        let value = 0.5 * line.amplitude * line.amplitude / rule.resolution_hz;
        let prominence_db = if under > 0.0 {
            10.0 * (value / under).log10()
        } else {
            f64::INFINITY
        };
        if value > 0.0 && prominence_db >= rule.min_prominence_db {
            peaks.push(Peak {
                freq_hz: line.freq_hz,
                value,
                prominence_db,
            });
        }
    }
    Ok(merge(peaks, rule.resolution_hz))
}

/// The peaks of discrete lines alone (no continuous part): every line of non-zero amplitude
/// inside [`from_hz`, `to_hz`], its value A²/(2·resolution), merged by the rule's resolution.
pub fn of_lines(lines: &[Line], from_hz: f64, to_hz: f64, rule: &PeakRule) -> Vec<Peak> {
    let peaks = lines
        .iter()
        .filter(|l| l.amplitude > 0.0 && (from_hz..=to_hz).contains(&l.freq_hz))
        .map(|l| Peak {
            freq_hz: l.freq_hz,
            value: 0.5 * l.amplitude * l.amplitude / rule.resolution_hz,
            prominence_db: f64::INFINITY,
        })
        .collect();
    merge(peaks, rule.resolution_hz)
}

/// The peak nearest in frequency to `hz`.
pub fn nearest(peaks: &[Peak], hz: f64) -> Option<&Peak> {
    peaks
        .iter()
        .min_by(|a, b| (a.freq_hz - hz).abs().total_cmp(&(b.freq_hz - hz).abs()))
}

fn interpolate(x: &[f64], y: &[f64], at: f64) -> Option<f64> {
    let k = x.partition_point(|&v| v < at);
    if k == 0 {
        return (x.first() == Some(&at)).then(|| y[0]);
    }
    if k >= x.len() {
        return None;
    }
    let t = (at - x[k - 1]) / (x[k] - x[k - 1]);
    Some(y[k - 1] + t * (y[k] - y[k - 1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(from: f64, to: f64, step: f64) -> Vec<f64> {
        let n = ((to - from) / step).round() as usize;
        (0..=n).map(|i| from + i as f64 * step).collect()
    }

    /// |1/(1 − r² + 2iζr)|² of a resonance at f0: its maximum is at f0·√(1 − 2ζ²).
    fn resonance(f: f64, f0: f64, zeta: f64) -> f64 {
        let r = f / f0;
        1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2))
    }

    const RULE: PeakRule = PeakRule::THESIS_TEXT;

    #[test]
    fn two_resonances_are_found_where_their_maxima_are() {
        let f = grid(0.1, 30.0, 0.01);
        let s: Vec<f64> = f
            .iter()
            .map(|&x| resonance(x, 2.3, 0.1) + 0.1 * resonance(x, 9.7, 0.05))
            .collect();
        let p = find(&f, &s, &RULE).expect("valid");
        assert_eq!(p.len(), 2, "{p:?}");
        // The analytic maxima (the other resonance's tail moves them by under a step).
        assert!((p[0].freq_hz - 2.3 * (1.0 - 2.0 * 0.01f64).sqrt()).abs() <= 0.01);
        assert!((p[1].freq_hz - 9.7 * (1.0 - 2.0 * 0.0025f64).sqrt()).abs() <= 0.01);
        assert!(p.iter().all(|x| x.prominence_db > 10.0));
    }

    #[test]
    fn a_shoulder_below_the_prominence_is_not_a_peak() {
        // A weak, broad resonance on the flank of a strong one makes a maximum of less than
        // 3 dB over the dip that separates them: one peak by the rule, two without it.
        let f = grid(0.5, 10.0, 0.01);
        let s: Vec<f64> = f
            .iter()
            .map(|&x| resonance(x, 2.0, 0.05) + 0.02 * resonance(x, 3.0, 0.05))
            .collect();
        let loose = PeakRule {
            min_prominence_db: 0.0,
            ..RULE
        };
        let all = find(&f, &s, &loose).expect("valid");
        assert_eq!(all.len(), 2, "{all:?}");
        assert!(all[1].prominence_db > 0.0 && all[1].prominence_db < 3.0);
        let kept = find(&f, &s, &RULE).expect("valid");
        assert_eq!(kept.len(), 1);
        assert!((kept[0].freq_hz - 2.0).abs() < 0.02);
    }

    #[test]
    fn maxima_closer_than_the_resolution_merge_into_the_highest() {
        // Two narrow spikes 0.05 Hz apart on a floor: both 20 dB prominent, one peak at the
        // higher one's frequency; 0.5 Hz apart they stay two.
        let f = grid(0.0, 5.0, 0.01);
        let spikes = |a: f64, b: f64| -> Vec<f64> {
            f.iter()
                .map(|&x| {
                    1.0 + if (x - a).abs() < 1e-9 {
                        100.0
                    } else if (x - b).abs() < 1e-9 {
                        200.0
                    } else {
                        0.0
                    }
                })
                .collect()
        };
        let near = find(&f, &spikes(2.0, 2.05), &RULE).expect("valid");
        assert_eq!(near.len(), 1);
        assert!((near[0].freq_hz - 2.05).abs() < 1e-9);
        let apart = find(&f, &spikes(2.0, 2.5), &RULE).expect("valid");
        assert_eq!(apart.len(), 2);
    }

    #[test]
    fn a_rising_end_is_not_a_peak() {
        let f = grid(1.0, 2.0, 0.1);
        let s: Vec<f64> = f.iter().map(|x| x * x).collect();
        assert!(find(&f, &s, &RULE).expect("valid").is_empty());
    }

    #[test]
    fn a_line_counts_when_it_stands_above_the_psd() {
        let f = grid(1.0, 10.0, 0.01);
        let flat = vec![1e-4; f.len()];
        // A²/2 per 0.1 Hz: 1e-3 is 10 dB above the floor, 1.5e-4 only 1.8 dB.
        let strong = Line {
            freq_hz: 5.89,
            amplitude: (2.0 * 1e-3 * 0.1f64).sqrt(),
        };
        let weak = Line {
            freq_hz: 7.0,
            amplitude: (2.0 * 1.5e-4 * 0.1f64).sqrt(),
        };
        let outside = Line {
            freq_hz: 20.0,
            amplitude: 1.0,
        };
        let p = with_lines(&f, &flat, &[strong, weak, outside], &RULE).expect("valid");
        assert_eq!(p.len(), 1, "{p:?}");
        assert!((p[0].freq_hz - 5.89).abs() < 1e-12);
        assert!((p[0].prominence_db - 10.0).abs() < 1e-9);
        assert_eq!(
            of_lines(&[strong, weak, outside], 1.0, 10.0, &RULE).len(),
            2
        );
    }

    #[test]
    fn bad_input_is_an_error() {
        let f = [1.0, 2.0, 2.0];
        assert_eq!(
            find(&f, &[0.0; 3], &RULE),
            Err(PeakError::Grid { index: 2 })
        );
        assert!(matches!(
            find(&[1.0, 2.0], &[0.0; 3], &RULE),
            Err(PeakError::Lengths { .. })
        ));
        assert_eq!(
            find(&[1.0, 2.0, 3.0], &[0.0, f64::NAN, 0.0], &RULE),
            Err(PeakError::Value { index: 1 })
        );
        let bad = PeakRule {
            resolution_hz: 0.0,
            ..RULE
        };
        assert_eq!(find(&[1.0], &[0.0], &bad), Err(PeakError::Rule));
    }
}
