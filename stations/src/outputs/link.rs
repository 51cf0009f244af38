//! An output's link to its controller: a connected UDP socket (answers read
//! without blocking) or a serial port (`serialport`, write only: the
//! serial protocols here have no answers).

use std::io::{ErrorKind, Write};
use std::net::{Ipv4Addr, SocketAddr, UdpSocket};
use std::time::Duration;

use super::spec::{OutputError, OutputSpec, Transport};

/// See the module documentation.
pub enum Link {
    /// UDP.
    Udp(UdpSocket),
    /// Serial.
    Serial(Box<dyn serialport::SerialPort>),
}

impl Link {
    /// Opens the link of `spec`; errors name the key (`to`, `from`).
    pub fn open(spec: &OutputSpec) -> Result<Self, OutputError> {
        let key = |k: &str| super::spec::key_of(&spec.origin, k);
        match &spec.transport {
            Transport::Udp { to, from } => {
                let local = from.unwrap_or_else(|| {
                    if to.ip().is_loopback() {
                        SocketAddr::from((Ipv4Addr::LOCALHOST, 0))
                    } else {
                        SocketAddr::from((Ipv4Addr::UNSPECIFIED, 0))
                    }
                });
                let s = UdpSocket::bind(local).map_err(|e| OutputError {
                    key: key("from"),
                    message: if e.kind() == ErrorKind::AddrInUse {
                        format!("{local}: port in use")
                    } else {
                        format!("cannot bind {local}: {e}")
                    },
                })?;
                s.connect(to).map_err(|e| OutputError {
                    key: key("to"),
                    message: format!("cannot reach {to}: {e}"),
                })?;
                s.set_nonblocking(true).map_err(|e| OutputError {
                    key: key("to"),
                    message: format!("socket: {e}"),
                })?;
                Ok(Self::Udp(s))
            }
            Transport::Serial { path, baud } => {
                if !std::path::Path::new(path).exists() {
                    return Err(OutputError {
                        key: key("to"),
                        message: format!("serial device {path} does not exist"),
                    });
                }
                let period = Duration::from_secs_f64(1.0 / spec.rate_hz);
                let p = serialport::new(path, *baud)
                    .timeout(period)
                    .open()
                    .map_err(|e| OutputError {
                        key: key("to"),
                        message: format!("cannot open serial device {path}: {e}"),
                    })?;
                Ok(Self::Serial(p))
            }
        }
    }

    /// Sends one packet.
    pub fn send(&mut self, packet: &[u8]) -> std::io::Result<()> {
        match self {
            Self::Udp(s) => {
                let n = s.send(packet)?;
                if n != packet.len() {
                    return Err(std::io::Error::new(
                        ErrorKind::WriteZero,
                        format!("{n} of {} bytes sent", packet.len()),
                    ));
                }
                Ok(())
            }
            Self::Serial(p) => p.write_all(packet),
        }
    }

    /// Every datagram waiting (UDP; nothing for serial), each to `f`.
    /// Returns the receive errors other than "nothing waiting" (a refused
    /// port reported by ICMP, say).
    pub fn receive(&mut self, buf: &mut [u8], mut f: impl FnMut(&[u8])) -> u64 {
        let Self::Udp(s) = self else { return 0 };
        let mut errors = 0;
        loop {
            match s.recv(buf) {
                Ok(n) => f(&buf[..n]),
                Err(e) if e.kind() == ErrorKind::WouldBlock => return errors,
                Err(_) => {
                    errors += 1;
                    if errors > 64 {
                        return errors;
                    }
                }
            }
        }
    }
}
