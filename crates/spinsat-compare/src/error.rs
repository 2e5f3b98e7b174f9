//! [`CompareError`]: everything the comparison layer refuses, each variant saying what was
//! wrong and where (which input, which sample, which instant).

/// Why a comparison, a metric or an audit could not be computed. Every variant names the
/// input by its role (`model`, `reference`, `free flight`, `a`, `b`, `series`, `grid`, …)
/// and, where it applies, the sample index and time.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    /// The input has no samples.
    #[error("{what}: no samples")]
    Empty {
        /// Role of the input.
        what: String,
    },
    /// The input has too few samples for the operation (a time integral needs two).
    #[error("{what}: {samples} sample(s) span no time; at least two samples are needed")]
    TooShort {
        /// Role of the input.
        what: String,
        /// Number of samples it has.
        samples: usize,
    },
    /// Time does not increase strictly.
    #[error(
        "{what}: sample {index} at t = {t_s} s does not come after the previous one ({previous_s} s); time must increase strictly"
    )]
    NonIncreasingTime {
        /// Role of the input.
        what: String,
        /// 0-based sample index.
        index: usize,
        /// Its time, s.
        t_s: f64,
        /// The previous sample's time, s.
        previous_s: f64,
    },
    /// A value is NaN or infinite.
    #[error("{what}: sample {index} (t = {t_s} s): `{field}` is {value}, not finite")]
    NonFinite {
        /// Role of the input.
        what: String,
        /// 0-based sample index.
        index: usize,
        /// Its time, s (NaN when the time itself is the bad value).
        t_s: f64,
        /// Which field (CSV column name where there is one).
        field: String,
        /// The offending value, as text.
        value: String,
    },
    /// A sample has a different number of bodies or hinges than the first one.
    #[error("{what}: sample {index} (t = {t_s} s) has {found} {item}, sample 0 has {expected}")]
    Inconsistent {
        /// Role of the input.
        what: String,
        /// 0-based sample index.
        index: usize,
        /// Its time, s.
        t_s: f64,
        /// `bodies` or `hinges`.
        item: &'static str,
        /// Count in this sample.
        found: usize,
        /// Count in sample 0.
        expected: usize,
    },
    /// Two inputs share no time span of positive length.
    #[error(
        "{a} spans [{a_start_s}, {a_end_s}] s and {b} spans [{b_start_s}, {b_end_s}] s: they do not overlap over a positive time"
    )]
    NoOverlap {
        /// Role of the first input.
        a: String,
        /// Its first time, s.
        a_start_s: f64,
        /// Its last time, s.
        a_end_s: f64,
        /// Role of the second input.
        b: String,
        /// Its first time, s.
        b_start_s: f64,
        /// Its last time, s.
        b_end_s: f64,
    },
    /// A requested instant lies outside an input's span.
    #[error("{what}: t = {t_s} s lies outside its span [{start_s}, {end_s}] s")]
    OutsideSpan {
        /// Role of the input.
        what: String,
        /// The instant asked for, s.
        t_s: f64,
        /// First time of the input, s.
        start_s: f64,
        /// Last time of the input, s.
        end_s: f64,
    },
    /// The number of bodies does not fit the scenario or the operation.
    #[error("{what}: {found} bodies, {expected} expected ({detail})")]
    BodyCount {
        /// Role of the input.
        what: String,
        /// Bodies expected.
        expected: usize,
        /// Bodies found.
        found: usize,
        /// Why that many are expected.
        detail: String,
    },
    /// The operation needs the hinge columns and the trajectory has none.
    #[error("{what}: the trajectory has no hinge columns (alpha1, alpha1_dot, …)")]
    MissingHinges {
        /// Role of the input.
        what: String,
    },
    /// A quaternion is zero, so the attitude is undefined.
    #[error(
        "{what}: body `{body}` at t = {t_s} s has a zero quaternion; its attitude is undefined"
    )]
    DegenerateQuaternion {
        /// Role of the input.
        what: String,
        /// CSV name of the body (`sat`, `ips1`, …).
        body: String,
        /// Time of the sample, s.
        t_s: f64,
    },
    /// A normalized metric whose reference is identically zero.
    #[error("{what}: the reference is identically zero over the window, so the ratio is undefined")]
    ZeroReference {
        /// Which metric and component.
        what: String,
    },
    /// The case runs a model the operation does not apply to.
    #[error("case `{case}` runs model {found}; {what} needs model {expected}")]
    WrongModel {
        /// The operation.
        what: String,
        /// The case name.
        case: String,
        /// The case's model.
        found: &'static str,
        /// The model the operation needs.
        expected: &'static str,
    },
    /// Any other invalid argument (step sizes, ratios, lengths, …).
    #[error("{what}: {message}")]
    InvalidInput {
        /// Which argument.
        what: String,
        /// What is wrong with it.
        message: String,
    },
    /// A trajectory does not belong to the case it is judged in.
    #[error("{what} does not belong to case `{case}`: {reason}")]
    NotOfCase {
        /// Role or file of the trajectory.
        what: String,
        /// The case.
        case: String,
        /// Which check failed, and how.
        reason: String,
    },
    /// No case, or more than one, of the fixture fits the trajectories.
    #[error(
        "cannot tell which case of {source_name} the trajectories belong to: {detail}; name it with --case"
    )]
    CaseUnknown {
        /// The fixture.
        source_name: String,
        /// The candidates and why each was ruled out, or which ones remain.
        detail: String,
    },
    /// The input holds too little to judge a measure it should be judged on.
    #[error("cannot judge {measure}: {reason}")]
    CannotJudge {
        /// The measure.
        measure: String,
        /// What is missing.
        reason: String,
    },
}
