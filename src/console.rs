//! `launchsim console`: the operator's terminal station (stations::console).

use std::io::IsTerminal;

use anyhow::{Result, bail};

/// `launchsim console`.
pub fn run() -> Result<()> {
    if !std::io::stdout().is_terminal() || !std::io::stdin().is_terminal() {
        bail!(
            "launchsim console needs a terminal (stdin and stdout); for scripts use fire, park, estop, events"
        );
    }
    stations::console::run(bridges::client::sender_id())?;
    Ok(())
}
