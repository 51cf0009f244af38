//! Loading and validating profiles (TOML, `deny_unknown_fields`).
//!
//! A profile is named either by a bundled name (`mfu`) or by a path. Every
//! error names the file, the key and what was wrong.

use rt_core::cueing::validate::show;
use serde::Deserialize;
use thiserror::Error;

use crate::mfu::MfuProfile;

/// A profile could not be loaded.
#[derive(Debug, Error)]
pub enum ProfileError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// File.
        file: String,
        /// OS error.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown or missing key, a wrong type.
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        /// File.
        file: String,
        /// 1-based line of the offending key or table.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was wrong, naming the key.
        message: String,
    },
    /// A value is out of range or not finite.
    #[error("{file}: `{key}` = {value}: {why}")]
    Invalid {
        /// File.
        file: String,
        /// Dotted key path (`vehicle.body_mass_kg`).
        key: String,
        /// The value as given.
        value: String,
        /// What is allowed.
        why: String,
    },
    /// A platform profile's numbers do not make a usable platform.
    #[error("{file}: `{key}`: {message}")]
    Platform {
        /// File.
        file: String,
        /// Dotted key.
        key: String,
        /// What is wrong, with the values.
        message: String,
    },
    /// The `model` key names no known model.
    #[error("{file}: `model` = \"{model}\": unknown model (known: mfu, bm21)")]
    UnknownModel {
        /// File.
        file: String,
        /// The name given.
        model: String,
    },
}

/// The bundled profiles: (name, TOML text). `mfu` is the default.
pub const BUNDLED: &[(&str, &str)] = &[
    ("mfu", include_str!("../profiles/mfu.toml")),
    ("bm21", include_str!("../profiles/bm21.toml")),
];

/// The name of the default profile.
pub const DEFAULT_PROFILE: &str = "mfu";

/// `[sim]`: executive settings.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimSettings {
    /// Tick length, ns (integer: sim time is tick · dt_ns).
    pub dt_ns: u64,
}

/// The model a profile describes, with its parameters.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // one per loaded profile
pub enum ModelProfile {
    /// Seed 002's mobile firing unit.
    Mfu(MfuProfile),
    /// Seeds 000/001's BM-21.
    Bm21(crate::bm21::profile::Bm21Profile),
}

/// A loaded, validated profile.
#[derive(Clone, Debug)]
pub struct Profile {
    /// Bundled name or the path it was loaded from.
    pub source: String,
    /// The TOML text as loaded (for recordings).
    pub text: String,
    /// Parameters.
    pub model: ModelProfile,
    /// The profile's launch programs, resolved.
    pub programs: Vec<crate::program::Program>,
}

impl Profile {
    /// The tick length the profile asks for, ns.
    pub fn dt_ns(&self) -> u64 {
        match &self.model {
            ModelProfile::Mfu(p) => p.sim.dt_ns,
            ModelProfile::Bm21(p) => p.sim.dt_ns,
        }
    }

    /// The launcher elevation the model is built for, degrees.
    pub fn elevation_deg(&self) -> f64 {
        match &self.model {
            ModelProfile::Mfu(p) => p.geometry.attack_angle_deg,
            ModelProfile::Bm21(p) => p.launcher.elevation_deg,
        }
    }

    /// The model's name.
    pub fn model_name(&self) -> &'static str {
        match &self.model {
            ModelProfile::Mfu(_) => "mfu",
            ModelProfile::Bm21(_) => "bm21",
        }
    }
}

#[derive(Deserialize)]
struct Head {
    model: String,
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

fn parse_error(file: &str, text: &str, e: toml::de::Error) -> ProfileError {
    let (line, column) = e.span().map_or((0, 0), |s| line_col(text, s.start));
    let mut message = e.message().trim().to_string();
    if let Some(span) = e.span() {
        // Name the table the error is in, when toml did not.
        let start = span.start.min(text.len());
        let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
        let upto = &text[..line_end];
        if let Some(table) = upto.lines().rev().find(|l| l.trim_start().starts_with('[')) {
            message = format!("in {}: {message}", table.trim());
        }
    }
    ProfileError::Parse {
        file: file.to_string(),
        line,
        column,
        message,
    }
}

/// Deserialises `text` into `T`, mapping errors to [`ProfileError::Parse`].
pub(crate) fn parse_as<T: for<'de> Deserialize<'de>>(
    file: &str,
    text: &str,
) -> Result<T, ProfileError> {
    toml::from_str::<T>(text).map_err(|e| parse_error(file, text, e))
}

/// The profile text `text` with the value at dotted `key` (e.g.
/// `salvo.delay_s`, `vehicle.tyre_damping_n_s_m.2`) replaced by `value`
/// (for parameter sweeps). The key must exist and hold a number.
pub fn with_value(file: &str, text: &str, key: &str, value: f64) -> Result<String, ProfileError> {
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| parse_error(file, text, e))?;
    let bad = |why: &str| ProfileError::Invalid {
        file: file.to_string(),
        key: key.to_string(),
        value: value.to_string(),
        why: why.to_string(),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur: &mut toml::Value = doc
        .get_mut(parts[0])
        .ok_or_else(|| bad("no such key in the profile"))?;
    for part in &parts[1..] {
        cur = match cur {
            toml::Value::Table(t) => t.get_mut(*part),
            toml::Value::Array(a) => part.parse::<usize>().ok().and_then(|i| a.get_mut(i)),
            _ => None,
        }
        .ok_or_else(|| bad("no such key in the profile"))?;
    }
    match cur {
        toml::Value::Integer(_) if value.fract() == 0.0 && value.abs() < 9e15 => {
            *cur = toml::Value::Integer(value as i64)
        }
        toml::Value::Integer(_) => return Err(bad("an integer in the profile")),
        toml::Value::Float(_) => *cur = toml::Value::Float(value),
        _ => return Err(bad("not a number in the profile")),
    }
    toml::to_string(&doc).map_err(|e| bad(&e.to_string()))
}

/// Loads a bundled profile by name, or a file by path.
pub fn load(spec: &str) -> Result<Profile, ProfileError> {
    if let Some((name, text)) = BUNDLED.iter().find(|(n, _)| *n == spec) {
        return from_text(&format!("<bundled {name}>"), text);
    }
    let text = std::fs::read_to_string(spec).map_err(|source| ProfileError::Io {
        file: spec.to_string(),
        source,
    })?;
    from_text(spec, &text)
}

/// Parses and validates a profile from its text; `file` names it in errors.
pub fn from_text(file: &str, text: &str) -> Result<Profile, ProfileError> {
    // The head is read leniently (only `model`), then the whole file strictly.
    let head: Head = toml::from_str::<toml::Table>(text)
        .map_err(|e| parse_error(file, text, e))
        .and_then(|t| {
            Head::deserialize(toml::Value::Table(t)).map_err(|e| ProfileError::Parse {
                file: file.to_string(),
                line: 1,
                column: 1,
                message: e.message().trim().to_string(),
            })
        })?;
    let (model, programs) = match head.model.as_str() {
        "mfu" => {
            let p: MfuProfile = parse_as(file, text)?;
            p.validate(file)?;
            if let Some((i, (key, value))) = p
                .programs
                .iter()
                .enumerate()
                .find_map(|(i, s)| s.laying_key().map(|k| (i, k)))
            {
                return Err(ProfileError::Invalid {
                    file: file.to_string(),
                    key: format!("program[{i}].{key}"),
                    value: value.to_string(),
                    why: "the mfu model has one laying (its own elevation): programs cannot lay it"
                        .into(),
                });
            }
            let programs = crate::program::resolve_all(file, &p.programs, (0.0, 0.0), &[])?;
            (ModelProfile::Mfu(p), programs)
        }
        "bm21" => {
            let p: crate::bm21::profile::Bm21Profile = parse_as(file, text)?;
            p.validate(file)?;
            let programs =
                crate::program::resolve_all(file, &p.program_specs(), p.laying_deg(), &["salvo"])?;
            (ModelProfile::Bm21(p), programs)
        }
        other => {
            return Err(ProfileError::UnknownModel {
                file: file.to_string(),
                model: other.to_string(),
            });
        }
    };
    Ok(Profile {
        source: file.to_string(),
        text: text.to_string(),
        model,
        programs,
    })
}

/// Range checks shared by all profiles.
pub(crate) struct Check<'a> {
    pub file: &'a str,
}

impl Check<'_> {
    fn invalid(&self, key: &str, value: f64, why: String) -> ProfileError {
        ProfileError::Invalid {
            file: self.file.to_string(),
            key: key.to_string(),
            value: show(value),
            why,
        }
    }

    /// Finite and within `[min, max]`.
    pub fn range(&self, key: &str, value: f64, min: f64, max: f64) -> Result<(), ProfileError> {
        if !value.is_finite() {
            return Err(self.invalid(key, value, "must be a finite number".into()));
        }
        if value < min || value > max {
            return Err(self.invalid(
                key,
                value,
                format!("must lie in [{}, {}]", show(min), show(max)),
            ));
        }
        Ok(())
    }

    /// Each `(key, value, min, max)`: finite and within `[min, max]`.
    pub fn ranges(&self, checks: &[(&str, f64, f64, f64)]) -> Result<(), ProfileError> {
        checks
            .iter()
            .try_for_each(|(key, value, min, max)| self.range(key, *value, *min, *max))
    }

    /// Finite and strictly positive.
    pub fn positive(&self, key: &str, value: f64) -> Result<(), ProfileError> {
        if !value.is_finite() {
            return Err(self.invalid(key, value, "must be a finite number".into()));
        }
        if value <= 0.0 {
            return Err(self.invalid(key, value, "must be greater than 0".into()));
        }
        Ok(())
    }

    /// Finite and ≥ 0.
    pub fn non_negative(&self, key: &str, value: f64) -> Result<(), ProfileError> {
        if !value.is_finite() {
            return Err(self.invalid(key, value, "must be a finite number".into()));
        }
        if value < 0.0 {
            return Err(self.invalid(key, value, "must not be negative".into()));
        }
        Ok(())
    }

    /// The tick length.
    pub fn dt_ns(&self, key: &str, dt_ns: u64) -> Result<(), ProfileError> {
        if !(MIN_DT_NS..=MAX_DT_NS).contains(&dt_ns) {
            return Err(ProfileError::Invalid {
                file: self.file.to_string(),
                key: key.to_string(),
                value: dt_ns.to_string(),
                why: format!("must lie in [{MIN_DT_NS}, {MAX_DT_NS}] ns"),
            });
        }
        Ok(())
    }
}

/// Shortest tick accepted, ns (10 µs: 100 kHz).
pub const MIN_DT_NS: u64 = 10_000;
/// Longest tick accepted, ns (50 ms: 20 Hz).
pub const MAX_DT_NS: u64 = 50_000_000;
