//! `launchsim console`: the operator's terminal station (ratatui on
//! crossterm) on iceoryx2, same host. It shows what the driver runs and how
//! its loop keeps time ([`bridges::status`]), the platform's state and the
//! limits acting (the newest motion frame), the events with rejections and
//! their reasons, the round impacts; and takes the operator's keys — fire,
//! a program from the profile's, abort, reset, engage, park and the e-stop
//! (Space: one key, no confirmation, on every layout's first line) — each
//! command's acknowledgement or rejection shown beside it. With no driver it
//! says so and keeps trying; a driver that stops and starts again is found
//! again.

mod app;
mod draw;
mod link;

use std::time::Duration;

use crossterm::event::{self, Event, KeyCode, KeyEventKind, KeyModifiers};

pub use app::{App, Key};
pub use link::Link;

/// How often the screen is drawn (and the link polled).
pub const FRAME: Duration = Duration::from_millis(50);

/// Why the console could not run.
#[derive(Debug, thiserror::Error)]
pub enum ConsoleError {
    /// The terminal would not do what the console needs.
    #[error("terminal: {0}")]
    Terminal(#[from] std::io::Error),
}

fn key_of(e: &event::KeyEvent) -> Option<Key> {
    if e.kind != KeyEventKind::Press {
        return None;
    }
    if e.modifiers.contains(KeyModifiers::CONTROL) && e.code == KeyCode::Char('c') {
        return Some(Key::Char('q'));
    }
    Some(match e.code {
        KeyCode::Char(' ') => Key::Space,
        KeyCode::Char(c) => Key::Char(c.to_ascii_lowercase()),
        KeyCode::Enter => Key::Enter,
        KeyCode::Esc => Key::Esc,
        KeyCode::Up => Key::Up,
        KeyCode::Down => Key::Down,
        _ => return None,
    })
}

/// Runs the console on this terminal until the operator quits (`q`,
/// Ctrl-C); `sender` is the id its commands carry.
pub fn run(sender: u64) -> Result<(), ConsoleError> {
    let mut terminal = ratatui::try_init()?;
    let result = (|| -> Result<(), ConsoleError> {
        let mut app = App::new(sender);
        let mut link = Link::new();
        while !app.quit {
            app.absorb(link.poll());
            let connected = link.connected();
            terminal.draw(|f| draw::draw(f, &app, connected, &link.why))?;
            if event::poll(FRAME)? {
                while {
                    if let Event::Key(k) = event::read()? {
                        if let Some(cmd) = key_of(&k).and_then(|k| app.key(k)) {
                            match link.send(&cmd) {
                                Ok(0) => app.send_failed("no driver received it".into()),
                                Ok(_) => {}
                                Err(why) => app.send_failed(why),
                            }
                        }
                    }
                    event::poll(Duration::ZERO)?
                } {}
            }
        }
        Ok(())
    })();
    ratatui::try_restore()?;
    result
}
