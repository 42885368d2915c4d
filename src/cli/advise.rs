//! `metro_ride advise`: the speed advice of [`crate::advice`] for a load (the band with the
//! lowest predicted weighted vertical rms and the speeds where a wheel harmonic excites a
//! lightly damped mode), optionally assessed at the current speed; a table in km/h or JSON in
//! SI.

use std::fmt::Write as _;

use super::args::{Common, ReportFormat};
use super::{evaluator, print, CliError};
use crate::advice::{advise, AdviceSettings};
use crate::units::KMH_PER_M_PER_S;

/// Runs `metro_ride advise`.
pub fn run(
    common: &Common,
    settings: &AdviceSettings,
    speed_kmh: Option<f64>,
    format: ReportFormat,
) -> Result<(), CliError> {
    let mut e = evaluator(common)?;
    let mut advice = advise(&mut e, common.load, settings)?;
    if let Some(kmh) = speed_kmh {
        advice.now = Some(advice.at_speed(&mut e, kmh / KMH_PER_M_PER_S)?);
    }
    if format == ReportFormat::Json {
        print(&(serde_json::to_string_pretty(&advice)? + "\n"));
        return Ok(());
    }
    let k = KMH_PER_M_PER_S;
    let s = &advice.settings;
    let mut out = format!(
        "Speed advice at load {:.2} (range {:.1}-{:.1} km/h, step {:.2} km/h)\n",
        advice.load_fraction,
        s.from_m_per_s * k,
        s.to_m_per_s * k,
        s.step_m_per_s * k
    );
    let _ = writeln!(
        out,
        "recommended band: {:.1}-{:.1} km/h{}",
        advice.band_min_m_per_s * k,
        advice.band_max_m_per_s * k,
        if advice.warning_free {
            ""
        } else {
            " (every speed in the range warns: lowest rms shown)"
        }
    );
    let _ = writeln!(
        out,
        "  predicted weighted vertical rms: {:.3} m/s² at {:.1} km/h, at most {:.3} m/s² in the band (within {:.0} % of the lowest)",
        advice.best.weighted_vertical_rms,
        advice.best.speed_m_per_s * k,
        advice.band_max_rms,
        100.0 * s.band_tolerance
    );
    if let Some(now) = &advice.now {
        let _ = writeln!(
            out,
            "now: {:.1} km/h, f_w {:.2} Hz: {:.3} m/s² ({} the band)",
            now.speed_m_per_s * k,
            now.wheel_frequency_hz,
            now.weighted_vertical_rms,
            if now.in_band { "inside" } else { "outside" }
        );
        match &now.resonance {
            Some(r) => {
                let _ = writeln!(
                    out,
                    "  RESONANCE WARNING: {}·f_w = {:.2} Hz is {:+.1} % from mode {} ({}) at {:.2} Hz, ζ {:.3}",
                    r.harmonic,
                    r.excitation_hz,
                    100.0 * r.detuning,
                    r.mode,
                    r.label,
                    r.natural_frequency_hz,
                    r.damping_ratio
                );
            }
            None => out.push_str("  no resonance warning\n"),
        }
    }
    let _ = writeln!(
        out,
        "speeds where k·f_w meets a lightly damped mode (ζ ≤ {}, f_n ≤ {} Hz; warning within ±{:.0} %):",
        s.max_damping_ratio,
        s.max_mode_hz,
        100.0 * s.resonance_margin
    );
    if advice.resonance_speeds.is_empty() {
        out.push_str("  none in the range\n");
    }
    for r in &advice.resonance_speeds {
        let _ = writeln!(
            out,
            "  {:6.1} km/h  k={}  mode {:>2} {} at {:.2} Hz (ζ {:.3})",
            r.speed_m_per_s * k,
            r.harmonic,
            r.mode,
            r.label,
            r.natural_frequency_hz,
            r.damping_ratio
        );
    }
    print(&out);
    Ok(())
}
