//! Outputs to motion-platform controllers as a platform profile declares
//! them (`[output.NAME]` tables) or the command line names them
//! (`--output KIND:TO[,KEY=VALUE…]`): the declaration only, parsed
//! strictly. What a declaration means — the address resolved, the template
//! parsed, the rates checked against the loop — is built and checked by
//! `stations::outputs::spec` at start, with errors that name the key.
//!
//! ```toml
//! [output.hexapod]
//! kind = "moog"                 # moog | motion4sim-position | motion4sim-direct | template
//! to = "udp:192.168.1.10:991"   # udp:HOST:PORT | serial:PATH@BAUD (HOST:PORT = udp)
//! rate_hz = 60
//! ```

use std::collections::BTreeMap;

use serde::Deserialize;

/// One output as declared. Every key but `kind` and `to` is optional; the
/// defaults and the keys each kind takes are in `stations::outputs::spec`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputDecl {
    /// `moog`, `motion4sim-position`, `motion4sim-direct` or `template`.
    pub kind: String,
    /// `udp:HOST:PORT`, `HOST:PORT` (UDP), `PORT` (UDP on 127.0.0.1, the
    /// only default address) or `serial:PATH@BAUD`.
    pub to: String,
    /// UDP: the local address to send from (`HOST:PORT`; default any port
    /// on the interface towards `to`).
    pub from: Option<String>,
    /// Packets per second.
    pub rate_hz: Option<f64>,
    /// Moog: no valid answer for this long is a fault, ms.
    pub watchdog_ms: Option<f64>,
    /// Moog: this many malformed answers in a row are a fault.
    pub garbage_limit: Option<u32>,
    /// Moog: the controller must report engaged this long after START, s.
    pub engage_timeout_s: Option<f64>,
    /// Moog: the controller must report idle this long after PARK, s.
    pub park_timeout_s: Option<f64>,
    /// Moog: the controller's axes, `frd` (x forward, y right, z down) or
    /// `flu` (launchsim's own).
    pub axes: Option<String>,
    /// Moog: added to the heave sent, m (the controller's heave origin).
    pub heave_offset_m: Option<f64>,
    /// DOFs (`surge sway heave roll pitch yaw`) whose sign is flipped
    /// before encoding.
    #[serde(default)]
    pub invert: Vec<String>,
    /// Template: the frame (`stations::outputs::template`).
    pub frame: Option<String>,
    /// Template: bits per value, 1 to 32.
    pub bits: Option<u32>,
    /// Template: `binary` or `decimal`.
    pub encoding: Option<String>,
}

/// The `[output]` section: outputs by name.
pub type OutputSection = BTreeMap<String, OutputDecl>;

/// The keys of [`OutputDecl`], for messages.
pub const KEYS: &[&str] = &[
    "kind",
    "to",
    "from",
    "rate_hz",
    "watchdog_ms",
    "garbage_limit",
    "engage_timeout_s",
    "park_timeout_s",
    "axes",
    "heave_offset_m",
    "invert",
    "frame",
    "bits",
    "encoding",
];

/// A `--output` value could not be read: what and where.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("--output {spec:?}: {message}")]
pub struct CliError {
    /// The value as given.
    pub spec: String,
    /// What is wrong, naming the key.
    pub message: String,
}

impl OutputDecl {
    /// Reads a command-line output: `KIND:TO[,KEY=VALUE…]`. `TO` is
    /// `HOST:PORT`, `udp:HOST:PORT` or `serial:PATH@BAUD`; the keys are
    /// those of the profile's table; `frame=` must come last and takes the
    /// rest of the text (a template may hold commas). `invert=` takes DOF
    /// names joined by `+`.
    pub fn from_cli(spec: &str) -> Result<Self, CliError> {
        let bad = |message: String| CliError {
            spec: spec.to_string(),
            message,
        };
        let (head, frame) = match spec.find(",frame=") {
            Some(i) => (&spec[..i], Some(spec[i + 7..].to_string())),
            None => (spec, None),
        };
        let mut parts = head.split(',');
        let target = parts.next().unwrap_or_default();
        let (kind, to) = target
            .split_once(':')
            .ok_or_else(|| bad("expected KIND:TO, e.g. moog:127.0.0.1:991".into()))?;
        let mut d = OutputDecl {
            kind: kind.to_string(),
            to: to.to_string(),
            frame,
            ..Self::default()
        };
        let mut seen = Vec::new();
        for kv in parts {
            let (k, v) = kv
                .split_once('=')
                .ok_or_else(|| bad(format!("{kv:?}: expected KEY=VALUE")))?;
            let k = if k == "rate" { "rate_hz" } else { k };
            if seen.contains(&k) {
                return Err(bad(format!("{k} given twice")));
            }
            seen.push(k);
            let num = |v: &str| {
                v.parse::<f64>()
                    .map_err(|_| bad(format!("{k}: {v:?} is not a number")))
            };
            let int = |v: &str| {
                v.parse::<u32>()
                    .map_err(|_| bad(format!("{k}: {v:?} is not a whole number")))
            };
            match k {
                "from" => d.from = Some(v.to_string()),
                "rate_hz" => d.rate_hz = Some(num(v)?),
                "watchdog_ms" => d.watchdog_ms = Some(num(v)?),
                "garbage_limit" => d.garbage_limit = Some(int(v)?),
                "engage_timeout_s" => d.engage_timeout_s = Some(num(v)?),
                "park_timeout_s" => d.park_timeout_s = Some(num(v)?),
                "axes" => d.axes = Some(v.to_string()),
                "heave_offset_m" => d.heave_offset_m = Some(num(v)?),
                "invert" => d.invert = v.split('+').map(str::to_string).collect(),
                "bits" => d.bits = Some(int(v)?),
                "encoding" => d.encoding = Some(v.to_string()),
                _ => {
                    return Err(bad(format!(
                        "unknown key {k:?}; known: {}",
                        KEYS[2..].join(", ")
                    )));
                }
            }
        }
        Ok(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cli_outputs_read_like_the_profiles_tables() {
        let d = OutputDecl::from_cli("moog:127.0.0.1:991").expect("reads");
        assert_eq!((d.kind.as_str(), d.to.as_str()), ("moog", "127.0.0.1:991"));
        let d = OutputDecl::from_cli(
            "template:serial:/dev/ttyUSB0@115200,rate_hz=100,bits=10,invert=sway+yaw,frame=[A<Axis1a>],<13>",
        )
        .expect("reads");
        assert_eq!(d.to, "serial:/dev/ttyUSB0@115200");
        assert_eq!(d.rate_hz, Some(100.0));
        assert_eq!(d.bits, Some(10));
        assert_eq!(d.invert, ["sway", "yaw"]);
        assert_eq!(d.frame.as_deref(), Some("[A<Axis1a>],<13>"));
    }

    #[test]
    fn cli_errors_name_what_is_wrong() {
        let e = OutputDecl::from_cli("moog").expect_err("no target");
        assert!(e.to_string().contains("KIND:TO"), "{e}");
        let e = OutputDecl::from_cli("moog:1.2.3.4:5,rate_hz=fast").expect_err("bad number");
        assert!(e.to_string().contains("rate_hz"), "{e}");
        let e = OutputDecl::from_cli("moog:1.2.3.4:5,rate=50,rate_hz=60").expect_err("twice");
        assert!(e.to_string().contains("given twice"), "{e}");
        let e = OutputDecl::from_cli("moog:1.2.3.4:5,colour=red").expect_err("unknown key");
        assert!(e.to_string().contains("unknown key \"colour\""), "{e}");
    }

    #[test]
    fn the_profiles_section_is_strict() {
        let t: Result<OutputSection, _> =
            toml::from_str("[a]\nkind = \"moog\"\nto = \"x:1\"\nspeed = 3\n");
        let e = t.expect_err("unknown key").to_string();
        assert!(e.contains("speed"), "{e}");
    }
}
