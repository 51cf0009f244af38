//! Real-time setup of the loop thread: SCHED_FIFO, `mlockall`, CPU affinity,
//! stack prefault, and a zero CPU wake-up latency request through
//! `/dev/cpu_dma_latency` (PM QoS; held while the report lives, as cyclictest
//! does — without it an idle CPU may sit in a deep idle state, or under a
//! hypervisor halt, and wake tens of microseconds late). Whatever is not granted is reported in one warning line
//! naming it, and the loop runs on without it.

/// What to ask for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RtConfig {
    /// SCHED_FIFO priority 1..=99; `None` keeps the default scheduler.
    pub fifo_priority: Option<i32>,
    /// Lock current and future memory (`mlockall(MCL_CURRENT | MCL_FUTURE)`).
    pub lock_memory: bool,
    /// Pin the loop thread to this CPU.
    pub cpu: Option<usize>,
    /// Touch this many bytes of stack up front so that the loop never faults a stack page in.
    pub prefault_stack_bytes: usize,
    /// Hold `/dev/cpu_dma_latency` at 0 µs for the run.
    pub zero_wakeup_latency: bool,
    /// Sleep until this long before each release, then spin on the clock
    /// to the release (0: sleep to the release). The core stays awake and
    /// the tick starts on time however slowly the host wakes a sleeping
    /// CPU, at the cost of this share of the loop's CPU (see
    /// [`crate::pacing::wait_until_ns`]).
    pub spin_ns: u64,
}

impl Default for RtConfig {
    fn default() -> Self {
        Self {
            fifo_priority: Some(80),
            lock_memory: true,
            cpu: None,
            prefault_stack_bytes: 256 * 1024,
            zero_wakeup_latency: true,
            spin_ns: 0,
        }
    }
}

impl RtConfig {
    /// No real-time measures at all (tests, offline runs).
    pub fn none() -> Self {
        Self {
            fifo_priority: None,
            lock_memory: false,
            cpu: None,
            prefault_stack_bytes: 0,
            zero_wakeup_latency: false,
            spin_ns: 0,
        }
    }
}

/// What was granted and what was not. Keep it alive for the run: it holds
/// the PM QoS request open.
#[derive(Debug, Default)]
pub struct RtReport {
    /// Granted measures, human readable.
    pub granted: Vec<String>,
    /// Measures asked for and not granted, with the OS's reason.
    pub not_granted: Vec<String>,
    /// For each of `not_granted`, the setting that grants it.
    pub remedies: Vec<&'static str>,
    pm_qos: Option<std::fs::File>,
}

/// What grants each measure (packaging/launchsim.service sets them all).
mod remedy {
    pub const MLOCK: &str = "mlockall needs LimitMEMLOCK=infinity in the systemd unit \
        (or `memlock unlimited` in /etc/security/limits.conf, or CAP_IPC_LOCK)";
    pub const AFFINITY: &str = "--cpu N must be a CPU the process may use: CPUAffinity= in the \
        unit (or the cpuset of its cgroup, taskset) must include it";
    pub const FIFO: &str = "SCHED_FIFO needs LimitRTPRIO= at least the priority in the unit (or \
        `rtprio 99` in /etc/security/limits.conf, or CAP_SYS_NICE); under cgroup v2 with \
        RT group scheduling the service's cgroup also needs an RT budget";
    pub const DMA: &str = "/dev/cpu_dma_latency is root's by default: run as root, or give the \
        service's group write access with a udev rule (packaging/99-launchsim.rules)";
}

impl RtReport {
    /// One warning line naming everything not granted, or `None`.
    pub fn warning(&self) -> Option<String> {
        if self.not_granted.is_empty() {
            None
        } else {
            Some(format!(
                "warning: real-time setup incomplete, running on without: {}. To grant it: {}",
                self.not_granted.join("; "),
                self.remedies.join("; ")
            ))
        }
    }
}

fn errno_text() -> String {
    std::io::Error::last_os_error().to_string()
}

#[inline(never)]
fn prefault(bytes: usize) {
    // 16 KiB at a time, recursively, so that the compiler cannot fold it.
    const CHUNK: usize = 16 * 1024;
    let mut buf = [0u8; CHUNK];
    std::hint::black_box(&mut buf);
    if bytes > CHUNK {
        prefault(bytes - CHUNK);
    }
}

/// The heap's size and what of it is in use (glibc's `mallinfo2`), bytes.
pub fn heap_usage() -> (usize, usize) {
    // SAFETY: mallinfo2 reads the allocator's statistics.
    let m = unsafe { libc::mallinfo2() };
    (m.arena, m.uordblks)
}

/// Applies `cfg` to the calling thread. Call it on the loop thread before the loop.
pub fn apply(cfg: &RtConfig) -> RtReport {
    let mut r = RtReport::default();
    if cfg.lock_memory {
        // SAFETY: plain syscall with constant flags.
        let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        if rc == 0 {
            r.granted.push("mlockall".into());
        } else {
            r.not_granted.push(format!("mlockall ({})", errno_text()));
            r.remedies.push(remedy::MLOCK);
        }
    }
    if let Some(cpu) = cfg.cpu {
        // SAFETY: cpu_set_t is plain data; CPU_SET bounds are checked below.
        let rc = unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            if cpu >= libc::CPU_SETSIZE as usize {
                -1
            } else {
                libc::CPU_SET(cpu, &mut set);
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set)
            }
        };
        if rc == 0 {
            r.granted.push(format!("affinity to CPU {cpu}"));
        } else {
            r.not_granted
                .push(format!("affinity to CPU {cpu} ({})", errno_text()));
            r.remedies.push(remedy::AFFINITY);
        }
    }
    if let Some(prio) = cfg.fifo_priority {
        let param = libc::sched_param {
            sched_priority: prio,
        };
        // SAFETY: pthread_self is always valid; param is a valid struct.
        let rc =
            unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
        if rc == 0 {
            r.granted.push(format!("SCHED_FIFO priority {prio}"));
        } else {
            r.not_granted.push(format!(
                "SCHED_FIFO priority {prio} ({})",
                std::io::Error::from_raw_os_error(rc)
            ));
            r.remedies.push(remedy::FIFO);
        }
    }
    if cfg.zero_wakeup_latency {
        use std::io::Write;
        match std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/cpu_dma_latency")
            .and_then(|mut f| f.write_all(&0i32.to_ne_bytes()).map(|()| f))
        {
            Ok(f) => {
                r.pm_qos = Some(f);
                r.granted.push("cpu_dma_latency 0 µs".into());
            }
            Err(e) => {
                r.not_granted.push(format!("cpu_dma_latency 0 µs ({e})"));
                r.remedies.push(remedy::DMA);
            }
        }
    }
    if cfg.spin_ns > 0 {
        r.granted.push(format!(
            "spin {} µs before each release",
            cfg.spin_ns / 1_000
        ));
    }
    if cfg.prefault_stack_bytes > 0 {
        prefault(cfg.prefault_stack_bytes);
        r.granted.push(format!(
            "stack prefault {} KiB",
            cfg.prefault_stack_bytes / 1024
        ));
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_impossible_cpu_is_reported_not_fatal() {
        let cfg = RtConfig {
            cpu: Some(100_000),
            ..RtConfig::none()
        };
        let r = std::thread::spawn(move || apply(&cfg))
            .join()
            .expect("thread");
        assert_eq!(r.not_granted.len(), 1);
        let w = r.warning().expect("warning");
        assert!(w.contains("affinity to CPU 100000"), "{w}");
        assert!(w.contains("CPUAffinity="), "names the unit setting: {w}");
    }

    #[test]
    fn nothing_asked_nothing_warned() {
        assert_eq!(apply(&RtConfig::none()).warning(), None);
    }
}
