//! What a model declares for its sweeps: what one case is, the quantities
//! it scores (names and units), and the paper's values where a paper has
//! them. Any numeric (or named-choice) key of the profile may be varied.

use std::fmt::Write as _;

use motion_profiles::Profile;
use motion_profiles::profile::ParamValue;

use crate::plot::{GREY, PALETTE, Panel, Series};

/// A study could not run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A bad option or a case that cannot be run, saying why.
    #[error("{0}")]
    Invalid(String),
    /// A profile (a swept value out of its range, an unknown key).
    #[error(transparent)]
    Profile(#[from] motion_profiles::ProfileError),
    /// The model could not be built.
    #[error(transparent)]
    Build(#[from] motion_profiles::BuildError),
    /// A run of the executive.
    #[error(transparent)]
    Driver(#[from] driver::Error),
    /// A recording.
    #[error(transparent)]
    Read(#[from] recordings::reader::ReadError),
    /// A figure.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A file could not be written.
    #[error("{what}: {source}")]
    Io {
        /// What was being written.
        what: String,
        /// The OS error.
        source: std::io::Error,
    },
}

/// `Result` of the studies.
pub type Result<T, E = StudyError> = std::result::Result<T, E>;

/// Returns a [`StudyError::Invalid`] made of a `format!` string.
macro_rules! invalid {
    ($($t:tt)*) => {
        return Err($crate::study::StudyError::Invalid(format!($($t)*)))
    };
}
pub(crate) use invalid;

/// One scored quantity.
#[derive(Clone, Debug)]
pub struct Quantity {
    /// Column name, unit included (`launcher_drop_rad`).
    pub key: String,
    /// What it is, for people (`launcher drop φ2`).
    pub label: String,
    /// Unit (`rad`, `m/s²`).
    pub unit: &'static str,
}

impl Quantity {
    /// A quantity.
    pub fn new(key: impl Into<String>, label: impl Into<String>, unit: &'static str) -> Self {
        Self {
            key: key.into(),
            label: label.into(),
            unit,
        }
    }
}

/// One case of a sweep: the value, the scores (one per quantity, NaN where
/// not measured) and the paper's values for the same quantities (NaN where
/// the paper has none), if the paper covers this case.
#[derive(Clone, Debug)]
pub struct Case {
    /// The swept key's value.
    pub value: ParamValue,
    /// One per [`Study::quantities`].
    pub scores: Vec<f64>,
    /// The paper's, where it has this case.
    pub paper: Option<Vec<f64>>,
}

/// Options of a study that are not profile keys.
#[derive(Clone, Debug)]
pub struct StudyOptions {
    /// Shots per case, where a case fires several (`None`: the study's default).
    pub shots: Option<usize>,
    /// Fly the rounds (where a model has flights); `false` is
    /// `--no-flight`, which a model without flights refuses.
    pub flights: bool,
}

impl Default for StudyOptions {
    /// The study's own shots, rounds flown.
    fn default() -> Self {
        Self {
            shots: None,
            flights: true,
        }
    }
}

/// What a model declares for sweeps.
pub trait Study: Sync {
    /// The model it belongs to.
    fn model(&self) -> &'static str;

    /// What one case is (`a salvo of 5 shots at the profile's delay`).
    fn describe(&self) -> String;

    /// The scored quantities, in the order of [`Case::scores`].
    fn quantities(&self) -> &[Quantity];

    /// Refuses a case's profile that the study cannot run (cheap: run for
    /// every case before any case starts).
    fn check(&self, _profile: &Profile) -> Result<()> {
        Ok(())
    }

    /// Runs one case: the scores, one per quantity.
    fn run(&self, profile: &Profile) -> Result<Vec<f64>>;

    /// The paper's values for this case's profile, NaN where it has none.
    fn paper(&self, _profile: &Profile) -> Option<Vec<f64>> {
        None
    }

    /// The table printed for a sweep of `key`.
    fn table(&self, key: &str, cases: &[Case]) -> String {
        generic_table(self.quantities(), key, cases)
    }

    /// The panels of the sweep's figure.
    fn panels(&self, key: &str, cases: &[Case]) -> Vec<Panel> {
        generic_panels(self.quantities(), key, cases)
    }
}

/// The axis label of a swept profile key: the key with its unit, read off
/// the key's suffix (the profiles name every unit: `delay_s`,
/// `attack_angle_deg`, `amplitude_n_m`); a key without one (a name such as
/// `launch.shape`) stands alone.
pub fn key_label(key: &str) -> String {
    const UNITS: [(&str, &str); 14] = [
        ("_n_s_per_m", "N·s/m"),
        ("_n_per_m", "N/m"),
        ("_n_m", "N·m"),
        ("_kg_m2", "kg·m²"),
        ("_m2", "m²"),
        ("_m3", "m³"),
        ("_deg", "°"),
        ("_rad", "rad"),
        ("_kg", "kg"),
        ("_ns", "ns"),
        ("_hz", "Hz"),
        ("_pa", "Pa"),
        ("_s", "s"),
        ("_m", "m"),
    ];
    let last = key.rsplit('.').next().unwrap_or(key);
    match UNITS.iter().find(|(suffix, _)| last.ends_with(suffix)) {
        Some((_, unit)) => format!("{key} [{unit}]"),
        None => key.to_string(),
    }
}

/// A number with four significant digits, as wide as `w`.
pub fn sig(v: f64, w: usize) -> String {
    if !v.is_finite() {
        return format!("{:>w$}", if v.is_nan() { "—" } else { "inf" });
    }
    let a = v.abs();
    let s = if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else {
        let decimals = if a == 0.0 {
            3
        } else {
            (3 - a.log10().floor() as i32).clamp(0, 6) as usize
        };
        format!("{v:.decimals$}")
    };
    format!("{s:>w$}")
}

/// A value of the swept key as the table shows it.
pub fn shown(v: &ParamValue, w: usize) -> String {
    match v {
        ParamValue::Number(x) => format!("{x:>w$.4}"),
        ParamValue::Text(t) => format!("{t:>w$}"),
    }
}

/// One column per quantity; the paper's row beneath a case it covers.
pub fn generic_table(q: &[Quantity], key: &str, cases: &[Case]) -> String {
    let widths: Vec<usize> = q
        .iter()
        .map(|q| (q.label.chars().count() + q.unit.chars().count() + 3).max(10))
        .collect();
    let kw = key.chars().count().max(12);
    let mut t = format!("{key:>kw$}");
    for (q, w) in q.iter().zip(&widths) {
        let head = format!("{} [{}]", q.label, q.unit);
        let _ = write!(t, " | {head:>w$}");
    }
    t.push('\n');
    for c in cases {
        t.push_str(&shown(&c.value, kw));
        for (v, w) in c.scores.iter().zip(&widths) {
            let _ = write!(t, " | {}", sig(*v, *w));
        }
        t.push('\n');
        if let Some(p) = &c.paper {
            let _ = write!(t, "{:>kw$}", "paper");
            for (v, w) in p.iter().zip(&widths) {
                let _ = write!(t, " | {}", sig(*v, *w));
            }
            t.push('\n');
        }
    }
    t
}

/// The x positions of the cases (the value, or the index of a choice) and
/// the names of the choices.
pub fn abscissae(cases: &[Case]) -> (Vec<f64>, Option<Vec<String>>) {
    if cases
        .iter()
        .all(|c| matches!(c.value, ParamValue::Number(_)))
    {
        let x = cases
            .iter()
            .map(|c| match c.value {
                ParamValue::Number(v) => v,
                ParamValue::Text(_) => f64::NAN,
            })
            .collect();
        (x, None)
    } else {
        (
            (0..cases.len()).map(|i| i as f64).collect(),
            Some(cases.iter().map(|c| c.value.to_string()).collect()),
        )
    }
}

/// One panel per quantity: ours as a line through the cases, the paper's
/// as crosses where it has them.
pub fn generic_panels(q: &[Quantity], key: &str, cases: &[Case]) -> Vec<Panel> {
    let (x, names) = abscissae(cases);
    q.iter()
        .enumerate()
        .map(|(i, q)| {
            let y: Vec<f64> = cases.iter().map(|c| c.scores[i]).collect();
            let mut series = vec![if names.is_some() {
                Series::points("launchsim", x.clone(), y, PALETTE[0])
            } else {
                Series::line("launchsim", x.clone(), y, PALETTE[0])
            }];
            let paper: Vec<(f64, f64)> = cases
                .iter()
                .zip(&x)
                .filter_map(|(c, &x)| c.paper.as_ref().map(|p| (x, p[i])))
                .filter(|(_, y)| y.is_finite())
                .collect();
            if !paper.is_empty() {
                series.push(Series::crosses(
                    "paper",
                    paper.iter().map(|p| p.0).collect(),
                    paper.iter().map(|p| p.1).collect(),
                    GREY,
                ));
            }
            Panel {
                title: q.label.clone(),
                x_label: key_label(key),
                y_label: format!("{} [{}]", q.key, q.unit),
                series,
                hlines: Vec::new(),
                x_names: names.clone(),
            }
        })
        .collect()
}

/// Mean and standard deviation of `x` (`sample`: over n − 1).
pub fn mean_sd(x: &[f64], sample: bool) -> (f64, f64) {
    if x.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let d = if sample { (n - 1.0).max(1.0) } else { n };
    (
        m,
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / d).sqrt(),
    )
}

/// The value of largest magnitude (its sign kept), 0 for none.
pub fn extreme(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m: f64, x| if x.abs() > m.abs() { x } else { m })
}
