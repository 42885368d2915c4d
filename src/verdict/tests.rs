//! The rules on constructed cases: each kind of claim that must not pass (a wrong sign, a change
//! too small to show, an axis the parameter does not reach, a damper or ζ under modal damping, a
//! calibrated value) comes out differs, not testable or calibrated.

use super::*;
use crate::thesis::{ChangeClaim, ChangeDirection, DesignClaim, Direction, OrderClaim};
use ChangeClaim::*;

/// The thesis's reading precision as the data file gives it (12.1 % against 11 %).
fn p() -> Precision {
    Precision::of(ThesisResults::embedded()).expect("the data file restates two reductions")
}

fn claim(kind: ChangeClaim, value: Option<f64>) -> DesignClaim {
    DesignClaim {
        axes: vec![Axis::Roll],
        measures: vec![crate::study::Measure::Overall],
        levels: vec![80],
        claim: kind,
        value,
        other_level: None,
        other_axis: None,
        other_measure: None,
        direction: None,
    }
}

fn larger_than(direction: ChangeDirection) -> DesignClaim {
    DesignClaim {
        other_level: Some(120),
        direction: Some(direction),
        ..claim(LargerThan, None)
    }
}

#[test]
fn the_reading_precision_is_the_thesis_s_own_largest_restatement_gap() {
    // 12.1 % (sec. 5.4) and 11 % (sec. 6.3 bullet 11) for the same bar.
    assert!((p().percent_points - 1.1).abs() < 1e-9, "{:?}", p());
    // Without a restatement the precision is unknown: an error, not a default.
    let mut thesis = ThesisResults::embedded().clone();
    for r in &mut thesis.optimal_set.reductions {
        r.restated = None;
    }
    assert!(Precision::of(&thesis).is_err());
}

#[test]
fn a_stated_percentage_needs_its_sign_its_size_and_a_visible_change() {
    let p = p();
    assert_eq!(percent(-17.8, -17.0, &p), Verdict::Agrees); // 0.8 pp
    assert_eq!(percent(-7.9, -6.0, &p), Verdict::SignOnly); // 1.9 pp: 32 % off
    assert_eq!(percent(9.2, 37.0, &p), Verdict::SignOnly);
    // A wrong sign.
    assert_eq!(percent(32.0, -33.0, &p), Verdict::Differs);
    // Too small to be the change the thesis read off its chart, even with the right sign.
    assert_eq!(percent(-0.2, -2.0, &p), Verdict::Differs);
}

#[test]
fn bounds_need_a_visible_change_the_right_way() {
    let p = p();
    assert_eq!(
        change(&claim(UpTo, Some(-3.0)), -2.2, None, &p),
        Verdict::Agrees
    );
    assert_eq!(
        change(&claim(UpTo, Some(5.0)), 9.0, None, &p),
        Verdict::SignOnly
    );
    // "Up to +5 %" claims an increase: none, or a fall, is not it.
    assert_eq!(
        change(&claim(UpTo, Some(5.0)), 0.0, None, &p),
        Verdict::Differs
    );
    assert_eq!(
        change(&claim(UpTo, Some(5.0)), -4.0, None, &p),
        Verdict::Differs
    );
    assert_eq!(
        change(&claim(MoreThan, Some(-10.0)), -12.0, None, &p),
        Verdict::Agrees
    );
    assert_eq!(
        change(&claim(MoreThan, Some(-10.0)), -3.9, None, &p),
        Verdict::SignOnly
    );
    assert_eq!(
        change(&claim(MoreThan, Some(5.0)), 0.1, None, &p),
        Verdict::Differs
    );
}

#[test]
fn directions_small_and_affected_by() {
    let p = p();
    assert_eq!(
        change(&claim(Decrease, None), -1.5, None, &p),
        Verdict::Agrees
    );
    // Wrong sign, and right sign but below the minimum effect.
    assert_eq!(
        change(&claim(Decrease, None), 1.3, None, &p),
        Verdict::Differs
    );
    assert_eq!(
        change(&claim(Increase, None), 0.4, None, &p),
        Verdict::Differs
    );
    assert_eq!(change(&claim(Small, None), -2.9, None, &p), Verdict::Agrees);
    assert_eq!(change(&claim(Small, None), 3.3, None, &p), Verdict::Differs);
    assert_eq!(
        change(&claim(Changes, None), -1.2, None, &p),
        Verdict::Agrees
    );
    assert_eq!(
        change(&claim(Changes, None), 0.3, None, &p),
        Verdict::Differs
    );
}

#[test]
fn larger_than_is_judged_in_its_direction_with_a_minimum_effect() {
    let p = p();
    let decrease = larger_than(ChangeDirection::Decrease);
    // Sec. 5.3.9 (roll falls more at 80 %): +10.3 % at 80 % against -6.2 % at 120 % is a rise,
    // however large.
    assert_eq!(change(&decrease, 10.3, Some(-6.2), &p), Verdict::Differs);
    // Sec. 5.3.7 (roll falls more than vertical): +1.3 % against +0.4 %.
    assert_eq!(change(&decrease, 1.3, Some(0.4), &p), Verdict::Differs);
    assert_eq!(change(&decrease, -8.0, Some(-3.0), &p), Verdict::Agrees);
    // Falls, but not more than the other by what the thesis could see.
    assert_eq!(change(&decrease, -3.5, Some(-3.0), &p), Verdict::SignOnly);
    // A rise at the other level: the fall here is the larger one.
    assert_eq!(change(&decrease, -2.0, Some(1.0), &p), Verdict::Agrees);
    let increase = larger_than(ChangeDirection::Increase);
    assert_eq!(change(&increase, -8.0, Some(-1.0), &p), Verdict::Differs);
    let either = larger_than(ChangeDirection::Either);
    assert_eq!(change(&either, -16.4, Some(-12.9), &p), Verdict::Agrees);
    assert_eq!(change(&either, 0.7, Some(0.5), &p), Verdict::Differs);
    // No counterpart to compare with.
    assert_eq!(change(&decrease, -8.0, None, &p), Verdict::NotAvailable);
}

#[test]
fn orders_need_each_step_visible() {
    let p = p();
    assert_eq!(order(OrderClaim::Higher, &[1.1, 1.0], &p), Verdict::Agrees);
    assert_eq!(
        order(OrderClaim::Higher, &[1.005, 1.0], &p),
        Verdict::Differs
    );
    assert_eq!(order(OrderClaim::Higher, &[0.9, 1.0], &p), Verdict::Differs);
    assert_eq!(
        order(OrderClaim::Decreasing, &[3.0, 2.0, 1.0], &p),
        Verdict::Agrees
    );
    assert_eq!(
        order(OrderClaim::Increasing, &[1.0, 2.0, 1.5], &p),
        Verdict::Differs
    );
    assert_eq!(
        order(OrderClaim::Small, &[1.02, 0.99, 1.0], &p),
        Verdict::Agrees
    );
    assert_eq!(order(OrderClaim::Small, &[1.04, 1.0], &p), Verdict::Differs);
    assert_eq!(order(OrderClaim::Small, &[1.0], &p), Verdict::NotAvailable);
}

#[test]
fn frequencies_within_the_half_bandwidth_of_the_thesis_s_resonance() {
    // Car roll, ζ 0.06: 1.05 ± 0.063 Hz.
    assert_eq!(frequency(1.015, 1.05, 0.06), Verdict::Agrees);
    assert_eq!(frequency(0.98, 1.05, 0.06), Verdict::Differs);
    // The lightly damped lateral pair, ζ 0.01: 1.55 ± 0.0155 Hz.
    assert_eq!(frequency(1.509, 1.55, 0.01), Verdict::Differs);
    assert_eq!(wheel_frequency(5.895, 6.0, 0.5), Verdict::Agrees);
    assert_eq!(wheel_frequency(4.421, 4.5, 0.05), Verdict::Differs);
    assert_eq!(damping_ratio(0.0488, 0.06), Verdict::Differs);
    assert_eq!(damping_ratio(0.0122, 0.01), Verdict::Agrees);
    assert_eq!(magnitude(0.384, 0.38, 0.005), Verdict::Agrees);
    assert_eq!(magnitude(0.3365, 0.38, 0.005), Verdict::Differs);
    assert_eq!(eccentricity(0.0146, 0.0150), Verdict::Agrees);
    assert_eq!(eccentricity(0.0110, 0.0150), Verdict::Differs);
}

#[test]
fn a_reduction_is_judged_on_its_size_only() {
    let p = p();
    assert_eq!(reduction(12.5, 12.1, &p), Verdict::Agrees);
    // Positive, as the selection makes it, but three times the thesis's: not "sign only".
    assert_eq!(reduction(37.8, 12.1, &p), Verdict::Differs);
    assert_eq!(reduction(-2.0, 9.6, &p), Verdict::Differs);
}

#[test]
fn an_axis_the_parameter_does_not_reach_is_not_testable() {
    let p = p();
    let small = claim(Small, None);
    // Car roll inertia read on pitch: "little change" would agree by construction.
    let j = Judgement::of(
        design_basis(
            Parameter::CarRollInertia,
            Axis::Pitch,
            DampingModel::Modal,
            2.4e-7,
        ),
        || change(&small, 0.0, None, &p),
    );
    assert_eq!(j.verdict, Verdict::NotTestable);
    assert!(j.why.is_some_and(|w| w.contains("does not couple")));
    // Nor can it refute a claimed change (sec. 5.3.4's "up to 5 %" weighted vertical).
    let up_to = claim(UpTo, Some(5.0));
    let j = Judgement::of(
        design_basis(
            Parameter::CarRollInertia,
            Axis::Vertical,
            DampingModel::Elements,
            7e-5,
        ),
        || change(&up_to, 0.0, None, &p),
    );
    assert_eq!(j.verdict, Verdict::NotTestable);
    // Its own axis is tested, and so is a cross axis that does move (the plane claim is
    // checked, not assumed).
    for (axis, largest) in [(Axis::Roll, 40.0), (Axis::Pitch, 0.5)] {
        let j = Judgement::of(
            design_basis(
                Parameter::CarRollInertia,
                axis,
                DampingModel::Modal,
                largest,
            ),
            || change(&small, 0.0, None, &p),
        );
        assert_eq!(j.verdict, Verdict::Agrees, "{axis:?}");
    }
    // A mass reaches every axis, however little it moves one.
    assert_eq!(
        design_basis(Parameter::CarMass, Axis::Roll, DampingModel::Modal, 1e-6),
        Basis::Independent
    );
}

#[test]
fn dampers_and_damping_ratios_under_modal_damping_are_not_testable() {
    let basis = design_basis(
        Parameter::RubberMountDamping,
        Axis::Roll,
        DampingModel::Modal,
        0.015,
    );
    let j = Judgement::of(basis, || Verdict::Differs);
    assert_eq!(j.verdict, Verdict::NotTestable);
    assert_eq!(
        design_basis(
            Parameter::RubberMountDamping,
            Axis::Roll,
            DampingModel::Elements,
            0.05
        ),
        Basis::Independent
    );
    assert!(matches!(
        recommendation_basis(Parameter::TyreDamping, DampingModel::Modal),
        Basis::NotTestable(_)
    ));
    assert_eq!(
        recommendation_basis(Parameter::TyreStiffness, DampingModel::Modal),
        Basis::Independent
    );
    // ζ = Table 4.3's by construction: an agreement that proves nothing.
    let j = Judgement::of(
        mode_basis(
            Family::CarVertical,
            ModeQuantity::DampingRatio,
            DampingModel::Modal,
        ),
        || damping_ratio(0.05, 0.05),
    );
    assert_eq!(j.verdict, Verdict::NotTestable);
    let j = Judgement::of(
        mode_basis(
            Family::CarVertical,
            ModeQuantity::DampingRatio,
            DampingModel::Elements,
        ),
        || damping_ratio(0.0169, 0.05),
    );
    assert_eq!(j.verdict, Verdict::Differs);
}

#[test]
fn a_calibrated_value_is_counted_apart() {
    for family in [Family::CarBogieLateral, Family::AxleLateral] {
        let j = Judgement::of(
            mode_basis(family, ModeQuantity::Frequency, DampingModel::Modal),
            || frequency(1.55, 1.55, 0.01),
        );
        assert_eq!(j.verdict, Verdict::Calibrated, "{family:?}");
        assert!(j.why.is_some());
    }
    let j = Judgement::of(
        mode_basis(
            Family::CarVertical,
            ModeQuantity::Frequency,
            DampingModel::Modal,
        ),
        || frequency(2.329, 2.33, 0.05),
    );
    assert_eq!(j.verdict, Verdict::Agrees);
}

#[test]
fn recommendations() {
    assert_eq!(recommended(Direction::Lower, 0.8), Verdict::Agrees);
    assert_eq!(recommended(Direction::Lower, 1.2), Verdict::Differs);
    assert_eq!(
        recommended(Direction::AwayFromNominal, 1.0),
        Verdict::Differs
    );
}

#[test]
fn a_claim_of_several_rows_agrees_only_when_every_tested_row_does() {
    use Verdict::*;
    assert_eq!(Verdict::overall([Agrees, NotTestable, Agrees]), Agrees);
    assert_eq!(Verdict::overall([Agrees, Differs, Agrees]), Differs);
    assert_eq!(Verdict::overall([Agrees, SignOnly]), SignOnly);
    // Nothing tested: never "agrees".
    assert_eq!(Verdict::overall([NotTestable, NotTestable]), NotTestable);
    assert_eq!(Verdict::overall([Calibrated]), Calibrated);
    assert_eq!(Verdict::overall([NotAvailable]), NotAvailable);
    assert_eq!(Verdict::overall([]), NotAvailable);
}

#[test]
fn a_peak_agrees_within_the_printed_digit_and_half_a_grid_step() {
    // "2.3" is 2.3 ± 0.05 Hz, and our peak sits within 0.005 Hz of the curve's maximum.
    assert_eq!(peak_frequency(Some(2.354), 2.3, 0.05), Verdict::Agrees);
    assert_eq!(peak_frequency(Some(2.246), 2.3, 0.05), Verdict::Agrees);
    assert_eq!(peak_frequency(Some(2.36), 2.3, 0.05), Verdict::Differs);
    // "6" is read to half a hertz.
    assert_eq!(peak_frequency(Some(5.6), 6.0, 0.5), Verdict::Agrees);
    assert_eq!(peak_frequency(Some(6.51), 6.0, 0.5), Verdict::Differs);
    // No peak of that curve at all.
    assert_eq!(peak_frequency(None, 6.0, 0.5), Verdict::Differs);
}

#[test]
fn a_mode_shift_needs_every_mode_to_move_that_way() {
    use crate::thesis::ShiftClaim;
    let m = |change: f64| ModeChange {
        change,
        printed: FREQUENCY_PRINTED_HZ,
        same_within: 0.1,
    };
    assert_eq!(
        mode_shift(ShiftClaim::Increase, &[m(0.2), m(0.01)]),
        Verdict::Agrees
    );
    // One mode unchanged: the direction right, not for all.
    assert_eq!(
        mode_shift(ShiftClaim::Increase, &[m(0.2), m(0.001)]),
        Verdict::SignOnly
    );
    // One mode the other way, or none at all that way: wrong.
    assert_eq!(
        mode_shift(ShiftClaim::Increase, &[m(0.2), m(-0.01)]),
        Verdict::Differs
    );
    assert_eq!(
        mode_shift(ShiftClaim::Decrease, &[m(0.2), m(0.3)]),
        Verdict::Differs
    );
    assert_eq!(
        mode_shift(ShiftClaim::Changes, &[m(0.2), m(-0.01)]),
        Verdict::Agrees
    );
    assert_eq!(
        mode_shift(ShiftClaim::Changes, &[m(0.2), m(0.0)]),
        Verdict::Differs
    );
    assert_eq!(
        mode_shift(ShiftClaim::Small, &[m(0.05), m(-0.09)]),
        Verdict::Agrees
    );
    assert_eq!(
        mode_shift(ShiftClaim::Small, &[m(0.05), m(0.2)]),
        Verdict::Differs
    );
    assert_eq!(mode_shift(ShiftClaim::Small, &[]), Verdict::NotAvailable);
}

#[test]
fn damping_ratios_under_modal_damping_shift_nothing_testable() {
    use crate::thesis::ShiftQuantity;
    let modal = DampingModel::Modal;
    let zeta = shift_basis(ShiftQuantity::DampingRatio, modal);
    assert!(matches!(zeta, Basis::NotTestable(_)));
    // A frequency is the model's own under either damping; ζ is under element damping.
    assert_eq!(
        shift_basis(ShiftQuantity::Natural, modal),
        Basis::Independent
    );
    assert_eq!(
        shift_basis(ShiftQuantity::DampingRatio, DampingModel::Elements),
        Basis::Independent
    );
}
