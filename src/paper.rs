//! The paper's own numbers, and the thresholds of our verdict rules, in one
//! place. Hayashibe & Shimoda give Table I and one ratio (the tacit/PD
//! vertical displacement, "longer with 25 percent"); everything else they
//! state in words, and the rules that turn those words into verdicts are ours
//! (docs/model.md section 5). The paper's numbers appear in the outputs only
//! as the column ours are compared against: nothing is fitted to them here.

/// Table I of the paper: (time s, PD J, tacit J), the energy of the 2-s cycle
/// ending at each time.
pub const TABLE1: [(f64, f64, f64); 7] = [
    (2.0, 30.1, 31.3),
    (10.0, 20.3, 20.0),
    (20.0, 20.0, 18.8),
    (30.0, 20.0, 19.5),
    (40.0, 20.0, 18.4),
    (50.0, 20.0, 18.3),
    (60.0, 20.0, 18.2),
];

/// The times (s) of Table I's columns.
pub fn table1_times() -> Vec<f64> {
    TABLE1.iter().map(|r| r.0).collect()
}

/// The paper's row of Table I at time `t` (s), if it has one.
pub fn table1_at(t: f64) -> Option<(f64, f64, f64)> {
    TABLE1.iter().copied().find(|r| (r.0 - t).abs() < 1e-9)
}

/// The paper's ratio of tacit to PD vertical displacement (claim C7: "the
/// vertical displacement is longer with 25 percent in tacit learning").
pub const DISPLACEMENT_RATIO: f64 = 1.25;

/// The feedback share (the fraction of the torque the feedback terms still
/// supply once learning has settled, docs/fidelity.md) that the authors'
/// journal follow-up of the paper reports with no load at the hand. Nothing
/// is fitted to it: it is compared against, out of sample.
pub const JOURNAL_FEEDBACK_SHARE: f64 = 0.12;

/// The same with a 0.5 kg load at the hand.
pub const JOURNAL_FEEDBACK_SHARE_LOADED: f64 = 0.16;

/// The thresholds of the verdict rules for claims C1-C7. These are ours, not
/// the paper's: the paper states each claim in words ("falls short", "much
/// smaller", "more aligned"), and a rule needs a number. Each is printed with
/// the rule it belongs to in `claims.md`.
pub mod thresholds {
    /// C1: PD is "short" when its vertical excursion is below this fraction
    /// of the target's.
    pub const C1_SHORT_FRACTION: f64 = 0.95;
    /// C2: tacit's last-cycle RMS error must be at most this fraction of its
    /// first cycle's...
    pub const C2_FALL_FRACTION: f64 = 0.5;
    /// ... and at most this fraction of PD's last-cycle RMS error.
    pub const C2_BELOW_PD_FRACTION: f64 = 0.9;
    /// C4: "more aligned" means a tacit ratio at most this fraction of PD's.
    pub const C4_MARGIN: f64 = 0.9;
    /// C5: "much smaller" means a tacit/PD peak-to-peak ratio at most this.
    pub const C5_MUCH_SMALLER: f64 = 0.5;
    /// C6: the window (end time, s) after the start-up transient from which
    /// the energy trend is read (Table I's second column).
    pub const C6_FROM_S: f64 = 10.0;
    /// C6: tacit's energy must fall by at least this fraction from
    /// [`C6_FROM_S`] to the last window (the paper's fall is 9 %)...
    pub const C6_MIN_FALL: f64 = 0.02;
    /// ... while PD's changes by at most this fraction (the paper's, 1.5 %).
    pub const C6_PD_FLAT: f64 = 0.02;
    /// C7: replicated within this of [`super::DISPLACEMENT_RATIO`].
    pub const C7_TOLERANCE: f64 = 0.05;
    /// Table I is replicated when every one of its 14 cells is within this
    /// fraction of the paper's: the "within" of the fidelity study's
    /// compatibility map (docs/fidelity.md), where a cell within 5 % counts
    /// as matching.
    pub const TABLE1_CELL_WITHIN: f64 = 0.05;
    /// Table I is partly replicated when the RMS of its cells' relative
    /// residuals is at most this: the fidelity objective's unit of Table I
    /// error, the RMS that costs as much as one missed claim
    /// (docs/fidelity.md).
    pub const TABLE1_PARTLY_RMS: f64 = 0.10;
    /// C9 (the abstract's "optimality"): replicated when the learner's
    /// last-cycle energy is within this fraction above the least energy
    /// the search found at its tracking error (docs/extended.md, section
    /// 9). The bound is an upper estimate, so a learner within it may still
    /// be further from the true least energy.
    pub const C9_WITHIN: f64 = 0.10;
}
