//! Integer simulation time: ticks of `dt_ns` nanoseconds.
//!
//! Sim time is always `tick * dt_ns`; it is never accumulated as a float.
//! Human-facing durations (`5s`, `100ms`, `1.25s`) are parsed exactly into
//! integer nanoseconds, without going through floating point.

use thiserror::Error;

/// Nanoseconds per second.
pub const NS_PER_S: u64 = 1_000_000_000;

/// A duration string could not be parsed.
#[derive(Debug, Error, PartialEq, Eq)]
#[error(
    "`{text}` is not a duration: {why} (examples: 5s, 250ms, 1.5s, 100us, 2000000ns, 10min, 8h)"
)]
pub struct DurationParseError {
    /// The text that was given.
    pub text: String,
    /// What was wrong with it.
    pub why: &'static str,
}

/// Parses `5s`, `1.25s`, `250ms`, `100us`, `2000ns`, `10min` or `8h` into
/// exact integer nanoseconds. The unit is required but for zero (a bare `5`
/// could be seconds or milliseconds: issue 29 found it silently taken as
/// seconds);
/// negative values, more precision than a nanosecond and overflow are
/// errors.
pub fn parse_duration_ns(text: &str) -> Result<u64, DurationParseError> {
    let t = text.trim();
    for (unit, factor) in [("min", 60u64), ("h", 3600)] {
        if let Some(n) = t.strip_suffix(unit) {
            let err = |why| DurationParseError {
                text: text.to_string(),
                why,
            };
            let secs = parse_duration_ns(&format!("{}s", n.trim())).map_err(|e| err(e.why))?;
            return secs
                .checked_mul(factor)
                .ok_or_else(|| err("too long (overflow)"));
        }
    }
    let err = |why| DurationParseError {
        text: text.to_string(),
        why,
    };
    let (num, scale_digits) = if let Some(n) = t.strip_suffix("ns") {
        (n, 0u32)
    } else if let Some(n) = t.strip_suffix("us") {
        (n, 3)
    } else if let Some(n) = t.strip_suffix("ms") {
        (n, 6)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 9)
    } else if !t.is_empty()
        && t.bytes().all(|b| b.is_ascii_digit() || b == b'.')
        && !t.bytes().all(|b| b == b'0' || b == b'.')
    {
        // Zero is zero in every unit; any other bare number is ambiguous.
        return Err(err("no unit"));
    } else {
        (t, 9)
    };
    let num = num.trim();
    if num.is_empty() {
        return Err(err("no number"));
    }
    if num.starts_with('-') {
        return Err(err("negative durations are not allowed"));
    }
    let (int_part, frac_part) = match num.split_once('.') {
        Some((i, f)) => (i, f),
        None => (num, ""),
    };
    if int_part.is_empty() && frac_part.is_empty() {
        return Err(err("no digits"));
    }
    if !int_part.bytes().all(|b| b.is_ascii_digit())
        || !frac_part.bytes().all(|b| b.is_ascii_digit())
    {
        return Err(err("only digits and one decimal point are allowed"));
    }
    let frac_trimmed = frac_part.trim_end_matches('0');
    if frac_trimmed.len() as u32 > scale_digits {
        return Err(err("finer than one nanosecond"));
    }
    let scale = 10u64.pow(scale_digits);
    let int_val: u64 = if int_part.is_empty() {
        0
    } else {
        int_part.parse().map_err(|_| err("too large"))?
    };
    let mut frac_val: u64 = 0;
    if !frac_trimmed.is_empty() {
        frac_val = frac_trimmed.parse().map_err(|_| err("too large"))?;
        frac_val *= 10u64.pow(scale_digits - frac_trimmed.len() as u32);
    }
    int_val
        .checked_mul(scale)
        .and_then(|v| v.checked_add(frac_val))
        .ok_or_else(|| err("too large"))
}

/// Formats integer nanoseconds as seconds with up to nine decimals, exactly.
pub fn format_ns_as_s(ns: u64) -> String {
    let s = ns / NS_PER_S;
    let frac = ns % NS_PER_S;
    if frac == 0 {
        format!("{s}s")
    } else {
        let f = format!("{frac:09}");
        format!("{s}.{}s", f.trim_end_matches('0'))
    }
}

/// The tick whose sim time is the first at or after `t_ns` (ceil division).
pub fn tick_at_or_after(t_ns: u64, dt_ns: u64) -> u64 {
    t_ns.div_ceil(dt_ns)
}

/// dt in seconds as f64, for the physics (`dt_ns` stays the integer truth).
pub fn dt_s(dt_ns: u64) -> f64 {
    dt_ns as f64 * 1e-9
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_units_exactly() {
        assert_eq!(parse_duration_ns("5s"), Ok(5 * NS_PER_S));
        assert_eq!(parse_duration_ns("1.25s"), Ok(1_250_000_000));
        assert_eq!(parse_duration_ns("250ms"), Ok(250_000_000));
        assert_eq!(parse_duration_ns("100us"), Ok(100_000));
        assert_eq!(parse_duration_ns("7ns"), Ok(7));
        assert_eq!(parse_duration_ns("0.1s"), Ok(100_000_000));
        assert_eq!(parse_duration_ns("1.000000001s"), Ok(1_000_000_001));
        assert_eq!(parse_duration_ns(".5s"), Ok(500_000_000));
        assert_eq!(parse_duration_ns("10min"), Ok(600 * NS_PER_S));
        assert_eq!(parse_duration_ns("1.5min"), Ok(90 * NS_PER_S));
        assert_eq!(parse_duration_ns("8h"), Ok(8 * 3600 * NS_PER_S));
        assert!(parse_duration_ns("-1h").is_err());
        assert!(parse_duration_ns("99999999999h").is_err());
    }

    #[test]
    fn rejects_negative_garbage_and_sub_nanosecond() {
        assert!(parse_duration_ns("-1s").is_err());
        assert!(parse_duration_ns("abc").is_err());
        assert!(parse_duration_ns("1.0000000001s").is_err());
        assert!(parse_duration_ns("s").is_err());
        assert!(parse_duration_ns("1e3s").is_err());
        assert!(parse_duration_ns("99999999999999999999s").is_err());
    }

    #[test]
    fn a_bare_number_is_refused_asking_for_its_unit() {
        assert_eq!(parse_duration_ns("0"), Ok(0));
        for t in ["5", "0.1", "1500"] {
            let e = parse_duration_ns(t).expect_err(t);
            assert!(e.why.starts_with("no unit"), "{t}: {e}");
            assert!(e.to_string().contains(&format!("`{t}`")), "{e}");
        }
    }

    #[test]
    fn formats_round_trip() {
        for ns in [0, 1, 1_500_000_000, 5 * NS_PER_S, 123_456_789] {
            assert_eq!(parse_duration_ns(&format_ns_as_s(ns)), Ok(ns));
        }
    }

    #[test]
    fn fire_time_maps_to_the_first_tick_at_or_after_it() {
        assert_eq!(tick_at_or_after(1_000_000_000, 1_000_000), 1000);
        assert_eq!(tick_at_or_after(1_000_000_001, 1_000_000), 1001);
        assert_eq!(tick_at_or_after(0, 100_000), 0);
    }
}
