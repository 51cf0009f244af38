//! The rate limit of the intake: a token bucket per sender (up to
//! [`MAX_SENDER_BUCKETS`], one shared by any further ones) and the
//! one-second flood window whose silent rejections [`Intake::poll`]
//! reports in one `FLOOD` event.

use std::sync::atomic::Ordering;

use rt_core::time::{NS_PER_S, format_ns_as_s};

use super::state::{Bucket, Intake};
use crate::wire::{EventRecord, event_kind, reason};

/// Rate-limited rejections that get an event each per one-second window.
pub const EVENTS_PER_FLOOD_WINDOW: u64 = 20;
/// Senders with a rate bucket of their own.
pub const MAX_SENDER_BUCKETS: usize = 64;

/// Bucket key of senders beyond [`MAX_SENDER_BUCKETS`].
const SHARED_BUCKET: u64 = u64::MAX;

impl Intake {
    pub(super) fn take_token(&mut self, sender: u64, now_ns: u64) -> bool {
        if !self.buckets.contains_key(&sender) && self.buckets.len() >= MAX_SENDER_BUCKETS {
            // A bucket idle long enough to be full again holds nothing: forget it.
            let full_after_ns = (self.cfg.burst as u64).saturating_mul(1_000_000_000)
                / (self.cfg.rate_per_s as u64).max(1);
            self.buckets.retain(|&k, b| {
                k == SHARED_BUCKET || now_ns.saturating_sub(b.last_ns) < full_after_ns
            });
        }
        let key = if self.buckets.contains_key(&sender) || self.buckets.len() < MAX_SENDER_BUCKETS {
            sender
        } else {
            SHARED_BUCKET
        };
        let (rate, burst) = (self.cfg.rate_per_s as f64, self.cfg.burst as f64);
        let b = self.buckets.entry(key).or_insert(Bucket {
            tokens: burst,
            last_ns: now_ns,
        });
        let elapsed = now_ns.saturating_sub(b.last_ns);
        b.last_ns = now_ns;
        b.tokens = (b.tokens + elapsed as f64 * rate / 1e9).min(burst);
        if b.tokens >= 1.0 {
            b.tokens -= 1.0;
            true
        } else {
            false
        }
    }

    /// Emits the flood summary of the window that ended, if any. Call
    /// regularly (the control thread does every iteration).
    pub fn poll(&mut self, now_ns: u64, out: &mut impl FnMut(EventRecord)) {
        if now_ns.saturating_sub(self.window_start_ns) < NS_PER_S {
            return;
        }
        if self.window_limited > EVENTS_PER_FLOOD_WINDOW {
            let silent = self.window_limited - EVENTS_PER_FLOOD_WINDOW;
            let mut e = EventRecord {
                kind: event_kind::FLOOD,
                tick: self.progress.load(Ordering::Relaxed),
                reason: reason::RATE_LIMITED,
                count: silent,
                ..EventRecord::default()
            };
            e.set_text(&format!(
                "{silent} more commands rejected in {} with no event each: over {}/s (burst {})",
                format_ns_as_s(now_ns - self.window_start_ns),
                self.cfg.rate_per_s,
                self.cfg.burst
            ));
            out(e);
        }
        self.window_start_ns = now_ns;
        self.window_limited = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{apply_all, intake, submit};
    use super::*;
    use crate::wire::{CommandRecord, command_kind, timing};

    #[test]
    fn idle_senders_give_their_rate_bucket_back() {
        let (mut i, rx, _) = intake(100_000);
        // 64 one-shot senders, then a flooder, then a new operator later.
        for s in 0..MAX_SENDER_BUCKETS as u64 {
            let r = CommandRecord::new(command_kind::ABORT, 1000 + s, 1, timing::NOW, 0);
            assert!(submit(&mut i, &r, s).is_empty());
            apply_all(&mut i, &rx);
        }
        let t = 2_000_000_000;
        for k in 0..1000 {
            let r = CommandRecord::new(command_kind::ABORT, 7, k, timing::NOW, 0);
            submit(&mut i, &r, t + k);
            apply_all(&mut i, &rx);
        }
        let op = CommandRecord::new(command_kind::ABORT, 99, 1, timing::NOW, 0);
        assert!(
            submit(&mut i, &op, t + 2_000).is_empty(),
            "the operator gets through"
        );
        while rx.pop().is_some() {}
    }

    #[test]
    fn a_flood_is_rate_limited_and_summarised() {
        let (mut i, rx, _) = intake(100_000);
        let r = CommandRecord::new(command_kind::ABORT, 1, 1, timing::NOW, 0);
        let mut events = Vec::new();
        // 10 000 commands within 10 ms.
        for k in 0..10_000u64 {
            i.submit(&r, k * 1_000, &mut |e| events.push(e));
            apply_all(&mut i, &rx);
        }
        i.poll(2_000_000_000, &mut |e| events.push(e));
        let s = i.stats();
        assert_eq!(s.received, 10_000);
        // Burst 100 plus 1000/s over 10 ms = 10 more.
        assert!((100..=111).contains(&s.forwarded), "{s:?}");
        assert_eq!(s.rate_limited, 10_000 - s.forwarded);
        let individual = events
            .iter()
            .filter(|e| e.kind == event_kind::REJECTED)
            .count() as u64;
        assert_eq!(individual, EVENTS_PER_FLOOD_WINDOW);
        let flood: Vec<_> = events
            .iter()
            .filter(|e| e.kind == event_kind::FLOOD)
            .collect();
        assert_eq!(flood.len(), 1);
        assert_eq!(flood[0].count + individual, s.rate_limited);
        let text = flood[0].text();
        assert!(text.ends_with("over 1000/s (burst 100)"), "whole: {text}");
        // Another sender is not locked out by the flood.
        let other = CommandRecord::new(command_kind::ABORT, 2, 1, timing::NOW, 0);
        assert!(submit(&mut i, &other, 2_000_000_001).is_empty());
        assert_eq!(i.stats().forwarded, s.forwarded + 1);
    }
}
