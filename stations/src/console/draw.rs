//! The console's screen. The e-stop key is on the first line of every
//! layout, the smallest included; below [`MIN_WIDTH`]×[`MIN_HEIGHT`] the
//! console says the terminal is too small and shows only the state.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, List, ListItem, ListState, Paragraph, Wrap};

use bridges::status::NO_PLATFORM;
use bridges::wire::{EventRecord, event_kind};
use rt_core::cueing::PlatformState;
use rt_core::frame::flags;

use super::app::App;

/// The full console wants this many columns…
pub const MIN_WIDTH: u16 = 64;
/// …and rows.
pub const MIN_HEIGHT: u16 = 20;

const ESTOP: &str = " SPACE = E-STOP ";
const KEYS: &str = " f fire  p program  a abort  r reset  e engage  k park  q quit";

fn us(ns: u64) -> String {
    format!("{:.1}", ns as f64 / 1e3)
}

fn keys_line(width: u16) -> Line<'static> {
    let stop = Span::styled(
        ESTOP,
        Style::new()
            .fg(Color::White)
            .bg(Color::Red)
            .add_modifier(Modifier::BOLD),
    );
    if (width as usize) < ESTOP.len() + KEYS.len() {
        Line::from(vec![stop])
    } else {
        Line::from(vec![stop, Span::raw(KEYS)])
    }
}

fn state_text(app: &App, connected: bool, why: &str) -> (String, Color) {
    if !connected {
        return (format!("no driver: {why}"), Color::Yellow);
    }
    let state = app
        .frame
        .map(|f| f.platform.state)
        .or(app.status.map(|s| s.platform_state));
    match state {
        Some(NO_PLATFORM) | None => ("running, no platform".into(), Color::Green),
        Some(s) => {
            let name = PlatformState::name_of(s);
            let c = match s {
                4 => Color::Red,
                2 => Color::Green,
                _ => Color::Yellow,
            };
            (format!("platform {name}"), c)
        }
    }
}

/// Draws the console.
pub fn draw(f: &mut Frame, app: &App, connected: bool, why: &str) {
    let area = f.area();
    let (state, colour) = state_text(app, connected, why);
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        let lines = vec![
            keys_line(area.width),
            Line::styled(state, Style::new().fg(colour)),
            Line::raw(format!("too small: {}x{}", area.width, area.height)),
            Line::raw(format!("needs {MIN_WIDTH}x{MIN_HEIGHT}")),
            Line::raw("keys still work"),
        ];
        f.render_widget(Paragraph::new(lines).wrap(Wrap { trim: true }), area);
        return;
    }
    let rows = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(1),
        Constraint::Length(8),
        Constraint::Length(7),
        Constraint::Min(4),
    ])
    .split(area);
    f.render_widget(Paragraph::new(keys_line(area.width)), rows[0]);
    let title = app.status.map_or("launchsim console".to_string(), |s| {
        format!("launchsim console · {} · {}", s.model(), s.profile())
    });
    f.render_widget(
        Paragraph::new(Line::from(vec![
            Span::styled(title, Style::new().add_modifier(Modifier::BOLD)),
            Span::raw(" · "),
            Span::styled(state, Style::new().fg(colour).add_modifier(Modifier::BOLD)),
        ])),
        rows[1],
    );
    let mid =
        Layout::horizontal([Constraint::Percentage(45), Constraint::Percentage(55)]).split(rows[2]);
    f.render_widget(
        Paragraph::new(loop_lines(app)).block(Block::bordered().title(" loop ")),
        mid[0],
    );
    f.render_widget(
        Paragraph::new(platform_lines(app)).block(Block::bordered().title(" platform ")),
        mid[1],
    );
    f.render_widget(
        List::new(command_items(app)).block(Block::bordered().title(" your commands ")),
        rows[3],
    );
    let bottom =
        Layout::horizontal([Constraint::Percentage(65), Constraint::Percentage(35)]).split(rows[4]);
    let shown = bottom[0].height.saturating_sub(2) as usize;
    f.render_widget(
        List::new(event_items(app, shown)).block(Block::bordered().title(" events ")),
        bottom[0],
    );
    f.render_widget(
        List::new(impact_items(
            app,
            bottom[1].height.saturating_sub(2) as usize,
        ))
        .block(Block::bordered().title(" impacts (range, deviation) ")),
        bottom[1],
    );
    if let Some(row) = app.picker {
        picker(f, app, row, area);
    }
}

fn loop_lines(app: &App) -> Vec<Line<'static>> {
    let Some(s) = app.status else {
        return vec![Line::raw("no status yet")];
    };
    let t = s.next_tick as f64 * s.dt_ns as f64 / 1e9;
    vec![
        Line::raw(format!("tick {} ({t:.1} s)", s.next_tick)),
        Line::raw(format!(
            "late {}  overruns {}  dropped {}",
            s.late, s.overruns, s.dropped
        )),
        Line::raw(format!(
            "wake-up p50 {} p99 {} max {} µs",
            us(s.wake_ns[0]),
            us(s.wake_ns[1]),
            us(s.wake_ns[3])
        )),
        Line::raw(format!(
            "tick    p50 {} p99 {} max {} µs",
            us(s.compute_ns[0]),
            us(s.compute_ns[1]),
            us(s.compute_ns[3])
        )),
        Line::raw(format!(
            "rejected {}  faults {}  overflows {}",
            s.rejected_commands,
            s.faults,
            s.sink_overflows + s.event_overflows
        )),
    ]
}

fn platform_lines(app: &App) -> Vec<Line<'static>> {
    let Some(fr) = app.frame else {
        return vec![Line::raw("no frame yet")];
    };
    let p = &fr.platform;
    const DOFS: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];
    let limited: Vec<&str> = (0..6)
        .filter(|i| p.limits & (1 << i) != 0)
        .map(|i| DOFS[i])
        .collect();
    let mut flagged = Vec::new();
    if p.limits & (1 << 6) != 0 {
        flagged.push("combined check scaled the step");
    }
    if fr.flags & flags::PLATFORM_FAULT != 0 {
        flagged.push("PLATFORM FAULT");
    }
    if fr.flags & flags::LAUNCH_ACTIVE != 0 {
        flagged.push("launch");
    }
    let limits = if limited.is_empty() {
        "none".to_string()
    } else {
        limited.join(" ")
    };
    let mut lines = vec![
        Line::raw(format!(
            "xyz {:+.3} {:+.3} {:+.3} m",
            p.position_m[0], p.position_m[1], p.position_m[2]
        )),
        Line::raw(format!(
            "rpy {:+.2} {:+.2} {:+.2} °",
            p.rpy_rad[0].to_degrees(),
            p.rpy_rad[1].to_degrees(),
            p.rpy_rad[2].to_degrees()
        )),
        Line::styled(
            format!("limits acting: {limits}"),
            Style::new().fg(if limited.is_empty() {
                Color::Reset
            } else {
                Color::Yellow
            }),
        ),
        Line::raw(flagged.join(", ")),
    ];
    if let Some(s) = app.status.filter(|s| s.platform_state != NO_PLATFORM) {
        lines.push(Line::raw(format!(
            "park ≤ {:.1} s, e-stop ≤ {:.1} s",
            s.park_bound_ns as f64 / 1e9,
            s.estop_bound_ns as f64 / 1e9
        )));
    }
    lines
}

fn command_items(app: &App) -> Vec<ListItem<'static>> {
    app.sent
        .iter()
        .rev()
        .take(5)
        .map(|s| {
            let (text, style) = match &s.outcome {
                None => ("waiting for the driver…".to_string(), Style::new()),
                Some((t, true)) => (t.clone(), Style::new().fg(Color::Red)),
                Some((t, false)) => (t.clone(), Style::new().fg(Color::Green)),
            };
            ListItem::new(Line::from(vec![
                Span::styled(
                    format!("{}: ", s.label),
                    Style::new().add_modifier(Modifier::BOLD),
                ),
                Span::styled(text, style),
            ]))
        })
        .chain((!app.notice.is_empty()).then(|| ListItem::new(app.notice.clone())))
        .collect()
}

fn event_line(e: &EventRecord) -> ListItem<'static> {
    let style = match e.kind {
        event_kind::REJECTED | event_kind::FAULT | event_kind::OVERFLOW => {
            Style::new().fg(Color::Red)
        }
        event_kind::APPLIED => Style::new().fg(Color::Green),
        _ => Style::new(),
    };
    ListItem::new(Line::styled(
        format!(
            "{:>8.3} s {:<9} {}",
            e.sim_time_ns as f64 / 1e9,
            e.kind_name(),
            e.text()
        ),
        style,
    ))
}

fn event_items(app: &App, n: usize) -> Vec<ListItem<'static>> {
    let skip = app.events.len().saturating_sub(n);
    app.events.iter().skip(skip).map(event_line).collect()
}

fn impact_items(app: &App, n: usize) -> Vec<ListItem<'static>> {
    let skip = app.impacts.len().saturating_sub(n);
    app.impacts
        .iter()
        .skip(skip)
        .map(|e| {
            ListItem::new(format!(
                "#{:<2} {:>8.1} m {:>+7.1} m",
                e.shot, e.range_m, e.deviation_m
            ))
        })
        .collect()
}

fn picker(f: &mut Frame, app: &App, row: usize, area: Rect) {
    let programs = app.programs();
    let h = (programs.len() as u16 + 2).min(area.height.saturating_sub(4));
    let w = 40.min(area.width.saturating_sub(4));
    let r = Rect {
        x: area.x + (area.width.saturating_sub(w)) / 2,
        y: area.y + 3,
        width: w,
        height: h,
    };
    let items: Vec<ListItem> = programs.into_iter().map(ListItem::new).collect();
    let list = List::new(items)
        .block(Block::bordered().title(" program: ↑↓ Enter fires, Esc closes "))
        .highlight_style(Style::new().add_modifier(Modifier::REVERSED));
    let mut state = ListState::default().with_selected(Some(row));
    f.render_widget(Clear, r);
    f.render_stateful_widget(list, r, &mut state);
}
