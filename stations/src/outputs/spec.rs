//! An output's declaration ([`motion_profiles::output::OutputDecl`]) made
//! into what its thread runs, checked at start: every error names the key
//! (`output.NAME.KEY` of the platform profile, or `--output N: KEY`).
//!
//! Defaults, decided (the issue and the protocols' sources are silent):
//! - `rate_hz`: Moog 60 (its documented rate); the others 100 (assumed: the
//!   rate SimTools-class software commonly sends at). At most half the loop's
//!   rate (a sample is the gate's output between two ticks).
//! - `watchdog_ms` 250 (15 packets at 60 Hz: long against one lost datagram,
//!   short against a platform left moving), at least four periods.
//! - `garbage_limit` 5 malformed answers in a row.
//! - `engage_timeout_s` 30 and `park_timeout_s` 30 (assumed: a hexapod
//!   rises and settles in seconds; MCIS waits 1200 of its 120 Hz ticks,
//!   10 s, for engaged: we allow the platform's own slower profiles).
//! - Moog `axes = "frd"`: the controller's DOFs taken as x forward, y right,
//!   z down (the aerospace convention of flight-simulator hexapods;
//!   unconfirmed without Moog's manual, so it is a key). `heave_offset_m` 0.

use std::net::{SocketAddr, ToSocketAddrs};
use std::time::Duration;

use motion_profiles::output::OutputDecl;
use rt_core::cueing::DOF_NAMES;

use super::template::{Encoding, Template, TemplateError};

/// An output that cannot be started: the key and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct OutputError {
    /// `output.NAME.KEY` or `--output N: KEY`.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

/// What an output speaks.
#[derive(Clone, Debug, PartialEq)]
pub enum Protocol {
    /// Moog 6DOF2000E-class, DOF mode.
    Moog(MoogOptions),
    /// motion4sim Position mode (pose in mm and degrees).
    M4sPosition,
    /// motion4sim Direct mode (six actuators, 24 bits each).
    M4sDirect,
    /// A user-defined frame.
    Template(Template),
}

/// The Moog output's keys.
#[derive(Clone, Debug, PartialEq)]
pub struct MoogOptions {
    /// No valid answer for this long is a fault.
    pub watchdog: Duration,
    /// Malformed answers in a row that are a fault.
    pub garbage_limit: u32,
    /// START to engaged at most.
    pub engage_timeout: Duration,
    /// PARK to idle at most.
    pub park_timeout: Duration,
    /// The controller's axes are x forward, y right, z down.
    pub frd: bool,
    /// Added to the heave sent, m.
    pub heave_offset_m: f64,
}

/// Where packets go.
#[derive(Clone, Debug, PartialEq)]
pub enum Transport {
    /// UDP to `to`, from `from` (or an ephemeral port).
    Udp {
        /// Destination.
        to: SocketAddr,
        /// Local address, if given.
        from: Option<SocketAddr>,
    },
    /// A serial port.
    Serial {
        /// Device path.
        path: String,
        /// Baud rate.
        baud: u32,
    },
}

impl std::fmt::Display for Transport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Udp { to, .. } => write!(f, "udp {to}"),
            Self::Serial { path, baud } => write!(f, "serial {path} at {baud} Bd"),
        }
    }
}

/// An output, ready to start.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputSpec {
    /// Its name (the table's, or `--output N`).
    pub name: String,
    /// Where its keys came from, for messages (`output.NAME` or `--output N`).
    pub origin: String,
    /// The protocol.
    pub protocol: Protocol,
    /// The link.
    pub transport: Transport,
    /// Packets per second.
    pub rate_hz: f64,
    /// Per DOF (surge, sway, heave, roll, pitch, yaw): flip the sign.
    pub invert: [bool; 6],
}

impl OutputSpec {
    /// The protocol's name as in `kind`.
    pub fn kind(&self) -> &'static str {
        match self.protocol {
            Protocol::Moog(_) => "moog",
            Protocol::M4sPosition => "motion4sim-position",
            Protocol::M4sDirect => "motion4sim-direct",
            Protocol::Template(_) => "template",
        }
    }

    /// Checks a declaration for a loop of `loop_hz`. `origin` prefixes
    /// every key in errors (`output.hexapod` or `--output 1`).
    pub fn build(
        name: &str,
        origin: &str,
        d: &OutputDecl,
        loop_hz: f64,
    ) -> Result<Self, OutputError> {
        let key = |k: &str| key_of(origin, k);
        let bad = |k: &str, message: String| OutputError {
            key: key(k),
            message,
        };
        let moog = d.kind == "moog";
        let template = d.kind == "template";
        let only = |k: &str, set: bool, kinds: &str| {
            if set {
                Err(bad(k, format!("only for {kinds} outputs, not {}", d.kind)))
            } else {
                Ok(())
            }
        };
        for (k, set) in [
            ("watchdog_ms", d.watchdog_ms.is_some()),
            ("garbage_limit", d.garbage_limit.is_some()),
            ("engage_timeout_s", d.engage_timeout_s.is_some()),
            ("park_timeout_s", d.park_timeout_s.is_some()),
            ("axes", d.axes.is_some()),
            ("heave_offset_m", d.heave_offset_m.is_some()),
        ] {
            if !moog {
                only(k, set, "moog")?;
            }
        }
        for (k, set) in [
            ("frame", d.frame.is_some()),
            ("bits", d.bits.is_some()),
            ("encoding", d.encoding.is_some()),
        ] {
            if !template {
                only(k, set, "template")?;
            }
        }
        let rate_hz = d.rate_hz.unwrap_or(if moog { 60.0 } else { 100.0 });
        if !(rate_hz.is_finite() && rate_hz >= 1.0 && rate_hz <= loop_hz / 2.0) {
            return Err(bad(
                "rate_hz",
                format!(
                    "{rate_hz} Hz: must lie in [1, {}] Hz (half the loop's rate)",
                    loop_hz / 2.0
                ),
            ));
        }
        let period = 1.0 / rate_hz;
        let secs = |k: &str, v: Option<f64>, default: f64, min: f64| {
            let v = v.unwrap_or(default);
            if v.is_finite() && v >= min && v <= 3600.0 {
                Ok(Duration::from_secs_f64(v))
            } else {
                Err(bad(k, format!("{v}: must lie in [{min:.3}, 3600] s")))
            }
        };
        let protocol = match d.kind.as_str() {
            "moog" => {
                let watchdog = secs(
                    "watchdog_ms",
                    d.watchdog_ms.map(|ms| ms / 1e3),
                    0.25,
                    4.0 * period,
                )
                .map_err(|e| OutputError {
                    message: format!("{} (four packet periods at least)", e.message),
                    ..e
                })?;
                let garbage_limit = d.garbage_limit.unwrap_or(5);
                if garbage_limit == 0 {
                    return Err(bad("garbage_limit", "0: at least 1".into()));
                }
                let frd = match d.axes.as_deref().unwrap_or("frd") {
                    "frd" => true,
                    "flu" => false,
                    other => return Err(bad("axes", format!("{other:?}: frd or flu"))),
                };
                let heave_offset_m = d.heave_offset_m.unwrap_or(0.0);
                if !(heave_offset_m.is_finite() && heave_offset_m.abs() <= 2.0) {
                    return Err(bad(
                        "heave_offset_m",
                        format!("{heave_offset_m}: must lie in [-2, 2] m"),
                    ));
                }
                Protocol::Moog(MoogOptions {
                    watchdog,
                    garbage_limit,
                    engage_timeout: secs("engage_timeout_s", d.engage_timeout_s, 30.0, 0.1)?,
                    park_timeout: secs("park_timeout_s", d.park_timeout_s, 30.0, 0.1)?,
                    frd,
                    heave_offset_m,
                })
            }
            "motion4sim-position" => Protocol::M4sPosition,
            "motion4sim-direct" => Protocol::M4sDirect,
            "template" => {
                let frame = d
                    .frame
                    .as_deref()
                    .ok_or_else(|| bad("frame", "a template output needs its frame".into()))?;
                let encoding: Encoding = d
                    .encoding
                    .as_deref()
                    .unwrap_or("binary")
                    .parse()
                    .map_err(|e| bad("encoding", format!("{e}")))?;
                let bits = d.bits.unwrap_or(8);
                Protocol::Template(Template::parse(frame, bits, encoding).map_err(|e| {
                    let k = match e {
                        TemplateError::BitDepth(_) => "bits",
                        _ => "frame",
                    };
                    bad(k, e.to_string())
                })?)
            }
            other => {
                return Err(bad(
                    "kind",
                    format!(
                        "unknown output kind {other:?}; known: moog, motion4sim-position, motion4sim-direct, template"
                    ),
                ));
            }
        };
        let transport = transport(&d.to, d.from.as_deref(), &bad)?;
        if moog && matches!(transport, Transport::Serial { .. }) {
            return Err(bad("to", "the Moog speaks UDP only".into()));
        }
        // The Moog's axes and heave origin are not confirmed by a manual
        // here: a real controller (not on this host) must have them stated.
        if let Transport::Udp { to, .. } = &transport
            && moog
            && !to.ip().is_loopback()
        {
            for (k, set) in [
                ("axes", d.axes.is_some()),
                ("heave_offset_m", d.heave_offset_m.is_some()),
            ] {
                if !set {
                    return Err(bad(
                        k,
                        format!(
                            "required for a controller at {to}: the Moog's axes and heave origin are unconfirmed (README, Outputs); state them"
                        ),
                    ));
                }
            }
        }
        // A serial line must carry the packets at the rate (10 bits a byte).
        if let Transport::Serial { baud, .. } = &transport {
            let len = match &protocol {
                Protocol::M4sPosition => super::motion4sim::POSITION_LEN,
                Protocol::M4sDirect => super::motion4sim::DIRECT_LEN,
                Protocol::Template(t) => t.max_len(),
                Protocol::Moog(_) => super::moog::COMMAND_LEN,
            };
            let needed = len as f64 * 10.0 * rate_hz * 1.25;
            if f64::from(*baud) < needed {
                return Err(bad(
                    "to",
                    format!(
                        "{baud} Bd cannot carry {len}-byte packets at {rate_hz} Hz: at least {} Bd (10 bits a byte, 25 % spare)",
                        needed.ceil()
                    ),
                ));
            }
        }
        // Signs flip on the pose: an output that sends only actuator
        // lengths has none to flip.
        let pose_free = match &protocol {
            Protocol::M4sDirect => true,
            Protocol::Template(t) => !t.uses_dofs(),
            _ => false,
        };
        if pose_free && !d.invert.is_empty() {
            return Err(bad(
                "invert",
                "this output sends actuator lengths only: nothing to invert".into(),
            ));
        }
        let mut invert = [false; 6];
        for n in &d.invert {
            let i = DOF_NAMES.iter().position(|d| d == n).ok_or_else(|| {
                bad(
                    "invert",
                    format!("unknown DOF {n:?}; known: {}", DOF_NAMES.join(", ")),
                )
            })?;
            invert[i] = true;
        }
        Ok(Self {
            name: name.to_string(),
            origin: origin.to_string(),
            protocol,
            transport,
            rate_hz,
            invert,
        })
    }
}

/// A key as errors name it: `output.NAME.KEY` for a profile's table,
/// `--output N: KEY` for the command line's.
pub fn key_of(origin: &str, k: &str) -> String {
    if origin.starts_with("--") {
        format!("{origin}: {k}")
    } else {
        format!("{origin}.{k}")
    }
}

fn resolve(
    k: &str,
    text: &str,
    bad: &dyn Fn(&str, String) -> OutputError,
) -> Result<SocketAddr, OutputError> {
    let mut addrs = text
        .to_socket_addrs()
        .map_err(|e| bad(k, format!("address {text:?} does not resolve: {e}")))?;
    let a = addrs
        .find(SocketAddr::is_ipv4)
        .or_else(|| text.to_socket_addrs().ok().and_then(|mut a| a.next()))
        .ok_or_else(|| bad(k, format!("address {text:?} does not resolve")))?;
    Ok(a)
}

fn transport(
    to: &str,
    from: Option<&str>,
    bad: &dyn Fn(&str, String) -> OutputError,
) -> Result<Transport, OutputError> {
    if let Some(rest) = to.strip_prefix("serial:") {
        if from.is_some() {
            return Err(bad("from", "only for UDP outputs".into()));
        }
        let (path, baud) = rest.rsplit_once('@').ok_or_else(|| {
            bad(
                "to",
                format!("{to:?}: expected serial:PATH@BAUD, e.g. serial:/dev/ttyUSB0@115200"),
            )
        })?;
        let baud: u32 = baud
            .parse()
            .ok()
            .filter(|b| (50..=4_000_000).contains(b))
            .ok_or_else(|| bad("to", format!("baud rate {baud:?}: 50 to 4000000")))?;
        if path.is_empty() {
            return Err(bad("to", "no device path".into()));
        }
        return Ok(Transport::Serial {
            path: path.to_string(),
            baud,
        });
    }
    let addr = to.strip_prefix("udp:").unwrap_or(to);
    // A port alone is on this host: the only default address there is.
    let local;
    let addr = if addr.parse::<u16>().is_ok() {
        local = format!("127.0.0.1:{addr}");
        local.as_str()
    } else {
        addr
    };
    if addr
        .rsplit_once(':')
        .is_none_or(|(_, p)| p.parse::<u16>().is_err())
    {
        return Err(bad(
            "to",
            format!("{to:?}: expected udp:HOST:PORT, HOST:PORT or serial:PATH@BAUD"),
        ));
    }
    let to = resolve("to", addr, bad)?;
    if to.port() == 0 {
        return Err(bad("to", "port 0: name the controller's port".into()));
    }
    let from = from.map(|f| resolve("from", f, bad)).transpose()?;
    Ok(Transport::Udp { to, from })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decl(kind: &str, to: &str) -> OutputDecl {
        OutputDecl {
            kind: kind.into(),
            to: to.into(),
            ..OutputDecl::default()
        }
    }

    fn err(d: &OutputDecl) -> OutputError {
        OutputSpec::build("x", "output.x", d, 1000.0).expect_err("refused")
    }

    #[test]
    fn a_moog_on_loopback_takes_its_defaults() {
        let s = OutputSpec::build("m", "--output 1", &decl("moog", "127.0.0.1:991"), 1000.0)
            .expect("builds");
        assert_eq!(s.rate_hz, 60.0);
        let Protocol::Moog(m) = &s.protocol else {
            panic!("moog")
        };
        assert!(m.frd);
        assert_eq!(m.watchdog, Duration::from_millis(250));
        // A port alone is on this host: the only default address.
        for to in ["127.0.0.1:991", "991", "udp:991"] {
            let s =
                OutputSpec::build("m", "--output 1", &decl("moog", to), 1000.0).expect("builds");
            assert_eq!(
                s.transport,
                Transport::Udp {
                    to: "127.0.0.1:991".parse().expect("addr"),
                    from: None
                }
            );
        }
    }

    #[test]
    fn bad_declarations_name_their_key() {
        let e = err(&decl("hexapod9000", "127.0.0.1:1"));
        assert_eq!(e.key, "output.x.kind");
        assert!(e.message.contains("unknown output kind"), "{e}");
        let e = err(&decl("moog", "no-such-host.invalid:991"));
        assert_eq!(e.key, "output.x.to");
        assert!(e.message.contains("does not resolve"), "{e}");
        let e = err(&decl("moog", "127.0.0.1"));
        assert_eq!(e.key, "output.x.to");
        let e = err(&decl("moog", "serial:/dev/ttyS0@9600"));
        assert!(e.message.contains("UDP only"), "{e}");
        let e = err(&decl("motion4sim-direct", "serial:/dev/ttyS0@fast"));
        assert!(e.message.contains("baud"), "{e}");
        let mut d = decl("template", "127.0.0.1:5000");
        d.frame = Some("<Axis1a><Foo>".into());
        let e = err(&d);
        assert_eq!(e.key, "output.x.frame");
        assert!(e.message.contains("<Foo>"), "{e}");
        d.frame = Some("<Axis1a>".into());
        d.bits = Some(33);
        let e = err(&d);
        assert_eq!(e.key, "output.x.bits");
        let mut d = decl("moog", "127.0.0.1:991");
        d.rate_hz = Some(600.0);
        assert_eq!(err(&d).key, "output.x.rate_hz");
        d.rate_hz = None;
        d.watchdog_ms = Some(20.0);
        assert_eq!(err(&d).key, "output.x.watchdog_ms");
        let mut d = decl("motion4sim-position", "127.0.0.1:991");
        d.watchdog_ms = Some(500.0);
        assert!(err(&d).message.contains("only for moog"));
        d.watchdog_ms = None;
        d.invert = vec!["wobble".into()];
        assert_eq!(err(&d).key, "output.x.invert");
        let mut d = decl("motion4sim-direct", "127.0.0.1:5000");
        d.invert = vec!["sway".into()];
        assert!(err(&d).message.contains("nothing to invert"), "{}", err(&d));
        let d = decl("motion4sim-position", "serial:/dev/ttyS0@9600");
        let e = err(&d);
        assert!(
            e.message.contains("cannot carry 36-byte packets at 100 Hz"),
            "{e}"
        );
        let e = err(&decl("moog", "192.0.2.1:991"));
        assert_eq!(e.key, "output.x.axes");
        let mut d = decl("moog", "192.0.2.1:991");
        d.axes = Some("frd".into());
        assert_eq!(err(&d).key, "output.x.heave_offset_m");
        d.heave_offset_m = Some(0.0);
        assert!(OutputSpec::build("x", "output.x", &d, 1000.0).is_ok());
    }
}
