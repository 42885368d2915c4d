//! The parametric study (thesis ch. 5): each case changes exactly one configuration field, the
//! 100 % cases equal the nominal evaluation, the optimised designs are stable and no worse than
//! nominal (discrete) and than the discrete optimum (continuous), the sec. 6.3 findings say what
//! the thesis and our numbers say, and the whole study fits its 30 s budget. The full study runs once, shared by
//! the tests of this file.

use indicatif::ProgressBar;
use metro_ride::evaluate::{ModeSummary, OperatingPoint};
use metro_ride::modal::ModalModel;
use metro_ride::model::Model;
use metro_ride::params::{Config, DampingModel};
use metro_ride::study::{
    self, apply_factors, evaluate_config, moved_modes, Axis, Group, Measure, Parameter, Study,
    StudySettings, N_PARAMETER,
};
use metro_ride::study_report::{self, findings};
use metro_ride::thesis::ThesisResults;
use metro_ride::verdict::Verdict;
use serde_json::Value;
use std::collections::BTreeMap;
use std::sync::OnceLock;

fn study() -> &'static Study {
    static STUDY: OnceLock<Study> = OnceLock::new();
    STUDY.get_or_init(|| {
        study::run(
            &Config::mr73(),
            &StudySettings::default(),
            &ProgressBar::hidden(),
        )
        .unwrap_or_else(|e| panic!("study: {e}"))
    })
}

/// Every leaf of a JSON value, by dotted path (array items as `[i]`).
fn leaves(v: &Value, path: &str, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                leaves(x, &p, out);
            }
        }
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                leaves(x, &format!("{path}[{i}]"), out);
            }
        }
        other => {
            out.insert(path.to_string(), other.clone());
        }
    }
}

/// The leaf paths where two configurations differ.
fn diff(a: &Config, b: &Config) -> Vec<String> {
    let (mut la, mut lb) = (BTreeMap::new(), BTreeMap::new());
    leaves(&serde_json::to_value(a).expect("json"), "", &mut la);
    leaves(&serde_json::to_value(b).expect("json"), "", &mut lb);
    assert_eq!(
        la.keys().collect::<Vec<_>>(),
        lb.keys().collect::<Vec<_>>(),
        "same shape"
    );
    la.iter()
        .filter(|(k, v)| lb.get(*k) != Some(*v))
        .map(|(k, _)| k.clone())
        .collect()
}

#[test]
fn each_case_changes_exactly_its_one_field() {
    let nominal = Config::mr73();
    let settings = StudySettings::default();
    let cases = settings.cases();
    // 3 speeds + 3 loads + 14 parameters × 3 levels.
    assert_eq!(cases.len(), 3 + 3 + 3 * N_PARAMETER);
    for case in &cases {
        let changed = diff(&nominal, &case.config(&nominal));
        match case.group {
            Group::Design(p) if case.factor != 1.0 => {
                assert_eq!(changed, [p.config_path()], "{}", case.id);
                let want = p.value(&nominal) * case.factor;
                assert_eq!(p.value(&case.config(&nominal)), want, "{}", case.id);
            }
            _ => assert!(changed.is_empty(), "{}: {changed:?}", case.id),
        }
    }
    // The 14 parameters scale 14 distinct fields, and car mass is the body mass alone.
    let mut paths: Vec<&str> = Parameter::ALL.iter().map(|p| p.config_path()).collect();
    paths.sort_unstable();
    paths.dedup();
    assert_eq!(paths.len(), N_PARAMETER);
    assert_eq!(Parameter::CarMass.config_path(), "vehicle.car_body.mass_kg");
    // Operating points: speeds at 100 % load, loads at 60 km/h, design cases at both.
    for case in &cases {
        let op = case.operating_point;
        match case.group {
            Group::Speed => assert_eq!(op.load_fraction, 1.0),
            Group::Load => assert!((op.speed_m_per_s * 3.6 - 60.0).abs() < 1e-9),
            Group::Design(_) => assert_eq!(op, settings.design_point()),
        }
    }
}

#[test]
fn factors_apply_each_to_its_own_field() {
    let nominal = Config::mr73();
    let mut factors = [1.0; N_PARAMETER];
    assert!(diff(&nominal, &apply_factors(&nominal, &factors)).is_empty());
    factors[Parameter::TyreStiffness.index()] = 0.8;
    factors[Parameter::BogieMass.index()] = 1.2;
    let mut changed = diff(&nominal, &apply_factors(&nominal, &factors));
    changed.sort();
    assert_eq!(
        changed,
        ["vehicle.bogie.mass_kg", "vehicle.tyre.stiffness_n_per_m"]
    );
}

#[test]
fn nominal_level_cases_equal_the_nominal_evaluation() {
    let s = study();
    let direct = evaluate_config(
        Config::mr73(),
        s.settings.design_point(),
        "nominal (direct)",
    )
    .expect("evaluates");
    assert_eq!(direct, s.nominal);
    let nominal_cases: Vec<_> = s.cases.iter().filter(|c| c.case.is_nominal).collect();
    // 14 design parameters at 100 %, plus 60 km/h and 100 % load.
    assert_eq!(nominal_cases.len(), N_PARAMETER + 2);
    for c in nominal_cases {
        assert_eq!(c.evaluation, s.nominal, "{}", c.case.id);
        assert!(c.moved_modes.is_empty(), "{}", c.case.id);
        assert_eq!(c.objective, s.nominal_objective);
    }
}

#[test]
fn every_design_parameter_changes_something() {
    let s = study();
    for p in Parameter::ALL {
        let moved = [0.8, 1.2].iter().any(|&f| {
            s.design_case(p, f)
                .is_some_and(|c| !c.moved_modes.is_empty() || c.objective != s.nominal_objective)
        });
        assert!(moved, "{} has no effect", p.name());
    }
    // Physically obvious mode shifts: a heavier car lowers the car vertical mode, stiffer
    // tyres raise the bogie modes.
    let heavy = s.design_case(Parameter::CarMass, 1.2).expect("case");
    assert!(heavy
        .moved_modes
        .iter()
        .any(|m| m.label == "car vertical" && m.change_percent < -1.0));
    let stiff = s.design_case(Parameter::TyreStiffness, 1.2).expect("case");
    assert!(stiff
        .moved_modes
        .iter()
        .any(|m| m.label.starts_with("bogie pitch") && m.change_percent > 1.0));
}

fn all_eigenvalues_in_left_half_plane(factors: &[f64; N_PARAMETER], load: f64) -> bool {
    let config = apply_factors(&Config::mr73(), factors);
    let model = Model::new(&config, load).expect("model");
    let modal = ModalModel::new(&model).expect("modal (refuses unstable designs)");
    modal.eigenvalues().len() == 46 && modal.eigenvalues().iter().all(|l| l.re < 0.0)
}

#[test]
fn optimal_sets_are_stable_and_better() {
    let s = study();
    let load = s.settings.design_load;
    for o in [&s.discrete, &s.continuous] {
        assert!(o.stable, "{}", o.method);
        assert!(o.evaluation.max_eigenvalue_real_part < 0.0);
        assert!(all_eigenvalues_in_left_half_plane(&o.factor_array(), load));
        // Every factor inside the ±20 % box.
        assert!(o
            .factors
            .iter()
            .all(|c| (0.8 - 1e-12..=1.2 + 1e-12).contains(&c.factor)));
    }
    // The discrete set takes every factor from the levels.
    assert!(s
        .discrete
        .factors
        .iter()
        .all(|c| [0.8, 1.0, 1.2].contains(&c.factor)));
    assert!(s.discrete.objective <= s.nominal_objective);
    assert!(s.continuous.objective <= s.discrete.objective);
    assert!(s.continuous.evaluations <= s.settings.optimiser.max_evaluations);
    // The reported objective is the objective of the reported design.
    let again = evaluate_config(
        apply_factors(&Config::mr73(), &s.continuous.factor_array()),
        s.settings.design_point(),
        "continuous again",
    )
    .expect("evaluates");
    assert_eq!(
        s.settings.objective.value(&again.metrics),
        s.continuous.objective
    );
    println!(
        "objective: nominal {:.4}, discrete {:.4} ({:+.1} %), continuous {:.4} ({:+.1} %) m/s²",
        s.nominal_objective,
        s.discrete.objective,
        -s.discrete.objective_reduction_percent,
        s.continuous.objective,
        -s.continuous.objective_reduction_percent
    );
}

#[test]
fn discrete_choice_is_the_best_level_of_each_parameter() {
    let s = study();
    for c in &s.discrete.factors {
        let chosen = s.design_case(c.parameter, c.factor).expect("case");
        for other in s.group(Group::Design(c.parameter)) {
            assert!(chosen.objective <= other.objective, "{}", other.case.id);
        }
    }
}

#[test]
fn whole_study_fits_its_time_budget() {
    let s = study();
    println!(
        "study: {} evaluations in {:.2} s on {} threads (cases {:.2} s, continuous {:.2} s)",
        s.timing.evaluations,
        s.timing.total_s,
        s.timing.threads,
        s.timing.cases_s,
        s.timing.continuous_s
    );
    assert!(s.timing.total_s < 30.0, "{:.1} s", s.timing.total_s);
}

/// The change (%) of `axis`/`measure` with `p` at `factor` of nominal.
fn change(s: &Study, p: Parameter, factor: f64, axis: Axis, measure: Measure) -> f64 {
    let c = s.design_case(p, factor).expect("case");
    study_report::change_percent(s, c, axis, measure)
}

/// The thesis's own precision, for margins: its two quotes of one bar of Fig. 5.17 differ by
/// 1.1 points, so a change of 2 % or more is one it could read, and a gap of 2 points is beyond
/// its reading.
const READABLE_PERCENT: f64 = 2.0;

/// The sec. 6.3 findings of the study summary, each against what the thesis says and what our
/// numbers say, with margins beyond the thesis's reading precision so that no verdict rests on
/// a rounding: the model's physics agrees with bullets 5 and 10 (tyre stiffness), contradicts
/// bullets 3, 6, 7, 11 and the recommended directions, and cannot test bullets 1 and 10 (tyre
/// damping).
#[test]
fn sec_6_3_findings_say_what_the_thesis_and_our_numbers_say() {
    use Axis::*;
    use Measure::*;
    let s = study();
    let found = findings(s);
    let thesis = ThesisResults::embedded();
    // Every sec. 6.3 bullet is there (two for bullet 10), and the optimal set's directions.
    assert_eq!(found.len(), 13);
    for f in &found {
        println!(
            "[{}] {}\n    thesis: {}\n    ours:   {}",
            f.verdict.word(),
            f.source,
            f.thesis,
            f.ours
        );
        assert!(
            !f.ours.is_empty() && !f.ours.contains("NaN"),
            "{}",
            f.source
        );
    }
    let verdict = |id: &str| {
        let source = thesis.conclusion(id).expect("conclusion").source();
        found
            .iter()
            .find(|f| f.source == source)
            .unwrap_or_else(|| panic!("finding {source}"))
            .verdict
    };
    assert_eq!(
        s.config.damping.model,
        DampingModel::Modal,
        "the default study"
    );

    // Bullet 5: the vertical rms falls with load (0.462 / 0.397 / 0.336 m/s²) and car mass.
    let mut loads = s.group(Group::Load);
    loads.sort_by(|a, b| {
        let load = |c: &&study::CaseResult| c.case.operating_point.load_fraction;
        load(a).total_cmp(&load(b))
    });
    let vertical: Vec<f64> = loads
        .iter()
        .map(|c| c.evaluation.metrics.vertical.overall.total)
        .collect();
    assert_eq!(vertical.len(), 3);
    for w in vertical.windows(2) {
        assert!(100.0 * (w[1] / w[0] - 1.0) < -5.0, "{vertical:?}");
    }
    assert!(change(s, Parameter::CarMass, 1.2, Vertical, Overall) < -READABLE_PERCENT);
    assert!(change(s, Parameter::CarMass, 1.2, Vertical, Weighted) < -READABLE_PERCENT);
    assert_eq!(verdict("load"), Verdict::Agrees);

    // Bullet 10: softer tyres lower the overall and weighted vertical and roll rms.
    for axis in [Vertical, Roll] {
        for measure in [Overall, Weighted] {
            let c = change(s, Parameter::TyreStiffness, 0.8, axis, measure);
            assert!(c < -READABLE_PERCENT, "{axis:?} {measure:?} {c}");
        }
    }
    assert_eq!(verdict("tyre_stiffness"), Verdict::Agrees);

    // Bullet 6: softer springs raise the vertical rms here (the bogie mode meets f_w).
    assert!(change(s, Parameter::SpringStiffness, 0.8, Vertical, Overall) > READABLE_PERCENT);
    assert_eq!(verdict("springs"), Verdict::Differs);
    // Bullet 7: a lighter car roll inertia raises the roll rms.
    assert!(change(s, Parameter::CarRollInertia, 0.8, Roll, Overall) > READABLE_PERCENT);
    assert_eq!(verdict("car_roll_inertia"), Verdict::Differs);

    // Bullet 3: our lowest weighted vertical rms is below the thesis's 0.38 m/s² ± 0.005.
    let lowest = s
        .cases
        .iter()
        .filter(|c| matches!(c.case.group, Group::Speed | Group::Load))
        .map(|c| c.evaluation.metrics.vertical.weighted.total)
        .fold(f64::INFINITY, f64::min);
    assert!(lowest < 0.38 - 0.005, "{lowest}");
    assert_eq!(verdict("magnitude"), Verdict::Differs);

    // Bullet 11: the optimal set's weighted vertical reduction is about four times the
    // thesis's 11 %; positive, as the selection makes it, which is no agreement.
    let thesis_weighted = thesis
        .reduction_percent(Vertical, Weighted)
        .expect("Fig. 5.17(b)");
    let ours = s
        .discrete
        .reductions
        .iter()
        .find(|r| r.axis == Vertical && r.measure == Weighted)
        .expect("reduction")
        .reduction_percent;
    assert!(ours - thesis_weighted > 10.0 * READABLE_PERCENT, "{ours}");
    assert_eq!(verdict("optimal_set"), Verdict::Differs);

    // Bullet 1: the car's roll and pitch do not move each other (below a thousandth of a
    // percent): not testable, never "agrees".
    for f in [0.8, 1.2] {
        for measure in [Overall, Weighted] {
            assert!(change(s, Parameter::CarRollInertia, f, Pitch, measure).abs() < 1e-3);
            assert!(change(s, Parameter::CarPitchInertia, f, Roll, measure).abs() < 1e-3);
        }
    }
    assert_eq!(verdict("coupling"), Verdict::NotTestable);
    // Bullet 10, tyre damping: under modal damping a damper's value changes no ζ.
    assert_eq!(verdict("tyre_damping"), Verdict::NotTestable);
    // Bullet 2 is no study result.
    assert_eq!(verdict("validation"), Verdict::NotAvailable);

    // The directions: the optimal set takes stiffer springs, against "softer springs".
    let spring = s
        .discrete
        .factors
        .iter()
        .find(|c| c.parameter == Parameter::SpringStiffness)
        .expect("factor");
    assert_eq!(spring.factor, 1.2);
    let directions = found.last().expect("the directions finding");
    assert!(directions.source.contains("against 5.4"));
    assert_eq!(directions.verdict, Verdict::Differs);
    assert!(directions.ours.contains("not testable under modal damping"));
}

#[test]
fn outputs_are_written() {
    let s = study();
    let dir = std::env::temp_dir().join(format!("metro_ride_study_{}", std::process::id()));
    let files = study_report::write_all(s, &dir).expect("writes");
    let names: Vec<String> = files
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    for want in [
        "cases.csv",
        "study.json",
        "summary.md",
        "fig_5_1_speed.svg",
        "fig_5_2_load.svg",
        "fig_5_3_car_mass.svg",
        "fig_5_16_tyre_damping.svg",
        "fig_5_17_optimal.svg",
        "overview.svg",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} missing");
    }
    // One SVG per figure 5.1-5.17 plus the overview.
    assert_eq!(names.iter().filter(|n| n.ends_with(".svg")).count(), 18);
    let csv = std::fs::read_to_string(dir.join("cases.csv")).expect("csv");
    let mut rows = csv::Reader::from_reader(csv.as_bytes());
    let header = rows.headers().expect("header").clone();
    assert!(header.iter().any(|h| h == "vertical_weighted_total"));
    assert!(header.iter().any(|h| h == "moved_modes"));
    assert_eq!(rows.records().count(), s.cases.len());
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("study.json")).expect("json"))
            .expect("parses");
    assert_eq!(json["cases"].as_array().map(Vec::len), Some(s.cases.len()));
    assert!(json["continuous"]["stable"].as_bool() == Some(true));
    let md = std::fs::read_to_string(dir.join("summary.md")).expect("md");
    for section in [
        "## Which parameters help which axis",
        "## Optimal parameter sets",
        "## The thesis's conclusions (sec. 6.3) against ours",
    ] {
        assert!(md.contains(section), "{section}");
    }
    let svg = std::fs::read_to_string(dir.join("fig_5_6_spring_stiffness.svg")).expect("svg");
    assert!(svg.contains("rms acceleration (m/s²)") && svg.contains("120 %"));
    let _ = std::fs::remove_dir_all(&dir);
}

fn mode(f: f64) -> ModeSummary {
    ModeSummary {
        label: format!("m{f}"),
        natural_frequency_hz: f,
        damped_frequency_hz: f,
        damping_ratio: 0.05,
    }
}

#[test]
fn moved_modes_compare_by_index_with_a_threshold() {
    let nominal = [mode(1.0), mode(2.0), mode(3.0)];
    let case = [mode(1.005), mode(2.1), mode(2.9)];
    let moved = moved_modes(&nominal, &case, 0.01);
    assert_eq!(moved.iter().map(|m| m.mode).collect::<Vec<_>>(), [2, 3]);
    assert!((moved[0].change_percent - 5.0).abs() < 1e-9);
    assert!(moved_modes(&nominal, &nominal, 0.01).is_empty());
}

#[test]
fn settings_are_validated() {
    let nominal = Config::mr73();
    let bad = StudySettings {
        factors: vec![0.8, 1.2],
        ..StudySettings::default()
    };
    assert!(study::run_cases(&nominal, &bad, &ProgressBar::hidden()).is_err());
    let bad = StudySettings {
        design_speed_kmh: 0.0,
        ..StudySettings::default()
    };
    assert!(bad.validate().is_err());
}

#[test]
fn an_invalid_case_is_an_error_not_a_panic() {
    let mut config = Config::mr73();
    config.vehicle.tyre.stiffness_n_per_m = -1.0;
    let op = OperatingPoint {
        speed_m_per_s: 16.7,
        load_fraction: 1.0,
    };
    let e = evaluate_config(config, op, "negative tyre").expect_err("invalid");
    assert!(e.to_string().contains("negative tyre"));
}
