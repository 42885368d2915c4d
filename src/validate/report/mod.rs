//! The Markdown of `docs/validation.md`: one table per kind of thesis result, a row per
//! comparison with the thesis's value, ours under each variant with its verdict, and a note;
//! the tallies per variant, the largest differences and the sec. 6.3 conclusions by bullet on
//! top. Numbers have fixed digits so the file is byte-stable.

mod claims;
mod peaks;
mod shifts;
mod tables;

use super::{ValidateError, Validation};
use crate::study::Parameter;
use crate::thesis::{Conclusion, OrderClaim};
use crate::verdict::{self, Verdict};
use claims::*;
use std::fmt::Write as _;
use tables::*;

fn write_table(out: &mut String, v: &Validation, t: &Table) {
    out.push_str("| where | quantity | thesis |");
    for r in &v.runs {
        let _ = write!(out, " {} |", r.variant.key);
    }
    out.push_str(" note |\n|---|---|---|");
    for _ in &v.runs {
        out.push_str("---|");
    }
    out.push_str("---|\n");
    for row in &t.rows {
        let _ = write!(
            out,
            "| {} | {} | {} |",
            escape(&row.place),
            escape(&row.quantity),
            escape(&row.thesis)
        );
        for c in &row.cells {
            let _ = write!(out, " {} {} |", escape(&c.text), c.verdict.word());
        }
        let _ = writeln!(out, " {} |", escape(&row.note));
    }
    out.push('\n');
}

fn write_quotes(out: &mut String, quotes: &[String], from: usize) {
    for (i, q) in quotes.iter().enumerate().skip(from) {
        let _ = writeln!(out, "{}. {}", i + 1, escape(q));
    }
    out.push('\n');
}

/// The count of each verdict of [`Verdict::ALL`] in one variant's column.
fn tally(rows: &[&Row], variant: usize) -> [usize; Verdict::ALL.len()] {
    let mut n = [0; Verdict::ALL.len()];
    for r in rows {
        if let Some(c) = r.cells.get(variant) {
            if let Some(k) = Verdict::ALL.iter().position(|x| *x == c.verdict) {
                n[k] += 1;
            }
        }
    }
    n
}

fn tally_text(n: [usize; Verdict::ALL.len()]) -> String {
    n.map(|k| k.to_string()).join(" / ")
}

/// The verdicts in the tallies' order.
fn tally_legend() -> String {
    Verdict::ALL.map(Verdict::word).join(" / ")
}

/// Whether a row is about a conclusion's own claim: one of its own claims or a row quoted from
/// the bullet (its section), or a row of a table the bullet is judged on.
fn about(row: &Row, c: &Conclusion) -> bool {
    let own_parameter = row
        .parameter
        .is_none_or(|p| c.design.iter().any(|d| d.parameter == p));
    (row.section == format!("6.3 bullet {}", c.bullet) && own_parameter)
        || row.group.is_some_and(|g| c.judged_by.contains(&g))
}

/// What a verdict means, when a comparison is not testable or calibrated, and each tolerance
/// with its reason.
fn write_rules(out: &mut String, v: &Validation) {
    out.push_str("## Verdicts and rules\n\n");
    out.push_str(
        "Before its rule, each comparison is asked whether our value can say anything about the \
         thesis's (`src/verdict/`):\n\n\
         - *not testable*: the model has no mechanism for the effect, so our value can neither \
         confirm nor refute it. A roll inertia read on the vertical or pitch rms, or a pitch inertia \
         on the roll rms: bounce/pitch and roll are separate motions of the car (the springs' \
         offsets couple them by less than 1e-4), which the model confirms case by case (a change \
         below the tolerance below). A damper under modal damping: every mode keeps the ζ of \
         `damping.modal_ratios`, so a damper's value reaches no ζ (the `elements` column tests \
         these claims). Table 4.3's ζ under modal damping: an input. The note says why.\n\
         - *calibrated*: the configuration was chosen to reproduce the value. Counted apart, never \
         as agreement:\n",
    );
    for (family, why) in verdict::CALIBRATED_MODES {
        let _ = writeln!(out, "  - {}: {}.", family.name(), escape(why));
    }
    out.push_str(
        "\nOtherwise the rule decides: *agrees*; *sign only*, the direction right and the size \
         outside the tolerance; *differs*; *n/a* where the model has no counterpart. The \
         tolerances, each with its reason:\n\n| kind of result | tolerance | why |\n|---|---|---|\n",
    );
    for t in verdict::tolerances(&v.precision) {
        let _ = writeln!(
            out,
            "| {} | {} | {} |",
            escape(t.kind),
            escape(&t.tolerance),
            escape(t.reason)
        );
    }
    out.push_str(
        "\n- Changes are 100·(rms at the level / nominal rms − 1) %, negative = lower. \"Up to x\" \
         agrees with a change of x's sign of at least the minimum and at most |x| plus the \
         tolerance; \"more than x\" with at least |x| less it. \"Falls more than\" (or \"rises more \
         than\") needs a change that way of at least the minimum that also exceeds the other change \
         that way by the minimum; the way right but not larger is *sign only*.\n\
         - Reductions of the optimal set (positive = lower rms) are judged on their size alone: \
         each level is the best of three for the objective, so a positive reduction is what the \
         selection makes, not a finding. A recommended direction agrees when our optimal set moves \
         the parameter that way.\n\
         - Table 4.3's rows are matched to our modes by rank in frequency order (as `metro_ride \
         modes`), and so are the text's mode frequencies, through the table row they are about.\n\n",
    );
}

/// The whole report.
pub fn markdown(v: &Validation) -> Result<String, ValidateError> {
    let mut quotes: Vec<String> = Vec::new();
    let [f_n, f_d, zeta, measured] = table_4_3(v)?;
    let text_modes = mode_statements(v)?;
    let fig_peaks = peaks::figure_peaks(v);
    let wheels = wheel_frequencies(v);
    let ops = operating(v, &mut quotes);
    let operating_quotes = quotes.len();
    let mags = magnitude(v)?;
    let mut design_tables = Vec::new();
    for p in Parameter::ALL {
        let from = quotes.len();
        let t = design(v, p, &mut quotes);
        design_tables.push((p, from, quotes.len(), t));
    }
    let shifts = shifts::mode_shifts(v);
    let reds = reductions(v);
    let dirs = directions(v);
    let ecc = eccentricities(v);
    let own = conclusions(v);

    let mut all: Vec<&Row> = Vec::new();
    for t in [
        &ecc,
        &f_n,
        &f_d,
        &zeta,
        &measured,
        &text_modes,
        &fig_peaks,
        &wheels,
        &ops,
        &mags,
    ] {
        all.extend(t.rows.iter());
    }
    for (_, _, _, t) in &design_tables {
        all.extend(t.rows.iter());
    }
    all.extend(shifts.rows.iter());
    all.extend(reds.rows.iter());
    all.extend(dirs.rows.iter());
    all.extend(own.rows.iter());

    let mut out = String::from("# Validation against the thesis\n\n");
    out.push_str(
        "Generated by `metro_ride validate` (`src/validate/`) from `config/thesis_results.yaml`, the \
         one source of the thesis's numbers; do not edit by hand. `tests/validate.rs` fails when this \
         file differs from what the command writes. Each row is one thesis result: its value, ours under \
         the default configuration and each variant, the verdict by the rules below, and a note.\n\n",
    );
    out.push_str("## Variants\n\n| column | configuration |\n|---|---|\n");
    for r in &v.runs {
        let _ = writeln!(
            out,
            "| {} | {} |",
            r.variant.key,
            escape(&r.variant.description)
        );
    }
    let s = &v.settings;
    let _ = writeln!(
        out,
        "\nEach variant runs the modes at {:.0} % load, the speeds and loads of secs. 5.3.1-5.3.2, the 14 \
         design parameters at {} % of nominal ({:.0} km/h, {:.0} % load) and the discrete optimal set of \
         sec. 5.4 (best level per parameter by the study's objective, {}). The study's continuous \
         optimum is not run: the thesis has no counterpart.\n",
        100.0 * s.design_load,
        s.factors
            .iter()
            .map(|f| format!("{:.0}", 100.0 * f))
            .collect::<Vec<_>>()
            .join(" / "),
        s.design_speed_kmh,
        100.0 * s.design_load,
        s.objective.description()
    );
    write_rules(&mut out, v);

    let _ = writeln!(
        out,
        "## Summary\n\nVerdicts per variant: {}.\n",
        tally_legend()
    );
    out.push_str("| results |");
    for r in &v.runs {
        let _ = write!(out, " {} |", r.variant.key);
    }
    out.push_str("\n|---|");
    for _ in &v.runs {
        out.push_str("---|");
    }
    out.push('\n');
    let groups: Vec<(&str, Vec<&Row>)> = vec![
        ("eccentricity (Table 2.1)", ecc.rows.iter().collect()),
        (
            "modes: Table 4.3 and the text",
            [&f_n, &f_d, &zeta, &measured, &text_modes]
                .iter()
                .flat_map(|t| t.rows.iter())
                .collect(),
        ),
        (
            "chapter-4 figure peaks (Figs. 4.1-4.20)",
            fig_peaks.rows.iter().collect(),
        ),
        ("tyre rolling frequency", wheels.rows.iter().collect()),
        (
            "speed and load (5.3.1, 5.3.2, 6.3 bullet 3)",
            ops.rows.iter().chain(mags.rows.iter()).collect(),
        ),
        (
            "design parameters (5.3.3-5.3.16)",
            design_tables
                .iter()
                .flat_map(|(_, _, _, t)| t.rows.iter())
                .collect(),
        ),
        (
            "mode shifts with a design parameter (5.3.7-5.3.15)",
            shifts.rows.iter().collect(),
        ),
        (
            "optimal set: reductions and directions (5.4, 6.3)",
            reds.rows.iter().chain(dirs.rows.iter()).collect(),
        ),
        (
            "sec. 6.3 conclusions' own claims",
            own.rows.iter().collect(),
        ),
        ("all", all.clone()),
    ];
    for (name, rows) in &groups {
        let _ = write!(out, "| {name} ({} rows) |", rows.len());
        for i in 0..v.runs.len() {
            let _ = write!(out, " {} |", tally_text(tally(rows, i)));
        }
        out.push('\n');
    }
    out.push('\n');

    // The largest stated-value differences of the default configuration.
    let mut gaps: Vec<(&Row, f64)> = all
        .iter()
        .filter(|r| r.section.starts_with('5') || r.section.starts_with("6.3"))
        .filter_map(|r| r.cells.first().and_then(|c| c.gap).map(|g| (*r, g)))
        .collect();
    gaps.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    out.push_str(
        "Largest differences from a stated percentage or magnitude (default configuration; \
         percentage points for changes and reductions, % of the thesis's value for magnitudes):\n\n",
    );
    for (row, gap) in gaps.iter().take(10) {
        let ours = row.cells.first().map_or("", |c| c.text.as_str());
        let _ = writeln!(
            out,
            "- {}: {} — thesis {}, ours {} ({:+.1}){}",
            row.place,
            row.quantity,
            row.thesis.split(" — ").next().unwrap_or(&row.thesis),
            ours,
            gap,
            if row.note.is_empty() {
                String::new()
            } else {
                format!("; {}", row.note)
            }
        );
    }
    out.push('\n');

    out.push_str("## Known reasons for the differences\n\n");
    write_reasons(&mut out, v);

    out.push_str("## Sec. 6.3 conclusions by bullet\n\n");
    let _ = write!(
        out,
        "Each conclusion is judged on the rows about its own claim only: its own claims (the \
         bullet's sentence as changes at 80 / 120 %, in \"Sec. 6.3 conclusions' own claims\" \
         below), the rows quoted from the bullet in the other tables (its section), and the table it \
         names (bullet 2: the measured frequencies; bullet 11: the optimal set's reductions). \
         Tallied per variant as {}.\n\n| bullet | conclusion | rows |",
        tally_legend()
    );
    for r in &v.runs {
        let _ = write!(out, " {} |", r.variant.key);
    }
    out.push_str("\n|---|---|---|");
    for _ in &v.runs {
        out.push_str("---|");
    }
    out.push('\n');
    for c in &v.thesis.conclusions {
        let rows: Vec<&Row> = all.iter().copied().filter(|r| about(r, c)).collect();
        let _ = write!(
            out,
            "| {} | {} | {} |",
            c.source(),
            escape(&c.summary),
            rows.len()
        );
        for i in 0..v.runs.len() {
            let _ = write!(out, " {} |", tally_text(tally(&rows, i)));
        }
        out.push('\n');
    }
    out.push('\n');

    out.push_str("## Eccentricity of an out-of-round tyre (sec. 2.4.2, Table 2.1)\n\n");
    out.push_str(
        "Ours: eq. 2.23 as the model evaluates it for `wheels.eccentricity_source: oor_polynomial` \
         (floored at 0 below 0.22 mm OOR). The default source is Table 4.4, whose values for the same \
         OOR the note gives with their ratio to Table 2.1.\n\n",
    );
    write_table(&mut out, v, &ecc);
    out.push_str("## Modes (sec. 4.2, Table 4.3)\n\n### Natural frequency\n\n");
    write_table(&mut out, v, &f_n);
    out.push_str("### Damped natural frequency\n\n");
    write_table(&mut out, v, &f_d);
    out.push_str("### Damping ratio\n\n");
    write_table(&mut out, v, &zeta);
    let worst = v
        .thesis
        .table_4_3
        .rows
        .iter()
        .filter_map(|r| r.measured_hz.map(|m| (r, 100.0 * (r.natural_hz / m - 1.0))))
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
    out.push_str("### Against the measured frequencies\n\n");
    if let Some((row, d)) = worst {
        let _ = writeln!(
            out,
            "The thesis's own model differs from these by up to {d:+.0} % ({}, {:.2} Hz against {:.1} Hz \
             measured); sec. 4.2 discusses why.\n",
            row.label,
            row.natural_hz,
            row.measured_hz.unwrap_or(f64::NAN)
        );
    }
    write_table(&mut out, v, &measured);
    out.push_str("### Mode frequencies stated in the text\n\n");
    write_table(&mut out, v, &text_modes);

    write_figure_peaks(&mut out, v, &fig_peaks);

    out.push_str("## Tyre rolling frequency\n\n");
    let radius = v
        .runs
        .first()
        .map_or(f64::NAN, |r| r.variant.config.vehicle.tyre.radius_m);
    let _ = writeln!(
        out,
        "Ours: f_w = v/(2πr), r = {radius:.3} m (`vehicle.tyre.radius_m`).\n"
    );
    write_table(&mut out, v, &wheels);

    out.push_str("## Speed and load (secs. 5.3.1, 5.3.2; sec. 6.3 bullets 3-5)\n\n");
    out.push_str(
        "The thesis gives no rms values for Figs. 5.1 and 5.2 in its text, only orderings; ours are the \
         rms values at the listed levels (speeds at 100 % load, loads at 60 km/h).\n\n",
    );
    write_table(&mut out, v, &ops);
    write_quotes(&mut out, &quotes[..operating_quotes], 0);
    write_table(&mut out, v, &mags);

    write_load_model(&mut out, v);

    out.push_str("## Design parameters (secs. 5.3.3-5.3.16)\n\n");
    out.push_str(
        "Change against the nominal design at 60 km/h, 100 % load. The note gives the default \
         configuration's change of the track and wheel parts of the same rms (they add in mean \
         square), which shows which excitation drives the total.\n\n",
    );
    for (p, from, to, t) in &design_tables {
        let _ = writeln!(
            out,
            "### {} ({}, `{}`)\n",
            p.name(),
            p.section(),
            p.config_path()
        );
        write_table(&mut out, v, t);
        write_quotes(&mut out, &quotes[..*to], *from);
        if let Some(run) = v.runs.first() {
            let _ = writeln!(
                out,
                "Modes below 20 Hz that moved by more than {:.0} % (default): {}.\n",
                100.0 * v.settings.mode_shift_threshold,
                moved_modes_text(run, *p)
            );
        }
    }

    out.push_str(
        "## Mode shifts with a design parameter (secs. 5.3.7, 5.3.12, 5.3.13, 5.3.15)\n\n",
    );
    out.push_str(
        "What the text says a parameter's change does to the modes, against our modes at 100 % \
         load: the modes it is about are chosen on the nominal modes (their families, their f_n \
         band), paired with the level's by rank in frequency order, and counted as up or down when \
         f_n moves by at least 0.005 Hz or ζ by at least 0.005 (half the last digit of Table 4.3). \
         Under modal damping every ζ is `damping.modal_ratios`, so the ζ rows are not testable \
         there (the `elements` column tests them); f_n are the model's own under either damping (modal \
         damping keeps each mode's ω_n = |λ| of the element-damped poles, so a damper moves it a little).\n\n",
    );
    write_table(&mut out, v, &shifts);

    out.push_str("## Optimal set (sec. 5.4, Fig. 5.17; sec. 6.3 bullet 11)\n\n");
    let _ = writeln!(
        out,
        "\"{}\" The thesis does not list the levels it chose; the directions below are sec. 6.3's \
         recommendations.\n",
        escape(&v.thesis.optimal_set.wording)
    );
    write_table(&mut out, v, &reds);
    out.push_str("### Parameter directions against sec. 6.3's recommendations\n\n");
    write_table(&mut out, v, &dirs);

    out.push_str("## Sec. 6.3 conclusions' own claims\n\n");
    out.push_str(
        "Each bullet's sentence read as changes against the nominal design at 80 / 120 % \
         (`conclusions[].design` in the data file), by the same rules as secs. 5.3.3-5.3.16.\n\n",
    );
    write_table(&mut out, v, &own);
    for c in v.thesis.conclusions.iter().filter(|c| !c.design.is_empty()) {
        let _ = writeln!(out, "- {}: \"{}\"", c.source(), escape(&c.wording));
    }
    out.push('\n');

    out.push_str("## Slips of the text\n\n");
    for s in &v.thesis.slips {
        let _ = writeln!(
            out,
            "- sec. {}: \"{}\" — read as: {}",
            s.section,
            escape(&s.text),
            escape(&s.reading)
        );
    }
    Ok(out)
}

/// The chapter-4 figures' peaks: how the model's curves are made and read, the counts, the rows.
fn write_figure_peaks(out: &mut String, v: &Validation, t: &Table) {
    out.push_str("## Peaks of the chapter-4 figures (secs. 4.2.1-4.6, Figs. 4.1-4.20)\n\n");
    let rule = crate::response::peaks::PeakRule::THESIS_TEXT;
    let grid = crate::response::bodies::SpectrumGrid::THESIS_FIGURES;
    let _ = writeln!(
        out,
        "Every peak frequency the chapter-4 text states (`figure_peaks` in the data file), against \
         the nearest peak of the same curve of the model: the transmissibility |q/z_o| to one \
         road input under all eight wheels (Figs. 4.1-4.3), the acceleration PSD due to the track \
         alone (Figs. 4.5-4.7), the wheel lines of the mass unbalance or of the tyres' radius \
         variation alone (Figs. 4.8, 4.9, 4.12; their input, Fig. 4.11), or the track PSD with \
         every wheel line (Figs. 4.13-4.20, against the field data), at the bodies' mass centres, \
         {:.0} km/h and {:.0} % load, on {}-{} Hz in {} Hz steps (`metro_ride psd --body B --axis A` \
         prints the track PSDs and their peaks). A peak is a local maximum of the curve at least {} dB above \
         its col, maxima closer than {} Hz merged into the highest (`src/response/peaks.rs`); a wheel \
         line is a peak when its mean square per {} Hz stands {} dB above the PSD under it. Where the \
         text says the responses of several bodies show a peak without saying which, the row takes \
         the nearest peak of any of them (and names its DOF); where it says each does, each body has \
         its row. Peaks the text gives to the car body's bending, or that the thesis's broadband \
         treatment of the tyre non-uniformity makes below the rolling frequency, are not testable \
         with a rigid model whose out-of-roundness is lines at k·f_w.\n",
        super::figures::FIGURE_SPEED_M_PER_S * crate::units::KMH_PER_M_PER_S,
        100.0 * v.settings.design_load,
        grid.from_hz,
        grid.to_hz,
        grid.step_hz,
        rule.min_prominence_db,
        rule.resolution_hz,
        rule.resolution_hz,
        rule.min_prominence_db,
    );
    let rows: Vec<&Row> = t.rows.iter().collect();
    let _ = writeln!(out, "Counts ({}), {} rows:\n", tally_legend(), rows.len());
    for (i, r) in v.runs.iter().enumerate() {
        let _ = writeln!(out, "- {}: {}", r.variant.key, tally_text(tally(&rows, i)));
    }
    out.push('\n');
    write_table(out, v, t);
}

/// The load model under both readings of Table 4.1.
fn write_load_model(out: &mut String, v: &Validation) {
    let facts = &v.thesis.load_model;
    out.push_str("## The load model (Table 4.1, sec. 5.3.2)\n\n");
    let pass = v
        .runs
        .first()
        .map_or(f64::NAN, |r| r.variant.config.load.rated_passenger_mass_kg);
    let _ = writeln!(
        out,
        "Table 4.1 gives m_c = {:.0} kg without saying at which load; {} passengers (sec. {}) at 75 kg \
         are {pass:.0} kg. Read as the loaded car (the default, `load.reference_fraction: 1`), the empty \
         body is {:.0} kg; read as the empty car (`load.reference_fraction: 0`), the full one is {:.0} kg. \
         The car's roll and pitch inertias scale with its mass in both. Speed 60 km/h.\n",
        facts.car_body_mass_kg,
        facts.passengers,
        facts.passengers_section,
        facts.car_body_mass_kg - pass,
        facts.car_body_mass_kg + pass
    );
    out.push_str(
        "| Table 4.1 read as | load | car body (kg) | car vertical f_n (Hz) | vertical overall | vertical weighted | vertical band | roll overall | pitch overall |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for reading in &v.load_readings {
        let name = if reading.reference_fraction == 0.0 {
            "empty car".to_string()
        } else {
            format!("car at {:.0} % load", 100.0 * reading.reference_fraction)
        };
        for row in &reading.rows {
            let m = &row.metrics;
            let _ = writeln!(
                out,
                "| {name} | {:.0} % | {:.0} | {} | {:.4} | {:.4} | {:.4} | {:.5} | {:.5} |",
                row.load_percent,
                row.car_body_mass_kg,
                row.car_vertical_hz.map_or("–".into(), hz),
                m.vertical.overall.total,
                m.vertical.weighted.total,
                m.vertical.band.total,
                m.roll.overall.total,
                m.pitch.overall.total
            );
        }
    }
    out.push('\n');
    // The thesis's sec. 5.3.2 direction under each reading.
    for reading in &v.load_readings {
        let values: Vec<f64> = reading
            .rows
            .iter()
            .map(|r| r.metrics.vertical.overall.total)
            .collect();
        let judged = verdict::order(OrderClaim::Decreasing, &values, &v.precision);
        let _ = writeln!(
            out,
            "- Table 4.1 at {:.0} % load: vertical overall rms {} with load (sec. 5.3.2: falls): {}.",
            100.0 * reading.reference_fraction,
            values
                .iter()
                .map(|x| format!("{x:.4}"))
                .collect::<Vec<_>>()
                .join(" / "),
            judged.word()
        );
    }
    out.push('\n');
}

/// The causes known from the model notes and the study, with the model's numbers behind them.
fn write_reasons(out: &mut String, v: &Validation) {
    let Some(run) = v.runs.first() else {
        return;
    };
    let r = run.variant.config.vehicle.tyre.radius_m;
    let f_w = v.settings.design_point().speed_m_per_s / (std::f64::consts::TAU * r);
    let near = run
        .modes
        .iter()
        .min_by(|a, b| {
            (a.natural_frequency_hz - f_w)
                .abs()
                .total_cmp(&(b.natural_frequency_hz - f_w).abs())
        })
        .map_or(String::new(), |m| {
            format!(
                "{} at {:.2} Hz (ζ {:.3})",
                m.label, m.natural_frequency_hz, m.damping_ratio
            )
        });
    let n = &run.nominal.metrics.vertical.weighted;
    let _ = writeln!(
        out,
        "- **Wheel lines at the design point.** With r = {r:.3} m, f_w = {f_w:.2} Hz at 60 km/h; the \
         nearest mode is {near}. The weighted vertical rms there is {:.4} m/s² of which the wheel part \
         {:.4} and the track part {:.4} (they add in mean square). A parameter that moves that mode away \
         from f_w lowers the wheel part, one that moves it towards f_w raises it, whatever the track \
         part does: the rows' notes show the two parts separately.",
        n.total, n.wheel, n.track
    );
    let d = &run.variant.config.damping.model;
    let modal = *d == crate::params::DampingModel::Modal;
    out.push_str(
        "- **Wheel angles.** `wheels.phases` decides how the eight wheels' lines add: the expected \
         value over independent angles, given angles, or all aligned (the `aligned` column, the \
         coherent sum). The bound over all angles is in the notes of the sec. 6.3 bullet 3 rows.\n",
    );
    if modal {
        out.push_str(
            "- **Damping.** The default moves every mode to the ζ of `damping.modal_ratios` \
             (Table 4.3's), so its ζ rows restate the input and the damping parameters of \
             secs. 5.3.7, 5.3.12 and 5.3.16 cannot change any mode's ζ: those rows are not \
             testable under it. The `elements` column, with Table 4.1's dampers as printed, is the \
             one that tests what a damper change does (and its ζ rows how far those dampers are \
             from Table 4.3).\n",
        );
    }
    out.push_str(
        "- **Track spectrum.** Ours is the power law S(n) = S0 (n/n0)^−w on both rails with a \
         left/right coherence (docs/model-notes.md); the thesis used the measured metro track, whose \
         spectrum is not shipped. Orderings of roll and pitch over speed and the 'decreases either \
         way' claims (a nominal design at a peak of the excitation) cannot come out of a smooth \
         spectrum and a linear model.\n\
         - **Roll-pitch coupling.** The car's roll and pitch are practically uncoupled with Table \
         4.2's geometry (docs/study.md, bullet 1): a roll inertia moves the vertical and pitch rms, \
         and a pitch inertia the roll rms, by less than 0.001 %. Claims about those pairs (sec. 6.3 \
         bullet 1's coupling, the 'little change' of secs. 5.3.4, 5.3.9, 5.3.14, the 4.3 % roll of \
         sec. 5.3.10) are therefore not testable here: the thesis's coupling is not reproducible \
         from its own parameters with an input that excites bounce and roll separately.\n\
         - **Weighting.** The thesis squares Hs (eq. 5.11); the `eq. 5.11` column shows what that \
         does to every weighted row (Wk ≈ 0.25 instead of 0.5 below 2 Hz, so the car-body modes count \
         half as much).\n\
         - **Measurement point.** The `x = 7.0 m` column moves the floor point forward, which weights \
         the car pitch more in the vertical rms.\n\n",
    );
}
