//! `launchsim sim`: the same executive, offline, as fast as the CPU allows.

use anyhow::Result;
use clap::Args;

use crate::args::{CommonArgs, print_report};

/// `launchsim sim`.
#[derive(Args, Clone, Debug)]
pub struct SimArgs {
    #[command(flatten)]
    pub common: CommonArgs,
}

pub fn run(a: SimArgs) -> Result<()> {
    let plan = driver::plan(&a.common.request())?;
    print_report(driver::offline::offline(&plan, a.common.csv.as_deref())?)
}
