//! The validation report: the committed docs/validation.md is exactly what `metro_ride validate`
//! writes for the built-in configuration, the variants change what they claim to change, and the
//! shipped modal damping ratios are the data file's Table 4.3 values.

use metro_ride::params::Config;
use metro_ride::study::{Axis, Measure};
use metro_ride::thesis::{family_key, ThesisResults};
use metro_ride::validate::{self, OperatingResult, Validation, REPORT_FILE};
use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Instant;

fn validation() -> &'static Validation {
    static RUN: OnceLock<Validation> = OnceLock::new();
    RUN.get_or_init(|| validate::run(&Config::mr73()).unwrap_or_else(|e| panic!("validate: {e}")))
}

fn first_difference(a: &str, b: &str) -> String {
    for (i, (x, y)) in a.lines().zip(b.lines()).enumerate() {
        if x != y {
            return format!("line {}:\n  committed: {x}\n  written:   {y}", i + 1);
        }
    }
    format!(
        "one is a prefix of the other ({} and {} lines)",
        a.lines().count(),
        b.lines().count()
    )
}

#[test]
fn committed_report_is_what_the_command_writes() {
    let dir = std::env::temp_dir().join(format!("metro_ride_validate_{}", std::process::id()));
    let start = Instant::now();
    let path = validate::write_report(&Config::mr73(), &dir).expect("report");
    println!("validate took {:.2} s", start.elapsed().as_secs_f64());
    let written = std::fs::read_to_string(&path).expect("written report");
    let _ = std::fs::remove_dir_all(&dir);
    let committed_path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("docs")
        .join(REPORT_FILE);
    let committed = std::fs::read_to_string(&committed_path).expect("docs/validation.md");
    assert!(
        committed == written,
        "docs/validation.md is stale: regenerate it with `metro_ride validate`. First difference at {}",
        first_difference(&committed, &written)
    );
}

fn at(run: &[OperatingResult], kmh: f64) -> &OperatingResult {
    run.iter()
        .find(|o| o.level == kmh && o.group == metro_ride::thesis::OperatingGroup::Speed)
        .expect("speed level evaluated")
}

#[test]
fn variants_change_what_they_claim() {
    let v = validation();
    let run = |key: &str| {
        v.runs
            .iter()
            .find(|r| r.variant.key == key)
            .unwrap_or_else(|| panic!("variant {key}"))
    };
    let (default, eq511, x7) = (run("default"), run("eq. 5.11"), run("x = 7.0 m"));
    let d = at(&default.operating, 60.0).metrics;
    // The thesis's weighting changes the weighted vertical rms only; unweighted and rotational
    // values are the same bits.
    let w = at(&eq511.operating, 60.0).metrics;
    assert_ne!(w.vertical.weighted.total, d.vertical.weighted.total);
    assert_eq!(w.vertical.overall.total, d.vertical.overall.total);
    assert_eq!(w.roll.weighted.total, d.roll.weighted.total);
    // |Hs| < 1 below f6 (it is 0.5 below 2 Hz), so squaring it lowers the weight of the car-body
    // modes, which carry the track part.
    assert!(w.vertical.weighted.track < d.vertical.weighted.track);
    // Moving the floor point changes the vertical rms, not the car's roll and pitch.
    let x = at(&x7.operating, 60.0).metrics;
    assert_ne!(x.vertical.overall.total, d.vertical.overall.total);
    assert_eq!(x.pitch.overall.total, d.pitch.overall.total);
    // Aligned angles change the wheel part only (the track part is the same bits) and never
    // exceed the bound over all angles; element damping changes the modes' damping ratios.
    let (aligned, elements) = (run("aligned"), run("elements"));
    let a = at(&aligned.operating, 60.0).metrics;
    assert_ne!(a.vertical.weighted.wheel, d.vertical.weighted.wheel);
    assert_eq!(a.vertical.weighted.track, d.vertical.weighted.track);
    assert!(a.vertical.weighted.wheel <= d.vertical.weighted.wheel_worst_case * (1.0 + 1e-12));
    let zeta =
        |r: &validate::VariantRun| r.modes.iter().map(|m| m.damping_ratio).collect::<Vec<_>>();
    assert_ne!(zeta(elements), zeta(default));
    assert_eq!(zeta(aligned), zeta(default));
    // Every variant evaluated every design case and the modes.
    for r in &v.runs {
        assert_eq!(r.cases.len(), 42, "{}", r.variant.key);
        assert_eq!(r.modes.len(), 23, "{}", r.variant.key);
        let nominal = r.nominal.metrics.get(Axis::Vertical, Measure::Weighted);
        assert!(nominal.is_finite() && nominal > 0.0);
    }
    // Both readings of Table 4.1: the empty body is 4,960 kg by default, 16,960 kg in the other.
    let empty: Vec<f64> = v
        .load_readings
        .iter()
        .map(|l| l.rows[0].car_body_mass_kg)
        .collect();
    assert_eq!(empty, vec![4960.0, 16960.0]);
}

/// config/mr73.yaml's `damping.modal_ratios` restate Table 4.3's ζ per family; they must stay
/// the data file's values (each family in frequency order).
#[test]
fn shipped_modal_ratios_are_table_4_3() {
    let config = Config::mr73();
    let mut rows = ThesisResults::embedded().table_4_3.rows.clone();
    rows.sort_by(|a, b| a.natural_hz.total_cmp(&b.natural_hz));
    for (key, ratios) in config.damping.modal_ratios.families() {
        let table: Vec<f64> = rows
            .iter()
            .filter(|r| r.family == key)
            .map(|r| r.damping_ratio)
            .collect();
        assert_eq!(ratios, table.as_slice(), "{key}");
    }
    // Every family of the table has its key.
    for r in &rows {
        let known = metro_ride::thesis::family(&r.family).map(family_key);
        assert_eq!(known.as_deref(), Some(r.family.as_str()));
    }
}
