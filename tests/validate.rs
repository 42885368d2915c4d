//! The validation report: the committed docs/validation.md is exactly what the `metro_ride
//! validate` binary writes; its verdicts say what the thesis and our numbers say, checked here
//! from the numbers and the data file, not through the rule code (a claim of the thesis the
//! model contradicts never "agrees", one it cannot test is "not testable", a calibrated value is
//! counted apart); the variants change what they claim to change; and the shipped modal damping
//! ratios are the data file's Table 4.3 values.

use metro_ride::params::{Config, DampingModel};
use metro_ride::study::{Axis, Group, Measure, Parameter};
use metro_ride::thesis::{
    family_key, ChangeClaim, ChangeDirection, FrequencySource, ThesisResults,
};
use metro_ride::validate::{self, report, OperatingResult, Validation, VariantRun, REPORT_FILE};
use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

fn validation() -> &'static Validation {
    static RUN: OnceLock<Validation> = OnceLock::new();
    RUN.get_or_init(|| validate::run(&Config::mr73()).unwrap_or_else(|e| panic!("validate: {e}")))
}

fn markdown() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| report::markdown(validation()).unwrap_or_else(|e| panic!("report: {e}")))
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
fn committed_report_is_what_the_binary_writes() {
    let dir = std::env::temp_dir().join(format!("metro_ride_validate_{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_metro_ride"))
        .args(["validate", "--out"])
        .arg(&dir)
        .output()
        .expect("run metro_ride validate");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let written = std::fs::read_to_string(dir.join(REPORT_FILE)).expect("written report");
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
    // And the library's text is the binary's, so the checks below read the committed report.
    assert!(written == markdown(), "the binary and the library differ");
}

// ------------------------------------------------------------------ the report's rows, parsed

/// The report's vocabulary, longest first where one ends another.
const VERDICTS: [&str; 6] = [
    "sign only",
    "not testable",
    "agrees",
    "differs",
    "calibrated",
    "n/a",
];

/// A table row of the report, cells split on unescaped `|`.
#[derive(Debug)]
struct Row {
    cells: Vec<String>,
}

impl Row {
    fn place(&self) -> &str {
        &self.cells[0]
    }
    fn quantity(&self) -> &str {
        &self.cells[1]
    }
    fn thesis(&self) -> &str {
        &self.cells[2]
    }
    /// The verdict word of variant column `i` (0 = default).
    fn verdict(&self, i: usize) -> &str {
        let cell = &self.cells[3 + i];
        VERDICTS
            .iter()
            .find(|v| cell.ends_with(*v))
            .unwrap_or_else(|| panic!("no verdict in {cell:?} of {self:?}"))
    }
}

fn rows() -> Vec<Row> {
    markdown()
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| where") && !l.starts_with("|---"))
        .map(|l| {
            let mut cells = Vec::new();
            let mut cell = String::new();
            let mut escaped = false;
            for c in l.trim().trim_start_matches('|').chars() {
                match c {
                    '|' if !escaped => cells.push(std::mem::take(&mut cell).trim().to_string()),
                    _ => cell.push(c),
                }
                escaped = c == '\\';
            }
            Row { cells }
        })
        .collect()
}

/// The rows (by index) of a section's claim on `quantity` whose thesis text starts with `thesis`.
fn find_at(rows: &[Row], section: &str, quantity: &str, thesis: &str) -> Vec<usize> {
    let found: Vec<usize> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| {
            r.place().starts_with(&format!("{section} "))
                && r.quantity() == quantity
                && r.thesis().starts_with(thesis)
        })
        .map(|(i, _)| i)
        .collect();
    assert!(
        !found.is_empty(),
        "no row {section} / {quantity} / {thesis}"
    );
    found
}

fn find<'a>(rows: &'a [Row], section: &str, quantity: &str, thesis: &str) -> Vec<&'a Row> {
    find_at(rows, section, quantity, thesis)
        .into_iter()
        .map(|i| &rows[i])
        .collect()
}

fn column(key: &str) -> usize {
    validation()
        .runs
        .iter()
        .position(|r| r.variant.key == key)
        .unwrap_or_else(|| panic!("variant {key}"))
}

/// Our change (%) of `axis`/`measure` with `p` at `level` % against nominal, from the run's cases.
fn change(run: &VariantRun, p: Parameter, level: u32, axis: Axis, measure: Measure) -> f64 {
    let factor = f64::from(level) / 100.0;
    let case = run
        .cases
        .iter()
        .find(|c| c.case.group == Group::Design(p) && c.case.factor == factor)
        .unwrap_or_else(|| panic!("{} at {level} %", p.name()));
    100.0
        * (case.evaluation.metrics.get(axis, measure) / run.nominal.metrics.get(axis, measure)
            - 1.0)
}

fn quantity(axis: Axis, measure: Measure, level: u32) -> String {
    format!("{} {} at {level} %", axis.name(), measure.name())
}

/// The largest |change| of an axis with a parameter, over its measures and both levels.
fn largest(run: &VariantRun, p: Parameter, axis: Axis) -> f64 {
    [80, 120]
        .iter()
        .flat_map(|&l| Measure::ALL.map(|m| change(run, p, l, axis, m).abs()))
        .fold(0.0, f64::max)
}

/// The thesis's two quotes of one bar of Fig. 5.17 (12.1 % and 11 %) differ by 1.1 points: a gap
/// of two points is beyond any reading of its bar charts.
const BEYOND_READING_POINTS: f64 = 2.0;

/// No mechanism of the model moves an rms by less (the smallest real effect, bogie pitch inertia
/// on pitch, is 0.06 %), while the separate motions' cross terms stay below it (1.3e-3 % at most,
/// car and bogie pitch inertia on roll with aligned wheels).
const NO_EFFECT_PERCENT: f64 = 5e-3;

// ---------------------------------------------------------------------------------- verdicts

#[test]
fn falls_more_than_is_never_agreement_with_a_rise() {
    let (rows, v) = (rows(), validation());
    // Sec. 5.3.9: "the rms acceleration value decreases more due to decrease in bogie roll
    // moment inertia": ours rises at 80 %, by 10 %.
    let default = &v.runs[0];
    let ours = change(
        default,
        Parameter::BogieRollInertia,
        80,
        Axis::Roll,
        Measure::Overall,
    );
    assert!(ours > 5.0, "{ours}");
    let roll_80 = find(
        &rows,
        "5.3.9",
        "roll overall at 80 %",
        "falls more than at 120 %",
    );
    assert_eq!(roll_80[0].verdict(0), "differs");
    // Every "falls more" claim of the data file, every variant: a change that is not a fall
    // cannot agree (or be the right way).
    let thesis = ThesisResults::embedded();
    let mut checked = 0;
    for s in &thesis.design {
        for c in &s.claims {
            if c.claim != ChangeClaim::LargerThan || c.direction != Some(ChangeDirection::Decrease)
            {
                continue;
            }
            for &level in &c.levels {
                for &axis in &c.axes {
                    for &measure in &c.measures {
                        for row in find(
                            &rows,
                            &s.section,
                            &quantity(axis, measure, level),
                            "falls more than",
                        ) {
                            for (i, run) in v.runs.iter().enumerate() {
                                let ours = change(run, s.parameter, level, axis, measure);
                                if ours >= 0.0 {
                                    assert!(
                                        matches!(row.verdict(i), "differs" | "not testable"),
                                        "{} {}: ours {ours:+.2} % under {}: {:?}",
                                        s.section,
                                        row.quantity(),
                                        run.variant.key,
                                        row.verdict(i)
                                    );
                                    checked += 1;
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    println!("{checked} rises checked");
    assert!(checked >= 20, "{checked} rises checked");
}

#[test]
fn an_axis_a_parameter_does_not_move_is_not_testable() {
    let (rows, v) = (rows(), validation());
    let thesis = ThesisResults::embedded();
    // Each (row, column) once: a section's claims can share a row's quantity.
    let mut untestable = std::collections::BTreeSet::new();
    for s in &thesis.design {
        for c in &s.claims {
            for &axis in &c.axes {
                for (i, run) in v.runs.iter().enumerate() {
                    // A damper under modal damping has its own reason; this is about coupling.
                    if s.parameter.is_damping()
                        && run.variant.config.damping.model == DampingModel::Modal
                    {
                        continue;
                    }
                    if largest(run, s.parameter, axis) >= NO_EFFECT_PERCENT {
                        continue;
                    }
                    for &level in &c.levels {
                        for &measure in &c.measures {
                            let q = quantity(axis, measure, level);
                            for k in find_at(&rows, &s.section, &q, "") {
                                assert_eq!(
                                    rows[k].verdict(i),
                                    "not testable",
                                    "{} {q} under {}",
                                    s.section,
                                    run.variant.key
                                );
                                untestable.insert((k, i));
                            }
                        }
                    }
                }
            }
        }
    }
    // The roll inertias on vertical and pitch, the pitch inertias on roll: 10 rows of sec. 5.3.4,
    // 6 of 5.3.5, 12 of 5.3.9, 1 of 5.3.10, 10 of 5.3.14 (the 28 "little change" ones among them
    // used to agree at 0.0 %), in every variant.
    assert_eq!(untestable.len(), 39 * v.runs.len());
}

#[test]
fn one_set_of_motions_does_not_move_the_other() {
    // The report's "does not couple" rests on the car's symmetry (study::Plane); the model must
    // bear it out under every variant, or those verdicts would hide a real effect.
    for run in &validation().runs {
        for p in Parameter::ALL {
            for axis in Axis::ALL {
                let l = largest(run, p, axis);
                if !p.plane().reaches(axis) {
                    assert!(
                        l < NO_EFFECT_PERCENT,
                        "{} moves {} by {l:.1e} % under {}",
                        p.name(),
                        axis.name(),
                        run.variant.key
                    );
                }
            }
        }
    }
}

#[test]
fn dampers_and_damping_ratios_under_modal_damping_are_not_testable() {
    let (rows, v) = (rows(), validation());
    let thesis = ThesisResults::embedded();
    let elements = column("elements");
    for s in thesis.design.iter().filter(|s| s.parameter.is_damping()) {
        for c in &s.claims {
            for &level in &c.levels {
                for &axis in &c.axes {
                    for &measure in &c.measures {
                        for row in find(&rows, &s.section, &quantity(axis, measure, level), "") {
                            for (i, run) in v.runs.iter().enumerate() {
                                let modal = run.variant.config.damping.model == DampingModel::Modal;
                                assert_eq!(
                                    row.verdict(i) == "not testable",
                                    modal,
                                    "{} {} under {}",
                                    s.section,
                                    row.quantity(),
                                    run.variant.key
                                );
                            }
                        }
                    }
                }
            }
        }
    }
    // Table 4.3's ζ: an input under modal damping; with the elements' dampers, agreement means
    // the same printed value (Table 4.3 prints ζ to 0.01).
    let mut table: Vec<_> = thesis.table_4_3.rows.iter().collect();
    table.sort_by(|a, b| a.natural_hz.total_cmp(&b.natural_hz));
    let zeta_rows: Vec<&Row> = rows
        .iter()
        .filter(|r| r.quantity().ends_with(" ζ"))
        .collect();
    assert_eq!(zeta_rows.len(), 23);
    for (rank, (row, th)) in zeta_rows.iter().zip(&table).enumerate() {
        assert_eq!(row.verdict(0), "not testable", "{}", row.quantity());
        let ours = v.runs[elements].modes[rank].damping_ratio;
        let same_printed = (ours - th.damping_ratio).abs() <= 0.005;
        assert_eq!(
            row.verdict(elements) == "agrees",
            same_printed,
            "{}: {ours:.4} against {}",
            row.quantity(),
            th.damping_ratio
        );
    }
}

#[test]
fn calibrated_mode_frequencies_are_counted_apart() {
    // docs/model-notes.md, Elements 1-3: the car lateral share and the lateral mount readings
    // were chosen to reproduce Table 4.3's lateral modes.
    let rows = rows();
    let labels = ["Car and Bogie lateral", "Axle lateral"];
    let calibrated: Vec<&Row> = rows
        .iter()
        .filter(|r| {
            r.place().starts_with("Table 4.3 #")
                && labels.iter().any(|l| r.quantity().starts_with(l))
                && (r.quantity().contains(" f_n ") || r.quantity().contains(" f_d "))
        })
        .collect();
    assert_eq!(calibrated.len(), 12, "6 modes × f_n, f_d");
    for r in calibrated {
        for i in 0..validation().runs.len() {
            assert_eq!(r.verdict(i), "calibrated", "{}", r.quantity());
        }
    }
    // The text's axle lateral frequencies too.
    for r in rows
        .iter()
        .filter(|r| r.quantity().starts_with("axle lateral (Table 4.3"))
    {
        assert_eq!(r.verdict(0), "calibrated", "{}", r.quantity());
    }
}

#[test]
fn a_stated_percentage_needs_its_sign_and_the_thesis_s_precision() {
    let (rows, v) = (rows(), validation());
    let thesis = ThesisResults::embedded();
    // Sec. 5.3.14: -6 % against ours -7.9 % is 32 % off: the direction only.
    let roll_band = find(&rows, "5.3.14", "roll band at 80 %", "-6.0 %");
    assert_eq!(roll_band[0].verdict(0), "sign only");
    let mut checked = 0;
    for s in &thesis.design {
        for c in s.claims.iter().filter(|c| c.claim == ChangeClaim::Percent) {
            let stated = c.value.expect("a percent claim states its value");
            for &level in &c.levels {
                for &axis in &c.axes {
                    for &measure in &c.measures {
                        let thesis_text = format!("{stated:+.1} %");
                        for row in find(
                            &rows,
                            &s.section,
                            &quantity(axis, measure, level),
                            &thesis_text,
                        ) {
                            for (i, run) in v.runs.iter().enumerate() {
                                let verdict = row.verdict(i);
                                if verdict == "not testable" {
                                    continue;
                                }
                                let ours = change(run, s.parameter, level, axis, measure);
                                let gap = (ours - stated).abs();
                                let expected = if ours * stated <= 0.0 || ours.abs() < 0.5 {
                                    // The other way, or no change the thesis could have read.
                                    Some("differs")
                                } else if ours.abs() >= BEYOND_READING_POINTS
                                    && gap > BEYOND_READING_POINTS
                                {
                                    Some("sign only")
                                } else if gap <= 0.5 {
                                    Some("agrees")
                                } else {
                                    None
                                };
                                if let Some(e) = expected {
                                    assert_eq!(
                                        verdict,
                                        e,
                                        "{} {}: {ours:+.2} against {stated:+} under {}",
                                        s.section,
                                        row.quantity(),
                                        run.variant.key
                                    );
                                    checked += 1;
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    println!("{checked} stated percentages checked");
    assert!(checked >= 60, "{checked}");
}

#[test]
fn an_optimal_set_reduction_is_judged_on_its_size() {
    // Each level is the best of three for the objective, so a positive reduction is what the
    // selection makes: far from the thesis's number is "differs", never "sign only".
    let (rows, v) = (rows(), validation());
    for r in &ThesisResults::embedded().optimal_set.reductions {
        let q = format!(
            "reduction of {} {} (%, positive = lower rms)",
            r.axis.name(),
            r.measure.name()
        );
        let row = rows
            .iter()
            .find(|x| x.quantity() == q)
            .unwrap_or_else(|| panic!("{q}"));
        for (i, run) in v.runs.iter().enumerate() {
            let ours = run
                .discrete
                .reductions
                .iter()
                .find(|x| x.axis == r.axis && x.measure == r.measure)
                .map(|x| x.reduction_percent)
                .expect("reduction");
            if (ours - r.percent).abs() > BEYOND_READING_POINTS {
                assert_eq!(
                    row.verdict(i),
                    "differs",
                    "{q}: {ours:.1} against {}",
                    r.percent
                );
            }
            assert_ne!(row.verdict(i), "sign only", "{q}");
        }
    }
}

/// The bullet table's default tally of a conclusion (counts in the report's verdict order).
fn bullet_tally(source: &str) -> (usize, Vec<usize>) {
    let line = markdown()
        .lines()
        .find(|l| l.starts_with(&format!("| {source} |")))
        .unwrap_or_else(|| panic!("bullet {source}"));
    let cells: Vec<&str> = line.split(" | ").collect();
    let rows: usize = cells[2].parse().expect("row count");
    let counts = cells[3]
        .split(" / ")
        .map(|n| n.parse().expect("count"))
        .collect();
    (rows, counts)
}

#[test]
fn each_bullet_is_judged_on_its_own_claim() {
    let thesis = ThesisResults::embedded();
    let v = validation();
    // Bullet 1: pitch rms "affected by" the car roll inertia, roll by the pitch inertia. Ours
    // moves by less than a thousandth of a percent: nothing of it can agree (it used to count
    // 17 agreeing rows, among them "pitch shows little change").
    for (p, axis) in [
        (Parameter::CarRollInertia, Axis::Pitch),
        (Parameter::CarPitchInertia, Axis::Roll),
    ] {
        assert!(largest(&v.runs[0], p, axis) < NO_EFFECT_PERCENT);
    }
    let coupling = thesis.conclusion("coupling").expect("bullet 1").source();
    let (n, counts) = bullet_tally(&coupling);
    assert_eq!(counts[0], 0, "bullet 1 agrees on {counts:?} of {n}");
    assert_eq!(counts[3], n, "bullet 1: all not testable");
    // Bullet 2 (the measured response): the measured frequencies only, not the ζ the
    // configuration restates.
    let measured = thesis
        .table_4_3
        .rows
        .iter()
        .filter(|r| r.measured_hz.is_some())
        .count()
        + thesis
            .mode_statements
            .iter()
            .filter(|s| s.source == FrequencySource::Measured)
            .count();
    let validation_bullet = thesis.conclusion("validation").expect("bullet 2").source();
    let (n, counts) = bullet_tally(&validation_bullet);
    assert_eq!(n, measured);
    assert_eq!(counts.iter().sum::<usize>(), measured);
    assert_eq!(counts[3], 0, "no restated ζ among bullet 2's rows");
    // Bullet 11: the nine reductions, each far from the thesis's.
    let optimal = thesis
        .conclusion("optimal_set")
        .expect("bullet 11")
        .source();
    let (n, counts) = bullet_tally(&optimal);
    assert_eq!(n, thesis.optimal_set.reductions.len());
    assert_eq!(counts[0], 0);
    // The two conclusions of bullet 10 take their own parameters' rows, not each other's: their
    // own claims and the recommendation for their parameter.
    for id in ["tyre_stiffness", "tyre_damping"] {
        let c = thesis.conclusion(id).expect("bullet 10");
        let own: usize = c
            .design
            .iter()
            .flat_map(|p| &p.claims)
            .map(|x| x.levels.len() * x.axes.len() * x.measures.len())
            .sum();
        let recommended = thesis
            .recommendations
            .iter()
            .filter(|r| r.bullet == c.bullet && c.design.iter().any(|p| p.parameter == r.parameter))
            .count();
        let (n, _) = bullet_tally(&c.source());
        assert_eq!(n, own + recommended, "{id}");
    }
}

// ---------------------------------------------------------------------------------- variants

fn at(run: &[OperatingResult], kmh: f64) -> &OperatingResult {
    run.iter()
        .find(|o| o.level == kmh && o.group == metro_ride::thesis::OperatingGroup::Speed)
        .expect("speed level evaluated")
}

#[test]
fn variants_change_what_they_claim() {
    let v = validation();
    let run = |key: &str| &v.runs[column(key)];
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

// ------------------------------------------------------------------------- chapter-4 peaks

#[test]
fn every_chapter_4_peak_has_its_row_and_agrees_only_within_its_printed_digit() {
    use metro_ride::thesis::PeakReading;
    let (rows, v) = (rows(), validation());
    let peak_rows: Vec<&Row> = rows
        .iter()
        .filter(|r| r.place().starts_with("Fig. 4."))
        .collect();
    // A row per stated peak, per body when the text says each body shows it, in the data
    // file's order.
    let mut at = 0;
    for entry in &v.thesis.figure_peaks {
        let per_peak = match entry.reading {
            PeakReading::Each if !entry.bodies.is_empty() => entry.bodies.len(),
            _ => 1,
        };
        for _ in 0..per_peak {
            for stated in &entry.hz {
                let row = peak_rows
                    .get(at)
                    .unwrap_or_else(|| panic!("no row for Fig. {} {}", entry.figure, stated.hz));
                at += 1;
                assert!(
                    row.place().starts_with(&format!("Fig. {} ", entry.figure)),
                    "{row:?}"
                );
                // The tolerance from the digits as the data file prints them: half a unit of
                // the last one, and half of the 0.01 Hz grid step.
                let printed = String::from(*stated);
                let decimals = printed.split_once('.').map_or(0, |(_, d)| d.len());
                let tolerance = 0.5 * 10f64.powi(-(decimals as i32)) + 0.005;
                for i in 0..v.runs.len() {
                    let verdict = row.verdict(i);
                    if entry.untestable.is_some() {
                        assert_eq!(verdict, "not testable", "{row:?}");
                        continue;
                    }
                    let cell = &row.cells[3 + i];
                    if verdict == "agrees" {
                        let ours: f64 = cell
                            .split_whitespace()
                            .next()
                            .and_then(|x| x.parse().ok())
                            .unwrap_or_else(|| panic!("no number in {cell:?}"));
                        // Ours is printed to 0.01 Hz (a wheel line's frequency is off the grid).
                        assert!(
                            (ours - stated.hz).abs() <= tolerance + 0.005,
                            "{row:?}: {ours} against {} ± {tolerance}",
                            stated.hz
                        );
                    }
                    if cell.starts_with("no peak") {
                        assert_ne!(verdict, "agrees", "{row:?}");
                    }
                }
            }
        }
    }
    assert_eq!(at, peak_rows.len(), "rows without a stated peak");
}

// ----------------------------------------------------------------------------- mode shifts

#[test]
fn a_mode_shift_agrees_only_when_every_mode_it_means_moves_that_way() {
    use metro_ride::thesis::{ShiftClaim, ShiftQuantity};
    let (rows, v) = (rows(), validation());
    let shift_rows: Vec<&Row> = rows
        .iter()
        .filter(|r| {
            r.place().starts_with("sec. 5.3.")
                && (r.quantity().starts_with("f_n (Hz) of") || r.quantity().starts_with("ζ of"))
        })
        .collect();
    let expected: usize = v.thesis.mode_shifts.iter().map(|s| s.levels.len()).sum();
    assert_eq!(shift_rows.len(), expected);
    let mut k = 0;
    for (i, s) in v.thesis.mode_shifts.iter().enumerate() {
        for (j, _) in s.levels.iter().enumerate() {
            let row = shift_rows[k];
            k += 1;
            for (c, run) in v.runs.iter().enumerate() {
                let verdict = row.verdict(c);
                let modal = run.variant.config.damping.model == DampingModel::Modal;
                // ζ is an input under modal damping.
                if modal && s.quantity == ShiftQuantity::DampingRatio {
                    assert_eq!(verdict, "not testable", "{row:?}");
                    continue;
                }
                if verdict != "agrees" {
                    continue;
                }
                // Recomputed from the runs: the nominal modes the claim means, by rank.
                let level = &run.shift_modes[i][j];
                // Each mode's move, and its half-power half-width ζ·f_n (a "minimal" bound).
                let moves: Vec<(f64, f64)> = run
                    .modes
                    .iter()
                    .zip(level)
                    .filter(|(n, _)| s.selects(&n.families, n.natural_frequency_hz))
                    .map(|(n, l)| match s.quantity {
                        ShiftQuantity::Natural => (
                            l.natural_frequency_hz - n.natural_frequency_hz,
                            n.damping_ratio * n.natural_frequency_hz,
                        ),
                        ShiftQuantity::DampingRatio => (l.damping_ratio - n.damping_ratio, 0.005),
                    })
                    .collect();
                assert!(!moves.is_empty(), "{row:?}");
                // Half the last digit Table 4.3 prints, 0.01 Hz and 0.01.
                let printed = 0.005;
                let ok = match s.claim {
                    ShiftClaim::Increase => moves.iter().all(|(m, _)| *m >= printed),
                    ShiftClaim::Decrease => moves.iter().all(|(m, _)| *m <= -printed),
                    ShiftClaim::Changes => moves.iter().all(|(m, _)| m.abs() >= printed),
                    ShiftClaim::Small => moves.iter().all(|(m, width)| m.abs() <= *width),
                };
                assert!(ok, "{row:?}: {moves:?}");
            }
        }
    }
}
