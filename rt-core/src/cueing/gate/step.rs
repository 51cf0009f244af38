//! One tick of the gate: the wanted jerk, blends of it with the brake's,
//! the brake, a planned state or a descent, whichever the drive and the
//! checks allow.

use super::Gate;
use super::axis::Axis;
use super::types::{AxisState, Drive, GateReport, Span};

impl Gate {
    /// One tick. No allocation; bounded work (at most 2·6 + 2·6 braking
    /// checks of at most the brake bound's steps and two descent
    /// certificates of at most 48 length evaluations each; the brake's own
    /// check is reused from the tick that accepted the present state).
    pub fn step(&mut self, drive: Drive) -> GateReport {
        match drive {
            Drive::Track(t) => self.step_towards(|ax, s, i| ax.track_jerk(s, &t[i])),
            Drive::SoftStop => self.step_towards(|ax, s, _| {
                let j = ax.soft_jerk(s);
                (j, false)
            }),
            Drive::Brake => self.brake(),
            Drive::Plan(next) => self.step_plan(next),
            Drive::Descend(next) => {
                let l = self.geometry.lengths(&next.map(|s| s.p));
                let report = GateReport {
                    unproven: !self.rates_ok(&l),
                    ..GateReport::default()
                };
                self.state = *next;
                self.history = [l, self.history[0], self.history[1]];
                report
            }
        }
    }

    /// The brake's step: it follows the trajectory certified for the present
    /// state (span, strokes and descent unchanged).
    fn brake(&mut self) -> GateReport {
        let next: [AxisState; 6] = std::array::from_fn(|i| {
            self.axes[i].integrate(self.state[i], self.axes[i].brake_jerk(self.state[i]))
        });
        let l = self.geometry.lengths(&next.map(|s| s.p));
        let report = GateReport {
            braked_dofs: 0x3f,
            unproven: !self.rates_ok(&l),
            ..GateReport::default()
        };
        self.state = next;
        self.history = [l, self.history[0], self.history[1]];
        report
    }

    /// A planned state, accepted if it passes every check; the brake if not.
    fn step_plan(&mut self, next: &[AxisState; 6]) -> GateReport {
        let mut stop = [Span::default(); 6];
        for i in 0..6 {
            match self.axes[i].safe(next[i], self.state[i].p) {
                Some(s) => stop[i] = s,
                None => {
                    return GateReport {
                        plan_refused: true,
                        ..self.brake()
                    };
                }
            }
        }
        let l = self.geometry.lengths(&next.map(|s| s.p));
        match self.actuators_ok(&l, &stop) {
            Ok((cert, descent)) => {
                self.span = stop;
                self.cert = cert;
                self.descent = descent;
                self.state = *next;
                self.history = [l, self.history[0], self.history[1]];
                GateReport::default()
            }
            Err(_) => GateReport {
                plan_refused: true,
                ..self.brake()
            },
        }
    }

    /// One tick towards the jerks `want(axis, state, i)` gives (with whether
    /// a limit cut them), as closely as the checks allow.
    fn step_towards(
        &mut self,
        want: impl Fn(&Axis, AxisState, usize) -> (f64, bool),
    ) -> GateReport {
        let mut report = GateReport::default();
        let mut jb = [0.0; 6];
        let mut jd = [0.0; 6];
        let mut lam = [0.0; 6];
        // The brake's step and, for free, its span: the brake from the
        // present state follows the trajectory already checked for it.
        let mut brake = self.state;
        let mut next = self.state;
        let mut stop = self.span;
        for i in 0..6 {
            let ax = &self.axes[i];
            let s = self.state[i];
            jb[i] = ax.brake_jerk(s);
            brake[i] = ax.integrate(s, jb[i]);
            let (j, cut) = want(ax, s, i);
            jd[i] = j;
            if cut {
                report.limited_dofs |= 1 << i;
            }
            (lam[i], next[i], stop[i]) = (0.0, brake[i], self.span[i]);
            for l in [1.0, 0.5] {
                let n = ax.integrate(s, jb[i] + l * (jd[i] - jb[i]));
                if let Some(t) = ax.safe(n, s.p) {
                    (lam[i], next[i], stop[i]) = (l, n, t);
                    break;
                }
            }
            if lam[i] < 1.0 {
                report.limited_dofs |= 1 << i;
                report.braked_dofs |= 1 << i;
            }
        }
        let first = (next, stop);
        let lengths = |n: &[AxisState; 6]| self.geometry.lengths(&n.map(|s| s.p));
        let mut l_next = lengths(&next);
        let mut cert = self.actuators_ok(&l_next, &stop);
        if let Err(fail) = cert {
            report.actuator_limited = true;
            // First hold only the axes whose step pushes an actuator that is
            // at an end further out (the others go on: a platform against
            // one end can still wash out along the rest); then scale every
            // step back towards the brake.
            let pose = self.pose();
            let l0 = self.history[0];
            let mut hold = [false; 6];
            for (j, hj) in hold.iter_mut().enumerate() {
                let d = next[j].p - self.state[j].p;
                if d == 0.0 {
                    continue;
                }
                let mut q = pose;
                q[j] += d;
                let lq = self.geometry.lengths(&q);
                *hj = (0..6).any(|i| match fail[i] {
                    1 => lq[i] > l0[i],
                    -1 => lq[i] < l0[i],
                    2 => true,
                    _ => false,
                });
            }
            let any_hold = hold.iter().any(|h| *h) && !hold.iter().all(|h| *h);
            let tries: [(f64, bool); 4] = [(1.0, true), (0.5, true), (0.5, false), (0.0, false)];
            for (mu, masked) in tries {
                if masked && !any_hold {
                    continue;
                }
                for i in 0..6 {
                    let l = if masked && hold[i] { 0.0 } else { mu * lam[i] };
                    (next[i], stop[i]) = if l == lam[i] {
                        (first.0[i], first.1[i])
                    } else if l == 0.0 {
                        (brake[i], self.span[i])
                    } else {
                        let ax = &self.axes[i];
                        let s = self.state[i];
                        let n = ax.integrate(s, jb[i] + l * (jd[i] - jb[i]));
                        match ax.safe(n, s.p) {
                            Some(t) => (n, t),
                            None => (brake[i], self.span[i]),
                        }
                    };
                }
                if mu == 0.0 {
                    // The brake follows the trajectory certified last tick;
                    // its strokes and descent are that certificate's. Its
                    // rates rest on the load-time check that the DOF limits
                    // cannot drive an actuator past its own: count it if
                    // they do.
                    report.braked_dofs = 0x3f;
                    l_next = lengths(&next);
                    report.unproven |= !self.rates_ok(&l_next);
                    cert = Err([0; 6]);
                    break;
                }
                l_next = lengths(&next);
                cert = self.actuators_ok(&l_next, &stop);
                if cert.is_ok() {
                    break;
                }
            }
        }
        self.span = stop;
        if let Ok((c, d)) = cert {
            self.cert = c;
            self.descent = d;
        }
        self.state = next;
        self.history = [l_next, self.history[0], self.history[1]];
        report
    }
}
