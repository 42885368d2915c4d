//! Planted defects on synthetic records (the model's own, docs/synthetic.md): the tyre named,
//! its size, every tyre's radius, and what a healthy car and equal radii give.

use super::*;
use crate::evaluate::{Evaluator, OperatingPoint};
use crate::model::{BogieId, Side};
use crate::params::Config;
use crate::response::ImuSite;
use crate::synthetic::{generate, Defect, History, Record, Segment, SynthSpec};

const LOAD: f64 = 0.6;
/// The target of issue 32: relative rolling radius within 0.5 mm.
const RADIUS_TOLERANCE_M: f64 = 0.5e-3;
/// The target of issue 32: out-of-roundness within 25 %.
const OOR_TOLERANCE: f64 = 0.25;

/// Ten minutes between stations: cruising at three speeds with the steps between them.
fn history() -> History {
    let segment = |duration_s, speed_m_per_s| Segment {
        duration_s,
        operating_point: OperatingPoint {
            speed_m_per_s,
            load_fraction: LOAD,
        },
    };
    History::new(vec![
        segment(150.0, 12.0),
        segment(250.0, 18.0),
        segment(200.0, 15.0),
    ])
    .expect("history")
}

fn record(defect: Option<(usize, f64)>, seed: u64, spread: f64) -> Record {
    let mut config = Config::mr73();
    if let Some((wheel, oor_factor)) = defect {
        config = Defect { wheel, oor_factor }.apply(&config).expect("defect");
    }
    let mut evaluator = Evaluator::new(config).expect("evaluator");
    let spec = SynthSpec {
        seed,
        radius_spread: spread,
        bogie_imus: true,
        ..SynthSpec::default()
    };
    generate(&mut evaluator, &history(), &spec).expect("record")
}

/// The record tracked on `sites` and estimated against the configuration without the defect
/// (what the car is expected to be).
fn estimate_sites(record: &Record, sites: &[ImuSite]) -> TyreReport {
    let mut evaluator = Evaluator::new(Config::mr73()).expect("evaluator");
    let settings = TyreSettings::for_model(&evaluator);
    // Every revolution above 3 m/s of the whole record.
    let revolutions = track_record(record, sites, settings.tracker(3600.0, 3.0));
    estimate(&revolutions, &|_| LOAD, &mut evaluator, &settings).expect("estimate")
}

/// Each tyre's relative radius error against the record's drawn radii (m).
fn radius_errors(report: &TyreReport, record: &Record) -> Vec<f64> {
    let r = 0.45;
    let seen: Vec<usize> = (0..8).filter(|&p| report.tyres[p].line.is_some()).collect();
    let reference = &report.radius_reference;
    let mean: f64 = reference
        .iter()
        .map(|&p| r * (1.0 + record.drift.radius_offset[p]))
        .sum::<f64>()
        / reference.len() as f64;
    seen.iter()
        .map(|&p| {
            let truth = r * (1.0 + record.drift.radius_offset[p]) - mean;
            report.tyres[p].relative_radius_m.unwrap_or(f64::NAN) - truth
        })
        .collect()
}

fn flagged(report: &TyreReport) -> Vec<usize> {
    (0..8).filter(|&p| report.tyres[p].flagged).collect()
}

#[test]
fn with_bogie_imus_a_planted_defect_is_named_sized_and_every_radius_found() {
    for (wheel, factor, seed) in [(6, 4.0, 11), (1, 2.5, 12)] {
        let record = record(Some((wheel, factor)), seed, 0.005);
        let report = estimate_sites(&record, &ImuSite::ALL);
        assert_eq!(report.worst_tyre, Some(wheel), "{report:#?}");
        assert_eq!(flagged(&report), vec![wheel], "{report:#?}");
        let ratio = report.tyres[wheel].ratio[1].expect("harmonic 2");
        assert!(
            (ratio / factor - 1.0).abs() < OOR_TOLERANCE,
            "{ratio} for {factor}"
        );
        let errors = radius_errors(&report, &record);
        assert_eq!(errors.len(), 8, "every tyre seen: {report:#?}");
        assert!(
            errors.iter().all(|e| e.abs() < RADIUS_TOLERANCE_M),
            "radius errors {errors:?}"
        );
    }
}

#[test]
fn with_the_floor_alone_the_named_tyre_is_on_the_right_bogie_and_side() {
    // The floor's roll tells left from right and its pitch front from rear; leading from
    // trailing axle of one bogie it barely can (docs/tyres.md), so only bogie and side count.
    let wheel = 4;
    let record = record(Some((wheel, 3.0)), 13, 0.005);
    let report = estimate_sites(&record, &[ImuSite::Floor]);
    let all = crate::model::Wheel::all();
    let (truth, named) = (all[wheel], all[report.worst_tyre.expect("a tyre named")]);
    assert_eq!(named.axle.bogie(), truth.axle.bogie(), "{report:#?}");
    assert_eq!(named.side, truth.side, "{report:#?}");
    assert_eq!(truth.axle.bogie(), BogieId::Rear);
    assert_eq!(truth.side, Side::Left);
    // The line it comes from stands well over the configured size (harmonic 1 carries the
    // unscaled unbalance, so the excess is a ranking, not the factor), a healthy one near 1.
    let mut excess: Vec<f64> = report.lines.iter().map(|l| l.excess).collect();
    excess.sort_by(|a, b| b.total_cmp(a));
    assert!(excess[0] > 2.0 && excess[1] < 1.5, "{excess:?}");
}

#[test]
fn a_healthy_car_flags_nothing_and_finds_its_tyres_as_configured() {
    for seed in [21, 22] {
        let record = record(None, seed, 0.005);
        let report = estimate_sites(&record, &ImuSite::ALL);
        assert!(flagged(&report).is_empty(), "{report:#?}");
        for t in &report.tyres {
            let ratio = t.ratio[1].expect("every tyre seen");
            assert!(
                (ratio - 1.0).abs() < OOR_TOLERANCE,
                "{} at {ratio}",
                t.position
            );
        }
    }
}

#[test]
fn equal_radii_are_one_line_that_says_its_tyres_cannot_be_split() {
    let record = record(Some((3, 4.0)), 31, 0.0);
    let report = estimate_sites(&record, &[ImuSite::Floor]);
    let line = report.lines.first().expect("a line");
    // Every tyre turns at the nominal order: the line is at e = 0 to its resolution.
    assert!(line.order_offset.abs() < report.resolution, "{report:#?}");
    assert!(
        line.tyres.len() >= 2 && line.tyres.contains(&3),
        "{report:#?}"
    );
    assert!(!line.separable, "{report:#?}");
}
