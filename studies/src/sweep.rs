//! The sweep engine: one profile key over a list of values, each value a
//! case of the model's declared study, the cases in parallel on worker
//! threads; then the study's table, `sweep.csv` (one column per scored
//! quantity) and the figure `sweep.png` / `sweep.svg`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use motion_profiles::Profile;
use motion_profiles::profile::{ParamValue, from_text, resolve_key, with_param};

use crate::plot::{Figure, Written};
use crate::study::{Case, Result, Study, StudyError, invalid};

/// At most this many cases in one sweep.
pub const MAX_CASES: usize = 10_000;

/// A parsed `--param KEY=…`: the profile's full key and the values.
#[derive(Clone, Debug)]
pub struct Param {
    /// The key as given.
    pub given: String,
    /// The profile's full dotted key.
    pub key: String,
    /// The values, in order.
    pub values: Vec<ParamValue>,
}

/// Parses `KEY=START:STOP:STEP` (inclusive) or `KEY=V1,V2,…` against the
/// profile: the key may be short (`attack_angle_deg`) where only one key of
/// the profile ends so; a key holding a name takes names (`launch.shape=
/// rectangular,haversine`).
pub fn parse(spec: &str, profile: &Profile) -> Result<Param> {
    let Some((given, vals)) = spec.split_once('=') else {
        invalid!("--param {spec}: expected KEY=START:STOP:STEP or KEY=V1,V2");
    };
    let num = |s: &str| -> Result<f64> {
        let v: f64 = match s.trim().parse() {
            Ok(v) => v,
            Err(_) => invalid!("--param {spec}: {s:?} is not a number"),
        };
        if !v.is_finite() {
            invalid!("--param {spec}: {s} is not finite");
        }
        Ok(v)
    };
    let (key, text) = resolve_key(&profile.source, &profile.text, given.trim(), vals)?;
    let values: Vec<ParamValue> = if text {
        vals.split(',')
            .map(|s| ParamValue::Text(s.trim().to_string()))
            .collect()
    } else if let [a, b, c] = vals.split(':').collect::<Vec<_>>()[..] {
        let (a, b, c) = (num(a)?, num(b)?, num(c)?);
        if c <= 0.0 || b < a {
            invalid!("--param {spec}: need START ≤ STOP and STEP > 0");
        }
        let n = ((b - a) / c + 1e-9).floor() as usize + 1;
        if n > MAX_CASES {
            invalid!("--param {spec}: {n} cases (at most 10 000)");
        }
        (0..n)
            .map(|i| ParamValue::Number(a + i as f64 * c))
            .collect()
    } else {
        vals.split(',')
            .map(|s| num(s).map(ParamValue::Number))
            .collect::<Result<Vec<_>>>()?
    };
    if values.is_empty() || values.len() > MAX_CASES {
        invalid!("--param {spec}: {} values", values.len());
    }
    Ok(Param {
        given: given.trim().to_string(),
        key,
        values,
    })
}

/// The profile of one case: `profile` with `key` set to `value`, loaded
/// and validated as any profile.
pub fn case_profile(profile: &Profile, key: &str, value: &ParamValue) -> Result<Profile> {
    let edited = with_param(&profile.source, &profile.text, key, value)?;
    Ok(from_text(
        &format!("{} with {key} = {value}", profile.source),
        &edited,
    )?)
}

/// The profile with `KEY=VALUE` set (a sweep's fixed setting, e.g. the
/// WW-4's `isolation.mode=active` while its gains are swept).
pub fn with_set(profile: &Profile, spec: &str) -> Result<Profile> {
    let p = parse(spec, profile)?;
    if p.values.len() != 1 {
        invalid!("--set {spec}: one value (KEY=VALUE); sweep several with --param");
    }
    case_profile(profile, &p.key, &p.values[0])
}

/// Runs every case on `jobs` threads; `progress` hears (cases done, cases).
/// Every case's profile is built and checked before any case runs, so a
/// value out of range fails at once.
pub fn run(
    profile: &Profile,
    study: &dyn Study,
    param: &Param,
    jobs: usize,
    progress: driver::Progress<'_>,
) -> Result<Vec<Case>> {
    let profiles: Vec<Profile> = param
        .values
        .iter()
        .map(|v| case_profile(profile, &param.key, v))
        .collect::<Result<_>>()?;
    for p in &profiles {
        study.check(p)?;
    }
    let n = profiles.len();
    let jobs = jobs.clamp(1, n);
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Vec<f64>>>>> = Mutex::new((0..n).map(|_| None).collect());
    progress(0, n as u64);
    std::thread::scope(|sc| {
        for _ in 0..jobs {
            sc.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= n {
                        break;
                    }
                    let r = study.run(&profiles[i]);
                    if let Ok(mut s) = results.lock() {
                        s[i] = Some(r);
                    }
                    let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                    progress(d as u64, n as u64);
                }
            });
        }
    });
    let results = results
        .into_inner()
        .map_err(|_| StudyError::Invalid("a case's thread panicked".into()))?;
    results
        .into_iter()
        .zip(param.values.iter().zip(&profiles))
        .map(|(r, (value, p))| {
            let scores = match r {
                Some(r) => r?,
                None => invalid!("the case {} = {value} did not run", param.key),
            };
            Ok(Case {
                value: value.clone(),
                scores,
                paper: study.paper(p),
            })
        })
        .collect()
}

/// The CSV: the key, then one column per quantity; one row per case.
pub fn csv(study: &dyn Study, key: &str, cases: &[Case]) -> String {
    let mut s = key.to_string();
    for q in study.quantities() {
        let _ = write!(s, ",{}", q.key);
    }
    s.push('\n');
    for c in cases {
        let _ = write!(s, "{}", c.value);
        for v in &c.scores {
            let _ = write!(s, ",{v}");
        }
        s.push('\n');
    }
    s
}

/// What [`write`] made.
#[derive(Debug)]
pub struct Outputs {
    /// `DIR/sweep.csv`.
    pub csv: PathBuf,
    /// `DIR/sweep.png` and `.svg`.
    pub figure: Written,
}

/// Writes `DIR/sweep.csv` and the figure `DIR/sweep.{png,svg}`.
pub fn write(
    dir: &Path,
    study: &dyn Study,
    param: &Param,
    spec: &str,
    cases: &[Case],
) -> Result<Outputs> {
    let io = |what: String| move |source| StudyError::Io { what, source };
    std::fs::create_dir_all(dir).map_err(io(format!("--out {}", dir.display())))?;
    let csv_path = dir.join("sweep.csv");
    std::fs::write(&csv_path, csv(study, &param.key, cases))
        .map_err(io(format!("writing {}", csv_path.display())))?;
    let panels = study.panels(&param.key, cases);
    let figure = Figure {
        title: format!("launchsim sweep ({}): {spec}", study.model()),
        columns: panels.len().min(2),
        panels,
        panel_px: (560, 380),
    };
    let figure = figure.write(&dir.join("sweep"))?;
    Ok(Outputs {
        csv: csv_path,
        figure,
    })
}
