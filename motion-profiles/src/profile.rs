//! Loading and validating profiles (TOML, `deny_unknown_fields`).
//!
//! A profile is named either by a bundled name (`mfu`) or by a path. Every
//! error names the file, the key and what was wrong.

use serde::Deserialize;

pub use crate::check::{MAX_DT_NS, MIN_DT_NS, ProfileError, SimSettings};
use crate::check::{parse_as, parse_error};
use crate::mfu::MfuProfile;

/// The bundled profiles: (name, TOML text). `mfu` is the default.
pub const BUNDLED: &[(&str, &str)] = &[
    ("mfu", include_str!("../profiles/mfu.toml")),
    ("bm21", include_str!("../profiles/bm21.toml")),
    ("ags17", include_str!("../profiles/ags17.toml")),
    ("ww4", include_str!("../profiles/ww4.toml")),
];

/// The name of the default profile.
pub const DEFAULT_PROFILE: &str = "mfu";

/// The model a profile describes, with its parameters.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // one per loaded profile
pub enum ModelProfile {
    /// Seed 002's mobile firing unit.
    Mfu(MfuProfile),
    /// Seeds 000/001's BM-21.
    Bm21(crate::bm21::profile::Bm21Profile),
    /// Seed 003's AGS-17 on its tripod.
    Ags17(crate::ags17::profile::Ags17Profile),
    /// Seed 004's WW-4 module.
    Ww4(crate::ww4::profile::Ww4Profile),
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
            ModelProfile::Ags17(p) => p.sim.dt_ns,
            ModelProfile::Ww4(p) => p.sim.dt_ns,
        }
    }

    /// The launcher elevation the model is built for, degrees.
    pub fn elevation_deg(&self) -> f64 {
        match &self.model {
            ModelProfile::Mfu(p) => p.geometry.attack_angle_deg,
            ModelProfile::Bm21(p) => p.launcher.elevation_deg,
            ModelProfile::Ags17(p) => p.gun.elevation_deg,
            ModelProfile::Ww4(p) => p.guide.elevation_deg,
        }
    }

    /// The bundled platform whose cueing fits the crew's station: the
    /// truck crews' cab (`hexapod-6dof`) or the AGS-17's prone gunner on
    /// the gun body (`hexapod-6dof-gunner`).
    pub fn station_platform(&self) -> &'static str {
        match &self.model {
            ModelProfile::Ags17(_) => "hexapod-6dof-gunner",
            _ => crate::platform::DEFAULT_PLATFORM,
        }
    }

    /// The platform a `--platform` value names: `auto` is the profile's
    /// station, anything else itself.
    pub fn platform_named<'a>(&self, spec: &'a str) -> &'a str {
        if spec == crate::platform::AUTO_PLATFORM {
            self.station_platform()
        } else {
            spec
        }
    }

    /// The model's name.
    pub fn model_name(&self) -> &'static str {
        match &self.model {
            ModelProfile::Mfu(_) => "mfu",
            ModelProfile::Bm21(_) => "bm21",
            ModelProfile::Ags17(_) => "ags17",
            ModelProfile::Ww4(_) => "ww4",
        }
    }
}

#[derive(Deserialize)]
struct Head {
    model: String,
}

/// A value a parameter sweep sets: a number, or the name of a choice
/// (`launch.shape = "haversine"`).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// A number (integer keys take whole numbers).
    Number(f64),
    /// A string value.
    Text(String),
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Number(v) => write!(f, "{v}"),
            Self::Text(t) => write!(f, "{t}"),
        }
    }
}

/// Walks the dotted `key` (`salvo.delay_s`, `vehicle.tyre_damping_n_s_m.2`) in `doc`.
fn lookup<'a>(doc: &'a mut toml::Table, key: &str) -> Option<&'a mut toml::Value> {
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur: &mut toml::Value = doc.get_mut(parts[0])?;
    for part in &parts[1..] {
        cur = match cur {
            toml::Value::Table(t) => t.get_mut(*part),
            toml::Value::Array(a) => part.parse::<usize>().ok().and_then(|i| a.get_mut(i)),
            _ => None,
        }?;
    }
    Some(cur)
}

/// Every dotted path of a table's leaves whose last part is `leaf`.
fn paths_ending(prefix: &str, t: &toml::Table, leaf: &str, found: &mut Vec<String>) {
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(sub) => paths_ending(&path, sub, leaf, found),
            _ if k == leaf => found.push(path),
            _ => {}
        }
    }
}

/// The full dotted key a sweep means by `key`: `key` itself if the profile
/// has it, else the one key of the profile whose last part is `key`
/// (`attack_angle_deg` → `geometry.attack_angle_deg`); an unknown or an
/// ambiguous short key is refused, naming the candidates. Also tells
/// whether the key holds a string (a choice) rather than a number;
/// `values` is shown in errors.
pub fn resolve_key(
    file: &str,
    text: &str,
    key: &str,
    values: &str,
) -> Result<(String, bool), ProfileError> {
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| parse_error(file, text, e))?;
    let bad = |why: String| ProfileError::Invalid {
        file: file.to_string(),
        key: key.to_string(),
        value: values.to_string(),
        why,
    };
    let full = if lookup(&mut doc, key).is_some() {
        key.to_string()
    } else {
        let mut found = Vec::new();
        if !key.contains('.') {
            paths_ending("", &doc, key, &mut found);
        }
        match found.len() {
            1 => found.remove(0),
            0 => return Err(bad("no such key in the profile".into())),
            _ => {
                return Err(bad(format!(
                    "ambiguous: the profile has {}",
                    found.join(", ")
                )));
            }
        }
    };
    match lookup(&mut doc, &full) {
        Some(toml::Value::Integer(_) | toml::Value::Float(_)) => Ok((full, false)),
        Some(toml::Value::String(_)) => Ok((full, true)),
        _ => Err(bad("not a number or a name in the profile".into())),
    }
}

/// The profile text `text` with the value at dotted `key` (e.g.
/// `salvo.delay_s`, `vehicle.tyre_damping_n_s_m.2`) replaced by `value`
/// (for parameter sweeps). The key must exist and hold a number.
pub fn with_value(file: &str, text: &str, key: &str, value: f64) -> Result<String, ProfileError> {
    with_param(file, text, key, &ParamValue::Number(value))
}

/// [`with_value`] for a number or a string: the key must exist and hold
/// a value of the same kind.
pub fn with_param(
    file: &str,
    text: &str,
    key: &str,
    value: &ParamValue,
) -> Result<String, ProfileError> {
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| parse_error(file, text, e))?;
    let bad = |why: &str| ProfileError::Invalid {
        file: file.to_string(),
        key: key.to_string(),
        value: value.to_string(),
        why: why.to_string(),
    };
    let cur = lookup(&mut doc, key).ok_or_else(|| bad("no such key in the profile"))?;
    match (&*cur, value) {
        (toml::Value::Integer(_), ParamValue::Number(v)) if v.fract() == 0.0 && v.abs() < 9e15 => {
            *cur = toml::Value::Integer(*v as i64)
        }
        (toml::Value::Integer(_), ParamValue::Number(_)) => {
            return Err(bad("an integer in the profile"));
        }
        (toml::Value::Float(_), ParamValue::Number(v)) => *cur = toml::Value::Float(*v),
        (toml::Value::String(_), ParamValue::Text(t)) => *cur = toml::Value::String(t.clone()),
        (toml::Value::String(_), ParamValue::Number(_)) => {
            return Err(bad("a name in the profile, not a number"));
        }
        _ => return Err(bad("not a number in the profile")),
    }
    toml::to_string(&doc).map_err(|e| bad(&e.to_string()))
}

/// The key table of a model (`crate::keys`), by its name.
pub fn model_keys(model: &str) -> Option<&'static [crate::keys::Key]> {
    match model {
        "mfu" => Some(crate::mfu::KEYS),
        "bm21" => Some(crate::bm21::profile::KEYS),
        "ags17" => Some(crate::ags17::profile::KEYS),
        "ww4" => Some(crate::ww4::profile::KEYS),
        _ => None,
    }
}

/// Loads a bundled profile by name, or a file by path.
pub fn load(spec: &str) -> Result<Profile, ProfileError> {
    if let Some((name, text)) = BUNDLED.iter().find(|(n, _)| *n == spec) {
        return from_text(&format!("<bundled {name}>"), text);
    }
    let text = crate::check::read_spec(spec, "profile", BUNDLED)?;
    from_text(spec, &text)
}

/// Parses and validates a profile from its text; `file` names it in errors.
pub fn from_text(file: &str, text: &str) -> Result<Profile, ProfileError> {
    // The head is read leniently (only `model`); then every key against its
    // model's table (`crate::keys`: a wrong type or a value out of range is
    // named by its key, which serde's errors inside a tagged table lose);
    // then the whole file strictly (unknown and missing keys); then what
    // keys decide together.
    let table = toml::from_str::<toml::Table>(text).map_err(|e| parse_error(file, text, e))?;
    let head =
        Head::deserialize(toml::Value::Table(table.clone())).map_err(|e| ProfileError::Parse {
            file: file.to_string(),
            line: 1,
            column: 1,
            message: format!("`model`: {}", e.message().trim()),
        })?;
    if let Some(k) = model_keys(&head.model) {
        crate::keys::validate(file, &table, k)?;
    }
    let (model, programs) = match head.model.as_str() {
        "mfu" => {
            let p: MfuProfile = parse_as(file, text)?;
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
        "ags17" => {
            let p: crate::ags17::profile::Ags17Profile = parse_as(file, text)?;
            p.validate(file)?;
            let programs =
                crate::program::resolve_all(file, &p.programs, (p.gun.elevation_deg, 0.0), &[])?;
            (ModelProfile::Ags17(p), programs)
        }
        "ww4" => {
            let p: crate::ww4::profile::Ww4Profile = parse_as(file, text)?;
            p.validate(file)?;
            let programs =
                crate::program::resolve_all(file, &p.programs, (p.guide.elevation_deg, 0.0), &[])?;
            (ModelProfile::Ww4(p), programs)
        }
        other => {
            return Err(ProfileError::UnknownModel {
                file: file.to_string(),
                model: other.to_string(),
            });
        }
    };
    let profile = Profile {
        source: file.to_string(),
        text: text.to_string(),
        model,
        programs,
    };
    // What only the built model tells: its step resolves its modes.
    let step = match &profile.model {
        ModelProfile::Mfu(_) => None, // exact discretisation
        ModelProfile::Bm21(p) => Some(p.rk4_step()),
        ModelProfile::Ags17(p) => Some(p.rk4_step()),
        ModelProfile::Ww4(p) => Some(p.rk4_step()),
    };
    if let Some(step) = step {
        let lin = crate::linearised(&profile).map_err(|e| ProfileError::Invalid {
            file: file.to_string(),
            key: step.key.into(),
            value: step.shown.clone(),
            why: format!("the model cannot be linearised to check its step: {e}"),
        })?;
        crate::integrable::check(file, &step, &lin)?;
    }
    Ok(profile)
}
#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "[a]\nmass_kg = 1.0\nname = \"x\"\n[b]\nmass_kg = 2\nlength_m = 3.0\n";

    #[test]
    fn a_short_key_resolves_to_the_one_key_ending_so() {
        assert_eq!(
            resolve_key("f", TEXT, "length_m", "1").expect("resolved"),
            ("b.length_m".to_string(), false)
        );
        assert_eq!(
            resolve_key("f", TEXT, "a.name", "y").expect("resolved"),
            ("a.name".to_string(), true)
        );
        let e = resolve_key("f", TEXT, "mass_kg", "1,2").expect_err("ambiguous");
        assert!(
            e.to_string()
                .contains("ambiguous: the profile has a.mass_kg, b.mass_kg"),
            "{e}"
        );
        let e = resolve_key("f", TEXT, "nope", "1").expect_err("unknown");
        assert!(e.to_string().contains("`nope` = 1: no such key"), "{e}");
        let e = resolve_key("f", TEXT, "a", "1").expect_err("a table");
        assert!(e.to_string().contains("not a number or a name"), "{e}");
    }

    #[test]
    fn a_parameter_takes_a_value_of_its_own_kind() {
        let t = with_param("f", TEXT, "a.name", &ParamValue::Text("y".into())).expect("text");
        assert!(t.contains("name = \"y\""), "{t}");
        let t = with_value("f", TEXT, "b.mass_kg", 4.0).expect("integer");
        assert!(t.contains("mass_kg = 4\n"), "{t}");
        for (key, v, want) in [
            ("b.mass_kg", ParamValue::Number(4.5), "an integer"),
            ("a.name", ParamValue::Number(1.0), "a name in the profile"),
            ("a.mass_kg", ParamValue::Text("z".into()), "not a number"),
        ] {
            let e = with_param("f", TEXT, key, &v).expect_err(key);
            assert!(e.to_string().contains(want), "{key}: {e}");
        }
    }
}
