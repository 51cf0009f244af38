//! Every key of a profile declared once: its unit, its admissible range and
//! what it is, in a table beside the profile's struct (as JSBSim declares
//! its properties). From the table come the loader's range checks and
//! their refusals (the file, the key as written, the value in the file's
//! units and the range), the profile-key tables of `docs/profile-keys.md`
//! ([`crate::key_reference`]) and the cases of the profile fuzzer
//! (`motion-profiles/tests/profile_fuzz.rs`).
//!
//! The table checks each key alone, on the file's TOML after the strict
//! parse (types, unknown and missing keys): every number finite and inside
//! its range. What only keys together decide (a propellant lighter than
//! its rocket) stays in the model's `validate`, and what only the built
//! model decides (a stable loop) after that.
//!
//! The ranges are physical bounds, not the bundled values' neighbourhood:
//! wide enough for any launcher of the class, narrow enough that a value
//! no such vehicle has (a mass of 1e-30 kg, a stiffness of 1e300 N/m, a
//! mount 100 m from its carrier's centre) is refused at load instead of
//! making a model no tick can integrate.

use rt_core::cueing::validate::show;

use crate::check::ProfileError;

/// `description`: every profile's.
pub const DESCRIPTION: Key = Key::text("description", 200, "what the profile is");

/// `sim.dt_ns`: every model's tick.
pub const DT_NS: Key = Key::int(
    "sim.dt_ns",
    "ns",
    crate::check::MIN_DT_NS as i64,
    crate::check::MAX_DT_NS as i64,
    "tick length",
);

/// What a key holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A number in `[min, max]` (`(min, max]` when `above_min`), in the
    /// key's unit.
    Number {
        /// Least value.
        min: f64,
        /// Greatest value.
        max: f64,
        /// `min` itself excluded.
        above_min: bool,
    },
    /// An array of `len.0 ..= len.1` numbers, each as [`Kind::Number`].
    Numbers {
        /// Least and greatest length.
        len: (usize, usize),
        /// Least value.
        min: f64,
        /// Greatest value.
        max: f64,
        /// `min` itself excluded.
        above_min: bool,
    },
    /// An integer in `[min, max]`.
    Integer {
        /// Least value.
        min: i64,
        /// Greatest value.
        max: i64,
    },
    /// An array of `len.0 ..= len.1` integers, each in `[min, max]`.
    Integers {
        /// Least and greatest length.
        len: (usize, usize),
        /// Least value.
        min: i64,
        /// Greatest value.
        max: i64,
    },
    /// An array of `n` arrays of `dim` numbers (points), each number in
    /// `[min, max]`.
    Vectors {
        /// How many points.
        n: usize,
        /// Coordinates of each.
        dim: usize,
        /// Least value.
        min: f64,
        /// Greatest value.
        max: f64,
    },
    /// One of these names.
    Choice(&'static [&'static str]),
    /// Text of 1 to `max_len` bytes.
    Text {
        /// Longest.
        max_len: usize,
    },
}

/// One key of a profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    /// Its dotted path as the file writes it (`vehicle.body_mass_kg`).
    pub path: &'static str,
    /// Its unit as the file writes it (`kg`, `N/m`, `°`; empty: none).
    pub unit: &'static str,
    /// What it holds and its range.
    pub kind: Kind,
    /// The key may be left out.
    pub optional: bool,
    /// What it is, in a few words.
    pub doc: &'static str,
}

impl Key {
    /// A number in `[min, max]`.
    pub const fn num(
        path: &'static str,
        unit: &'static str,
        min: f64,
        max: f64,
        doc: &'static str,
    ) -> Self {
        Self {
            path,
            unit,
            kind: Kind::Number {
                min,
                max,
                above_min: false,
            },
            optional: false,
            doc,
        }
    }

    /// A number in `(0, max]`.
    pub const fn pos(path: &'static str, unit: &'static str, max: f64, doc: &'static str) -> Self {
        Self {
            path,
            unit,
            kind: Kind::Number {
                min: 0.0,
                max,
                above_min: true,
            },
            optional: false,
            doc,
        }
    }

    /// `n` numbers (exactly), each in `[min, max]`.
    pub const fn nums(
        path: &'static str,
        unit: &'static str,
        n: usize,
        min: f64,
        max: f64,
        doc: &'static str,
    ) -> Self {
        Self {
            path,
            unit,
            kind: Kind::Numbers {
                len: (n, n),
                min,
                max,
                above_min: false,
            },
            optional: false,
            doc,
        }
    }

    /// `n` numbers (exactly), each in `(0, max]`.
    pub const fn poss(
        path: &'static str,
        unit: &'static str,
        n: usize,
        max: f64,
        doc: &'static str,
    ) -> Self {
        Self {
            path,
            unit,
            kind: Kind::Numbers {
                len: (n, n),
                min: 0.0,
                max,
                above_min: true,
            },
            optional: false,
            doc,
        }
    }

    /// `n` points of `dim` coordinates, each in `[min, max]`.
    pub const fn points(
        path: &'static str,
        unit: &'static str,
        n: usize,
        dim: usize,
        min: f64,
        max: f64,
        doc: &'static str,
    ) -> Self {
        Self {
            path,
            unit,
            kind: Kind::Vectors { n, dim, min, max },
            optional: false,
            doc,
        }
    }

    /// An integer in `[min, max]`.
    pub const fn int(
        path: &'static str,
        unit: &'static str,
        min: i64,
        max: i64,
        doc: &'static str,
    ) -> Self {
        Self {
            path,
            unit,
            kind: Kind::Integer { min, max },
            optional: false,
            doc,
        }
    }

    /// One of `names`.
    pub const fn choice(
        path: &'static str,
        names: &'static [&'static str],
        doc: &'static str,
    ) -> Self {
        Self {
            path,
            unit: "",
            kind: Kind::Choice(names),
            optional: false,
            doc,
        }
    }

    /// Text of 1 to `max_len` bytes.
    pub const fn text(path: &'static str, max_len: usize, doc: &'static str) -> Self {
        Self {
            path,
            unit: "",
            kind: Kind::Text { max_len },
            optional: false,
            doc,
        }
    }

    /// The same key, which may be left out.
    pub const fn optional(self) -> Self {
        Self {
            optional: true,
            ..self
        }
    }

    /// The same key with another kind (an array's length range, say).
    pub const fn with_kind(self, kind: Kind) -> Self {
        Self { kind, ..self }
    }

    /// The admissible values, as the docs and the refusals say them.
    pub fn range_text(&self) -> String {
        let u = |v: String| {
            if self.unit.is_empty() {
                v
            } else {
                format!("{v} {}", self.unit)
            }
        };
        let interval = |min: f64, max: f64, above: bool| {
            u(format!(
                "{}{}, {}]",
                if above { "(" } else { "[" },
                show(min),
                show(max)
            ))
        };
        match self.kind {
            Kind::Number {
                min,
                max,
                above_min,
            } => interval(min, max, above_min),
            Kind::Numbers {
                len,
                min,
                max,
                above_min,
            } => format!(
                "{} of {}",
                count(len, "number"),
                interval(min, max, above_min)
            ),
            Kind::Integer { min, max } => u(format!("{min} to {max}")),
            Kind::Integers { len, min, max } => {
                format!(
                    "{} of {}",
                    count(len, "integer"),
                    u(format!("{min} to {max}"))
                )
            }
            Kind::Vectors { n, dim, min, max } => {
                format!("{n} × {dim} numbers in {}", interval(min, max, false))
            }
            Kind::Choice(names) => names
                .iter()
                .map(|n| format!("\"{n}\""))
                .collect::<Vec<_>>()
                .join(", "),
            Kind::Text { max_len } => format!("text of 1 to {max_len} bytes"),
        }
    }

    /// The file's value at this key, if there is one.
    pub fn value<'a>(&self, table: &'a toml::Table) -> Option<&'a toml::Value> {
        lookup(table, self.path)
    }
}

fn count(len: (usize, usize), what: &str) -> String {
    if len.0 == len.1 {
        format!("{} {what}s", len.0)
    } else {
        format!("{} to {} {what}s", len.0, len.1)
    }
}

/// The value at a dotted `path` of `table`.
pub fn lookup<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut parts = path.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// A TOML number as `f64` (an integer too), `None` for anything else.
pub fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// Checks every key of `keys` that `table` (the file's TOML) has, in the
/// table's order; the first key of the wrong type or out of its range is
/// refused naming the file, the key as written (`[i]` for an array's
/// element), its value in the key's unit and the range. A key left out is
/// the strict parse's to name (with its line), which comes after.
pub fn validate(file: &str, table: &toml::Table, keys: &[Key]) -> Result<(), ProfileError> {
    for k in keys {
        if let Some(v) = k.value(table) {
            check(file, k, v)?;
        }
    }
    Ok(())
}

fn check(file: &str, k: &Key, v: &toml::Value) -> Result<(), ProfileError> {
    let refuse = |key: String, value: String, why: String| ProfileError::Invalid {
        file: file.to_string(),
        key,
        value,
        why,
    };
    let with_unit = |v: String| {
        if k.unit.is_empty() {
            v
        } else {
            format!("{v} {}", k.unit)
        }
    };
    let in_range = |x: f64, min: f64, max: f64, above: bool| {
        x.is_finite() && (x > min || (!above && x == min)) && x <= max
    };
    let must = || format!("must lie in {}", k.range_text());
    // An array of `len.0..=len.1` elements (anything else: none).
    let elements = |len: (usize, usize)| {
        let a = v.as_array().map(Vec::as_slice).unwrap_or(&[]);
        if (len.0..=len.1).contains(&a.len()) {
            Ok(a)
        } else {
            Err(refuse(
                k.path.into(),
                format!("{} elements", a.len()),
                must(),
            ))
        }
    };
    match k.kind {
        Kind::Number {
            min,
            max,
            above_min,
        } => {
            let x = number(v).unwrap_or(f64::NAN);
            if !in_range(x, min, max, above_min) {
                let why = if x.is_finite() {
                    must()
                } else {
                    format!("must be a finite number in {}", k.range_text())
                };
                return Err(refuse(k.path.into(), with_unit(show(x)), why));
            }
        }
        Kind::Integer { min, max } => {
            let ok = v.as_integer().is_some_and(|i| (min..=max).contains(&i));
            if !ok {
                return Err(refuse(k.path.into(), with_unit(v.to_string()), must()));
            }
        }
        Kind::Numbers {
            len,
            min,
            max,
            above_min,
        } => {
            let a = elements(len)?;
            for (i, e) in a.iter().enumerate() {
                let x = number(e).unwrap_or(f64::NAN);
                if !in_range(x, min, max, above_min) {
                    return Err(refuse(
                        format!("{}[{i}]", k.path),
                        with_unit(show(x)),
                        format!(
                            "must lie in {}",
                            Key {
                                kind: Kind::Number {
                                    min,
                                    max,
                                    above_min
                                },
                                ..*k
                            }
                            .range_text()
                        ),
                    ));
                }
            }
        }
        Kind::Integers { len, min, max } => {
            let a = elements(len)?;
            for (i, e) in a.iter().enumerate() {
                if !e.as_integer().is_some_and(|x| (min..=max).contains(&x)) {
                    return Err(refuse(
                        format!("{}[{i}]", k.path),
                        with_unit(e.to_string()),
                        format!("each must be {min} to {max}"),
                    ));
                }
            }
        }
        Kind::Vectors { n, dim, min, max } => {
            let a = v.as_array().map(Vec::as_slice).unwrap_or(&[]);
            let shape_ok = a.len() == n
                && a.iter()
                    .all(|p| p.as_array().is_some_and(|p| p.len() == dim));
            if !shape_ok {
                return Err(refuse(k.path.into(), v.to_string(), must()));
            }
            for (i, p) in a.iter().enumerate() {
                for (j, e) in p.as_array().into_iter().flatten().enumerate() {
                    let x = number(e).unwrap_or(f64::NAN);
                    if !in_range(x, min, max, false) {
                        return Err(refuse(
                            format!("{}[{i}][{j}]", k.path),
                            with_unit(show(x)),
                            format!(
                                "must lie in {}",
                                with_unit(format!("[{}, {}]", show(min), show(max)))
                            ),
                        ));
                    }
                }
            }
        }
        Kind::Choice(names) => {
            if !v.as_str().is_some_and(|s| names.contains(&s)) {
                return Err(refuse(
                    k.path.into(),
                    v.to_string(),
                    format!("must be one of {} ({})", k.range_text(), k.doc),
                ));
            }
        }
        Kind::Text { max_len } => {
            let ok = v
                .as_str()
                .is_some_and(|s| !s.trim().is_empty() && s.len() <= max_len);
            if !ok {
                return Err(refuse(
                    k.path.into(),
                    v.to_string(),
                    format!("must be {}", k.range_text()),
                ));
            }
        }
    }
    Ok(())
}

/// The keys as a Markdown table: key, unit, admissible values, what.
pub fn markdown(keys: &[Key]) -> String {
    let mut s = String::from("| key | unit | admissible | what |\n| --- | --- | --- | --- |\n");
    for k in keys {
        s.push_str(&format!(
            "| `{}`{} | {} | {} | {} |\n",
            k.path,
            if k.optional { " (optional)" } else { "" },
            if k.unit.is_empty() { "—" } else { k.unit },
            k.range_text().replace('|', "\\|"),
            k.doc
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const KEYS: &[Key] = &[
        Key::pos("a.mass_kg", "kg", 1e5, "a mass"),
        Key::num("a.x_m", "m", -5.0, 5.0, "a place"),
        Key::poss("a.k_n_per_m", "N/m", 2, 1e9, "two stiffnesses"),
        Key::choice("b.mode", &["passive", "active"], "the mode"),
        Key::int("b.n", "", 1, 8, "a count").optional(),
    ];

    fn table(text: &str) -> toml::Table {
        toml::from_str(text).expect("parses")
    }

    const GOOD: &str =
        "[a]\nmass_kg = 10\nx_m = -1.5\nk_n_per_m = [1e5, 2e5]\n[b]\nmode = \"active\"\n";

    #[test]
    fn a_profile_inside_every_range_passes() {
        assert!(validate("f.toml", &table(GOOD), KEYS).is_ok());
    }

    /// The refusal of GOOD with `from` replaced by `to`.
    fn refusal(from: &str, to: &str) -> String {
        validate("f.toml", &table(&GOOD.replace(from, to)), KEYS)
            .expect_err(to)
            .to_string()
    }

    #[test]
    fn a_value_outside_its_range_is_named_with_the_file_the_key_its_unit_and_the_range() {
        assert_eq!(
            refusal("mass_kg = 10", "mass_kg = 0"),
            "f.toml: `a.mass_kg` = 0 kg: must lie in (0, 100000] kg"
        );
        assert_eq!(
            refusal("[1e5, 2e5]", "[1e5, nan]"),
            "f.toml: `a.k_n_per_m[1]` = NaN N/m: must lie in (0, 1000000000] N/m"
        );
        assert_eq!(
            refusal("x_m = -1.5", "x_m = inf"),
            "f.toml: `a.x_m` = inf m: must be a finite number in [-5, 5] m"
        );
        let e = refusal("\"active\"", "\"hybrid\"");
        assert!(
            e.contains("`b.mode` = \"hybrid\": must be one of \"passive\", \"active\" (the mode)"),
            "{e}"
        );
        let e = refusal("mode = \"active\"\n", "mode = \"active\"\nn = 9\n");
        assert!(e.contains("`b.n` = 9: must lie in 1 to 8"), "{e}");
    }

    #[test]
    fn the_markdown_table_has_a_row_a_key() {
        let m = markdown(KEYS);
        assert_eq!(m.lines().count(), 2 + KEYS.len());
        assert!(
            m.contains("| `b.n` (optional) | — | 1 to 8 | a count |"),
            "{m}"
        );
    }
}
