//! Launch programs: salvos and bursts as shot times from the program's
//! start. A profile names its programs in `[[program]]` tables; `launchsim
//! fire --program FILE` reads one program from a file of the same form
//! (without the table header).
//!
//! ```toml
//! [[program]]
//! name = "ripple-4"
//! shots = 4            # with `interval`: shots at 0, interval, 2·interval, …
//! interval = "2s"
//!
//! [[program]]
//! name = "pair"
//! at = ["0s", "1.5s"]  # or explicit times from the start
//!
//! [[program]]
//! name = "far-left"    # a program may lay the launcher its own way
//! shots = 5            # (models with one laying refuse this at load)
//! interval = "0.5s"
//! elevation_deg = 40.0
//! traverse_deg = -20.0
//! ```
//!
//! Layings: the profile's own is laying 0; the distinct (elevation,
//! traverse) pairs of its programs are layings 1, 2, … in order of first
//! appearance, at most [`MAX_LAYINGS`] − 1 of them.

use serde::Deserialize;

use crate::check::{ProfileError, parse_as};
use rt_core::time::parse_duration_ns;

/// Most shots in one program (the BM-21 carries 40 rounds, seed README).
pub const MAX_PROGRAM_SHOTS: usize = 40;
/// Longest program, from its first to its last shot, ns (10 min).
pub const MAX_PROGRAM_SPAN_NS: u64 = 600_000_000_000;
/// Most layings of one profile, its own included.
pub const MAX_LAYINGS: usize = 8;

/// A program as written in TOML.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProgramSpec {
    /// Name, `[A-Za-z0-9_.-]`, 1-31 bytes.
    pub name: String,
    /// What it is.
    #[serde(default)]
    pub description: String,
    /// Number of shots (with `interval`).
    pub shots: Option<u32>,
    /// Time between shots (with `shots`).
    pub interval: Option<String>,
    /// Explicit shot times from the start (instead of `shots`/`interval`).
    pub at: Option<Vec<String>>,
    /// The launcher's elevation for this program, degrees (with
    /// `traverse_deg`; default: the profile's laying).
    pub elevation_deg: Option<f64>,
    /// The launcher's traverse for this program, degrees.
    pub traverse_deg: Option<f64>,
}

impl ProgramSpec {
    /// The first laying key the program sets, with its value.
    pub fn laying_key(&self) -> Option<(&'static str, f64)> {
        match (self.elevation_deg, self.traverse_deg) {
            (Some(e), _) => Some(("elevation_deg", e)),
            (None, Some(t)) => Some(("traverse_deg", t)),
            (None, None) => None,
        }
    }

    /// The program's own laying (elevation, traverse) in degrees, if any;
    /// one of the two alone takes the other from `profile_deg`.
    pub fn laying_deg(&self, profile_deg: (f64, f64)) -> Option<(f64, f64)> {
        match (self.elevation_deg, self.traverse_deg) {
            (None, None) => None,
            (e, t) => Some((e.unwrap_or(profile_deg.0), t.unwrap_or(profile_deg.1))),
        }
    }
}

/// The layings of a profile whose own is `profile_deg` and whose programs
/// are `specs`: index 0 the profile's, then each distinct program laying
/// other than it, in order of first appearance (degrees).
pub fn layings(profile_deg: (f64, f64), specs: &[ProgramSpec]) -> Vec<(f64, f64)> {
    let mut v = vec![profile_deg];
    for s in specs {
        if let Some(l) = s.laying_deg(profile_deg)
            && !v.contains(&l)
        {
            v.push(l);
        }
    }
    v
}

/// A resolved program.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// Name.
    pub name: String,
    /// Shot times from the program's start, ns, non-decreasing, first ≥ 0.
    pub offsets_ns: Vec<u64>,
    /// The laying it fires at: 0 the profile's, n ≥ 1 its own ([`layings`]).
    pub laying: u8,
    /// Its own laying's (elevation, traverse), degrees.
    pub laying_deg: Option<(f64, f64)>,
}

fn invalid(file: &str, key: &str, value: &str, why: &str) -> ProfileError {
    ProfileError::Invalid {
        file: file.to_string(),
        key: key.to_string(),
        value: value.to_string(),
        why: why.to_string(),
    }
}

/// Checks a program name: what may cross the wire in 31 bytes.
pub fn check_name(name: &str) -> Result<(), &'static str> {
    if name.is_empty() || name.len() > 31 {
        return Err("must be 1 to 31 bytes long");
    }
    if !name
        .bytes()
        .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.'))
    {
        return Err("may contain only letters, digits, '_', '-' and '.'");
    }
    Ok(())
}

impl ProgramSpec {
    /// Resolves the shot times; `key` is the table's key path in errors.
    pub fn resolve(&self, file: &str, key: &str) -> Result<Program, ProfileError> {
        check_name(&self.name)
            .map_err(|why| invalid(file, &format!("{key}.name"), &self.name, why))?;
        let offsets = match (&self.at, self.shots, &self.interval) {
            (Some(at), None, None) => {
                let mut v = Vec::with_capacity(at.len());
                for (i, t) in at.iter().enumerate() {
                    let ns = parse_duration_ns(t)
                        .map_err(|e| invalid(file, &format!("{key}.at[{i}]"), t, &e.to_string()))?;
                    if v.last().is_some_and(|&last| ns < last) {
                        return Err(invalid(
                            file,
                            &format!("{key}.at[{i}]"),
                            t,
                            "shot times must not decrease",
                        ));
                    }
                    v.push(ns);
                }
                v
            }
            (None, Some(shots), Some(interval)) => {
                let dt = parse_duration_ns(interval).map_err(|e| {
                    invalid(file, &format!("{key}.interval"), interval, &e.to_string())
                })?;
                if shots == 0 || shots as usize > MAX_PROGRAM_SHOTS {
                    return Err(invalid(
                        file,
                        &format!("{key}.shots"),
                        &shots.to_string(),
                        &format!("must lie in [1, {MAX_PROGRAM_SHOTS}]"),
                    ));
                }
                (0..shots as u64).map(|i| i.saturating_mul(dt)).collect()
            }
            _ => {
                return Err(invalid(
                    file,
                    key,
                    &self.name,
                    "give either `at = [...]` or both `shots` and `interval`",
                ));
            }
        };
        if offsets.is_empty() || offsets.len() > MAX_PROGRAM_SHOTS {
            return Err(invalid(
                file,
                &format!("{key}.at"),
                &offsets.len().to_string(),
                &format!("a program has 1 to {MAX_PROGRAM_SHOTS} shots"),
            ));
        }
        let span = offsets[offsets.len() - 1] - offsets[0];
        if span > MAX_PROGRAM_SPAN_NS {
            return Err(invalid(
                file,
                key,
                &self.name,
                "a program may last at most 600 s from its first to its last shot",
            ));
        }
        Ok(Program {
            name: self.name.clone(),
            offsets_ns: offsets,
            laying: 0,
            laying_deg: None,
        })
    }
}

/// Resolves a profile's `[[program]]` list; names must be unique. Programs
/// with their own laying get its number ([`layings`] of `profile_deg`). The
/// first `builtin.len()` specs are generated from other tables and named in
/// errors by those keys; the rest are `program[i]` as written.
pub fn resolve_all(
    file: &str,
    specs: &[ProgramSpec],
    profile_deg: (f64, f64),
    builtin: &[&str],
) -> Result<Vec<Program>, ProfileError> {
    let all = layings(profile_deg, specs);
    if all.len() > MAX_LAYINGS {
        return Err(invalid(
            file,
            "program",
            &format!("{} layings", all.len()),
            &format!(
                "at most {} programs' layings besides the profile's",
                MAX_LAYINGS - 1
            ),
        ));
    }
    let mut out: Vec<Program> = Vec::with_capacity(specs.len());
    for (i, s) in specs.iter().enumerate() {
        let key = match builtin.get(i) {
            Some(k) => k.to_string(),
            None => format!("program[{}]", i - builtin.len()),
        };
        let mut p = s.resolve(file, &key)?;
        if let Some(l) = s.laying_deg(profile_deg) {
            // A program laid as the profile is fires at laying 0.
            p.laying = all.iter().position(|x| *x == l).map_or(0, |k| k as u8);
            p.laying_deg = (p.laying > 0).then_some(l);
        }
        if out.iter().any(|q| q.name == p.name) {
            return Err(invalid(
                file,
                &format!("{key}.name"),
                &p.name,
                "another program has this name",
            ));
        }
        out.push(p);
    }
    Ok(out)
}

/// Reads one program from a file's text (the keys of one `[[program]]`
/// table at top level).
pub fn from_text(file: &str, text: &str) -> Result<Program, ProfileError> {
    let spec: ProgramSpec = parse_as(file, text)?;
    if let Some((key, value)) = spec.laying_key() {
        return Err(invalid(
            file,
            key,
            &value.to_string(),
            "a program sent to the driver fires at the launcher's laying; layings belong to the profile's programs",
        ));
    }
    spec.resolve(file, "program")
}

/// Reads one program from a file.
pub fn load(path: &str) -> Result<Program, ProfileError> {
    let text = std::fs::read_to_string(path).map_err(|source| ProfileError::Io {
        file: path.to_string(),
        source,
    })?;
    from_text(path, &text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shots_and_interval_give_evenly_spaced_times() {
        let p = from_text("p", "name = \"r4\"\nshots = 4\ninterval = \"0.5s\"\n").expect("ok");
        assert_eq!(
            p.offsets_ns,
            vec![0, 500_000_000, 1_000_000_000, 1_500_000_000]
        );
    }

    #[test]
    fn explicit_times_must_not_decrease() {
        let e = from_text("p", "name = \"x\"\nat = [\"1s\", \"0.5s\"]\n").expect_err("bad");
        let s = e.to_string();
        assert!(
            s.contains("program.at[1]") && s.contains("must not decrease"),
            "{s}"
        );
    }

    #[test]
    fn too_many_shots_and_bad_names_are_refused() {
        let e = from_text("p", "name = \"x\"\nshots = 41\ninterval = \"1s\"\n").expect_err("bad");
        assert!(e.to_string().contains("program.shots"), "{e}");
        let e = from_text("p", "name = \"a b\"\nshots = 1\ninterval = \"1s\"\n").expect_err("bad");
        assert!(e.to_string().contains("program.name"), "{e}");
        let e = from_text("p", "name = \"x\"\nshots = 2\n").expect_err("bad");
        assert!(e.to_string().contains("either"), "{e}");
    }
}
