//! `launchsim sim`: the same executive, the same commands, a virtual clock,
//! as fast as the CPU allows.

use std::path::Path;

use bridges::drain::Consumer;
use motion_profiles::ModelVisitor;
use rt_core::command::{Event, Handoff, command_queue};
use rt_core::cueing::Cueing;
use rt_core::executive::Executive;
use rt_core::{CommandKind, LoopStats, Model, MotionFrame};

use crate::collector::{Collector, finish_report};
use crate::error::Result;
use crate::plan::{Plan, cueing, schedule_commands};

struct OfflineJob {
    plan_ticks: u64,
    commands: Vec<(u64, CommandKind)>,
    cueing: Cueing,
    collector: Collector,
}

impl ModelVisitor for OfflineJob {
    type Output = Result<(LoopStats, Collector)>;

    fn visit<M: Model + 'static>(mut self, model: M) -> Self::Output {
        let events = Handoff::<Event>::new(4096);
        let (tx, rx) = command_queue(256);
        schedule_commands(&tx, &self.commands)?;
        let mut exec = Executive::new(model, self.plan_ticks - 1, Some(rx), events.clone())
            .with_platform(self.cueing)?;
        // Offline there is no loop thread to protect: the sink hands each
        // frame straight to the collector, after the events of its tick.
        struct Direct<'a> {
            collector: &'a mut Collector,
            events: &'a Handoff<Event>,
        }
        impl rt_core::FrameSink for Direct<'_> {
            fn publish(&mut self, f: &MotionFrame) -> bool {
                while let Some(e) = self.events.pop() {
                    self.collector.event(&e);
                }
                self.collector.frame(f);
                true
            }
        }
        exec.run_offline(
            0,
            &mut Direct {
                collector: &mut self.collector,
                events: &events,
            },
        );
        while let Some(e) = events.pop() {
            self.collector.event(&e);
        }
        Ok((exec.stats().clone(), self.collector))
    }
}

/// Runs `plan` offline (the same executive and commands, a virtual clock)
/// and gives its report (see [`finish_report`]); `csv` receives every frame.
pub fn offline(plan: &Plan, csv: Option<&Path>) -> Result<(String, Option<crate::Error>)> {
    let job = OfflineJob {
        plan_ticks: plan.ticks,
        commands: plan.commands.clone(),
        cueing: cueing(&plan.platform, plan.dt_ns)?,
        collector: Collector::new(csv, plan.dt_ns)?,
    };
    let (stats, collector) = motion_profiles::build(&plan.profile, plan.dt_ns, job)??;
    Ok(finish_report(plan, collector, &stats, None))
}
