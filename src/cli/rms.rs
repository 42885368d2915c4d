//! `metro_ride rms`: every ride metric at one operating point (overall, weighted and 4-8 Hz
//! band rms of the operator floor point and the car's roll and pitch; track, wheel and total
//! parts), as a table or as the library's `RideReport` in JSON.

use std::fmt::Write as _;

use super::args::{Common, ReportFormat, Speed};
use super::{evaluator, operating_point, print, CliError};
use crate::evaluate::RideReport;
use crate::units::KMH_PER_M_PER_S;

/// Runs `metro_ride rms`.
pub fn run(common: &Common, speed: &Speed, format: ReportFormat) -> Result<(), CliError> {
    let mut e = evaluator(common)?;
    let report = e.evaluate(operating_point(common, speed)?)?;
    print(&match format {
        ReportFormat::Json => serde_json::to_string_pretty(&report)? + "\n",
        ReportFormat::Table => report_table(&report),
    });
    Ok(())
}

/// The report as a table for people.
pub fn report_table(r: &RideReport) -> String {
    let op = r.operating_point;
    let mut out = format!(
        "Operating point: {:.1} km/h ({:.3} m/s), load {:.2}, wheel frequency {:.2} Hz\n",
        op.speed_m_per_s * KMH_PER_M_PER_S,
        op.speed_m_per_s,
        op.load_fraction,
        r.wheel_frequency_hz
    );
    let _ = writeln!(
        out,
        "{:<28} {:>10} {:>10} {:>10} {:>12}",
        "rms (0.5-20 Hz; band 4-8 Hz)", "track", "wheel", "total", "worst case"
    );
    for (axis, unit, m) in [
        ("vertical", "m/s²", &r.vertical),
        ("roll", "rad/s²", &r.roll),
        ("pitch", "rad/s²", &r.pitch),
    ] {
        for (kind, p) in [
            ("overall", &m.overall),
            ("weighted", &m.weighted),
            ("band", &m.band),
        ] {
            let _ = writeln!(
                out,
                "{:<28} {:>10.4} {:>10.4} {:>10.4} {:>12.4}",
                format!("{axis} {kind} ({unit})"),
                p.track,
                p.wheel,
                p.total,
                p.total_worst_case
            );
        }
    }
    let _ = writeln!(
        out,
        "point vibration total value: {:.4} m/s²",
        r.point_vibration_total_value_m_per_s2
    );
    let labels: Vec<&str> = r.comfort.overlapping.iter().map(|c| c.label()).collect();
    let _ = writeln!(
        out,
        "comfort (ISO 2631-1 Annex C): {} (ranges: {})",
        r.comfort.class.label(),
        labels.join(", ")
    );
    let _ = writeln!(
        out,
        "worst case over all wheel angles: {:.4} m/s², {}",
        r.point_vibration_total_value_worst_case_m_per_s2,
        r.worst_case_comfort.class.label()
    );
    if let Some(m) = &r.nearest_mode {
        let _ = writeln!(
            out,
            "nearest mode to f_w: {} at {:.2} Hz (ζ {:.3})",
            m.label, m.natural_frequency_hz, m.damping_ratio
        );
    }
    out
}
