//! The BM-21's study: the salvo of seeds 000/001. One case is a salvo of
//! `shots` rounds at the profile's delay; scored per shot: the bounce angle
//! at muzzle exit (0.121 s after each shot: seed 000 Table 2) and the
//! rocket's range and lateral deviation from the launcher's state at exit
//! (seed 001 Table I: range along the aim, lateral deviation in its sign,
//! − = left); and their mean and spread over shots 2..n (shot 1 fires from
//! rest, as both papers exclude it). Sweeping `salvo.delay_s` over the
//! papers' delays with 5 shots, each row is followed by the papers' own
//! (Table 2: bounce angles, mean and σ; Table I: range and lateral mean
//! and MSD).

use std::fmt::Write as _;

use motion_profiles::bm21::model::Bm21Model;
use motion_profiles::bm21::profile::Bm21Profile;
use motion_profiles::bm21::{TABLE_2, TABLE_I};
use motion_profiles::profile::ParamValue;
use motion_profiles::{ModelProfile, Profile};
use rt_core::cueing::validate::show;
use rt_core::model::{Model, ModelOutput, RoundExit};

use crate::plot::{GREY, PALETTE, Panel, Series};
use crate::study::{
    Case, Quantity, Result, Study, StudyOptions, abscissae, invalid, key_label, mean_sd,
};

/// Rounds per salvo unless asked otherwise (Table 2's and Table I's).
pub const DEFAULT_SHOTS: usize = 5;

/// The salvo study.
pub struct SalvoStudy {
    shots: usize,
    flights: bool,
    quantities: Vec<Quantity>,
    /// Where a round from the undisturbed launcher of the base profile
    /// lands (range, deviation), m: its first exit flown from rest at its
    /// laying (`None` without flights).
    aim: Option<(f64, f64)>,
}

impl SalvoStudy {
    /// The study for salvos of `o.shots` (default 5) from the launcher of
    /// `profile` (a BM-21 profile).
    pub fn new(profile: &Profile, o: &StudyOptions) -> Result<Self> {
        let p = bm21(profile)?;
        let shots = o.shots.unwrap_or(DEFAULT_SHOTS);
        if shots == 0 || shots > p.salvo.tubes.len() {
            invalid!(
                "--shots {shots}: the profile's salvo has {} tubes",
                p.salvo.tubes.len()
            );
        }
        let mut quantities = Vec::new();
        for k in 1..=shots {
            quantities.push(Quantity::new(
                format!("bounce_{k}_rad"),
                format!("bounce θ at exit, shot {k}"),
                "rad",
            ));
            quantities.push(Quantity::new(
                format!("range_{k}_m"),
                format!("range, shot {k}"),
                "m",
            ));
            quantities.push(Quantity::new(
                format!("lateral_{k}_m"),
                format!("lateral deviation, shot {k}"),
                "m",
            ));
        }
        for (key, label, unit) in [
            ("bounce_mean_rad", "bounce θ mean, shots 2..n", "rad"),
            ("bounce_sd_rad", "bounce θ σ (n−1), shots 2..n", "rad"),
            ("range_mean_m", "range mean, shots 2..n", "m"),
            ("range_msd_m", "range MSD (n), shots 2..n", "m"),
            ("lateral_mean_m", "lateral mean, shots 2..n", "m"),
            ("lateral_msd_m", "lateral MSD (n), shots 2..n", "m"),
        ] {
            quantities.push(Quantity::new(key, label, unit));
        }
        let aim = if o.flights {
            Some(undisturbed_impact(profile)?)
        } else {
            None
        };
        Ok(Self {
            shots,
            flights: o.flights,
            quantities,
            aim,
        })
    }

    fn bounce(&self, c: &Case) -> Vec<f64> {
        (0..self.shots).map(|k| c.scores[3 * k]).collect()
    }

    fn aggregate(&self, c: &Case, i: usize) -> f64 {
        c.scores[3 * self.shots + i]
    }

    /// Whether the papers' tables apply: the delay swept, 5 shots.
    fn papers_apply(&self, key: &str) -> bool {
        key == "salvo.delay_s" && self.shots == 5
    }
}

fn bm21(profile: &Profile) -> Result<&Bm21Profile> {
    match &profile.model {
        ModelProfile::Bm21(p) => Ok(p),
        _ => invalid!("the salvo study needs a bm21 profile"),
    }
}

/// Where the base profile's first round would land from the launcher at
/// rest: its first exit (from the model, for the muzzle's place and
/// laying) flown with the launcher's own motion taken out.
fn undisturbed_impact(profile: &Profile) -> Result<(f64, f64)> {
    let p = bm21(profile)?;
    let Some(fly) = motion_profiles::flight_of(profile) else {
        invalid!("the profile's model has no rocket flight");
    };
    let mut m = Bm21Model::new(p.params(profile.dt_ns()));
    let mut out = ModelOutput::default();
    if let Err(e) = m.fire() {
        invalid!("the base profile's first shot: {e}");
    }
    for _ in 0..100_000 {
        m.step(&mut out);
        if let Some(e) = m.take_round_exit() {
            let i = fly(&undisturbed(&e));
            return Ok((i.range_m, i.deviation_m));
        }
    }
    invalid!("the base profile's first round did not leave its tube")
}

/// The exit of a round from the launcher at rest at the laying of `e`.
fn undisturbed(e: &RoundExit) -> RoundExit {
    RoundExit {
        elevation_rad: e.laid_elevation_rad,
        traverse_rad: e.laid_traverse_rad,
        pitch_rate_rad_s: 0.0,
        yaw_rate_rad_s: 0.0,
        tip_velocity_m_s: [0.0; 3],
        ..*e
    }
}

impl Study for SalvoStudy {
    fn model(&self) -> &'static str {
        "bm21"
    }

    fn describe(&self) -> String {
        format!(
            "a salvo of {} shots at the profile's delay: bounce angle at muzzle exit{}",
            self.shots,
            if self.flights {
                ", each rocket flown to impact"
            } else {
                " (no flights)"
            }
        )
    }

    fn quantities(&self) -> &[Quantity] {
        &self.quantities
    }

    fn check(&self, profile: &Profile) -> Result<()> {
        let p = bm21(profile)?;
        if self.shots > p.salvo.tubes.len() {
            invalid!(
                "--shots {}: the profile's salvo has {} tubes",
                self.shots,
                p.salvo.tubes.len()
            );
        }
        Ok(())
    }

    fn run(&self, profile: &Profile) -> Result<Vec<f64>> {
        let p = bm21(profile)?;
        let shots = self.shots;
        let dt_ns = profile.dt_ns();
        let params = p.params(dt_ns);
        let delay = ((p.salvo.delay_s * 1e9 / dt_ns as f64).round() as u64).max(1);
        let exit = (params.force.t_c_s * 1e9 / dt_ns as f64).ceil() as u64;
        let mut m = Bm21Model::new(params);
        let mut out = ModelOutput::default();
        // The same flight model as a live run's flight thread.
        let Some(fly) = motion_profiles::flight_of(profile) else {
            invalid!("the profile's model has no rocket flight");
        };
        let (mut bounce, mut range, mut lateral) = (Vec::new(), Vec::new(), Vec::new());
        // Each round's exit as the model reports it (the launcher's state in
        // the sub-step the rocket leaves), the bounce angle at the end of that
        // step (0.121 s after its shot at 1 kHz: a step boundary).
        let last = (shots as u64 - 1) * delay + exit + 1;
        for tick in 0..=last {
            if tick % delay == 0 && (tick / delay) < shots as u64 {
                if let Err(e) = m.fire() {
                    invalid!("shot at tick {tick}: {e}");
                }
            }
            m.step(&mut out);
            while let Some(e) = m.take_round_exit() {
                bounce.push(m.bounce_angle());
                if self.flights {
                    let i = fly(&e);
                    range.push(i.range_m);
                    lateral.push(i.deviation_m);
                }
            }
            if bounce.len() == shots {
                break;
            }
        }
        if bounce.len() < shots {
            invalid!(
                "{} of {shots} rounds left their tubes (a shot too close to the previous?)",
                bounce.len()
            );
        }
        let at = |v: &[f64], k: usize| v.get(k).copied().unwrap_or(f64::NAN);
        let mut s = Vec::with_capacity(self.quantities.len());
        for (k, b) in bounce.iter().enumerate().take(shots) {
            s.extend([*b, at(&range, k), at(&lateral, k)]);
        }
        let (bm, bs) = mean_sd(&bounce[1..], true);
        let (rm, rs) = mean_sd(range.get(1..).unwrap_or(&[]), false);
        let (lm, ls) = mean_sd(lateral.get(1..).unwrap_or(&[]), false);
        s.extend([bm, bs, rm, rs, lm, ls]);
        Ok(s)
    }

    fn table(&self, key: &str, cases: &[Case]) -> String {
        let shots = self.shots;
        let mut table = String::new();
        let _ = writeln!(
            table,
            "{key:>12} | bounce θ at exit ×10⁻³ rad, shots 1..{shots} | mean, σ (n−1) over 2..{shots} | range mean [m], MSD (n) | lateral (− = left) mean [m], MSD (n)",
        );
        let mut best: Option<(String, f64)> = None;
        for c in cases {
            let b = self.bounce(c);
            let [bm, bs, rm, rs, lm, ls] = std::array::from_fn(|i| self.aggregate(c, i));
            let each: Vec<String> = b.iter().map(|b| format!("{:+.3}", b * 1e3)).collect();
            let _ = writeln!(
                table,
                "{} | {} | {:+.3}, {:.3} | {:.1}, {:.2} | {:.2}, {:.2}",
                crate::study::shown(&c.value, 12),
                each.join(" "),
                bm * 1e3,
                bs * 1e3,
                rm,
                rs,
                lm,
                ls
            );
            // Sweeping the delay over the papers' values: their rows beneath ours.
            if let (true, ParamValue::Number(v)) = (self.papers_apply(key), &c.value) {
                let near = |ts: f64| (ts - v).abs() < 1e-9;
                let t2 = TABLE_2.iter().find(|(ts, _)| near(*ts));
                let t1 = TABLE_I.iter().find(|(ts, _, _)| near(*ts));
                if t2.is_some() || t1.is_some() {
                    let (b, bm, bs) = t2.map_or(
                        (String::from("(not in Table 2)"), f64::NAN, f64::NAN),
                        |(_, r)| {
                            let (m, s) = mean_sd(&r[1..], true);
                            (
                                r.iter()
                                    .map(|v| format!("{v:+.3}"))
                                    .collect::<Vec<_>>()
                                    .join(" "),
                                m,
                                s,
                            )
                        },
                    );
                    let flights = t1.map_or(String::from("(not in Table I)"), |(_, fr, ld)| {
                        let (rm, rs) = mean_sd(&fr[1..], false);
                        let (lm, ls) = mean_sd(&ld[1..], false);
                        format!("{rm:.1}, {rs:.2} | {lm:.2}, {ls:.2}")
                    });
                    let _ = writeln!(
                        table,
                        "{:>12} | {b} | {bm:+.3}, {bs:.3} | {flights}",
                        "paper"
                    );
                }
            }
            if best.as_ref().is_none_or(|b| bs < b.1) {
                best = Some((c.value.to_string(), bs));
            }
        }
        if let Some((v, s)) = best {
            let _ = writeln!(
                table,
                "σ of the bounce angle (shots 2..{shots}) is smallest at {key} = {v} ({:.3}×10⁻³ rad)",
                s * 1e3
            );
        }
        // And the paper's, over the same delays.
        if self.papers_apply(key) {
            let paper = TABLE_2
                .iter()
                .filter(|(ts, _)| {
                    cases
                        .iter()
                        .any(|c| matches!(c.value, ParamValue::Number(v) if (v - ts).abs() < 1e-9))
                })
                .map(|(ts, r)| (*ts, mean_sd(&r[1..], true).1))
                .min_by(|x, y| x.1.total_cmp(&y.1));
            if let Some((ts, sd)) = paper {
                let _ = writeln!(
                    table,
                    "seed 000 Table 2 over the same delays: smallest at {ts} ({sd:.3}×10⁻³ rad)"
                );
            }
        }
        table
    }

    fn panels(&self, key: &str, cases: &[Case]) -> Vec<Panel> {
        let (x, names) = abscissae(cases);
        let papers = self.papers_apply(key) && names.is_none();
        let within = |ts: f64| {
            let (lo, hi) = x
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                });
            ts >= lo - 1e-9 && ts <= hi + 1e-9
        };
        let mut sigma = vec![Series::line(
            "launchsim",
            x.clone(),
            cases.iter().map(|c| self.aggregate(c, 1) * 1e3).collect(),
            PALETTE[1],
        )];
        if papers {
            let rows: Vec<(f64, f64)> = TABLE_2
                .iter()
                .filter(|(ts, _)| within(*ts))
                .map(|(ts, r)| (*ts, mean_sd(&r[1..], true).1))
                .collect();
            sigma.push(Series::crosses(
                "seed 000 Table 2",
                rows.iter().map(|r| r.0).collect(),
                rows.iter().map(|r| r.1).collect(),
                GREY,
            ));
        }
        let mut panels = vec![Panel {
            title: format!("bounce angle spread, shots 2..{}", self.shots),
            x_label: key_label(key),
            y_label: "σ of θ at exit [10⁻³ rad]".into(),
            series: sigma,
            hlines: Vec::new(),
            x_names: names.clone(),
        }];
        if self.flights {
            let mut msd = vec![Series::line(
                "launchsim",
                x.clone(),
                cases.iter().map(|c| self.aggregate(c, 3)).collect(),
                PALETTE[0],
            )];
            if papers {
                let rows: Vec<(f64, f64)> = TABLE_I
                    .iter()
                    .filter(|(ts, _, _)| within(*ts))
                    .map(|(ts, fr, _)| (*ts, mean_sd(&fr[1..], false).1))
                    .collect();
                msd.push(Series::crosses(
                    "seed 001 Table I",
                    rows.iter().map(|r| r.0).collect(),
                    rows.iter().map(|r| r.1).collect(),
                    GREY,
                ));
            }
            panels.push(Panel {
                title: format!("range spread, shots 2..{}", self.shots),
                x_label: key_label(key),
                y_label: "MSD of the range [m]".into(),
                series: msd,
                hlines: Vec::new(),
                x_names: names.clone(),
            });
            // One colour per case while the legend stays readable; beyond
            // that, every impact in one series.
            let shot = |c: &Case, q: usize| -> Vec<f64> {
                (0..self.shots).map(|k| c.scores[3 * k + q]).collect()
            };
            let mut scatter: Vec<Series> = if cases.len() <= PALETTE.len() {
                cases
                    .iter()
                    .enumerate()
                    .map(|(i, c)| {
                        let label = match &c.value {
                            ParamValue::Number(v) => format!("{key} = {}", show(*v)),
                            ParamValue::Text(t) => format!("{key} = {t}"),
                        };
                        Series::points(label, shot(c, 1), shot(c, 2), PALETTE[i % PALETTE.len()])
                    })
                    .collect()
            } else {
                vec![Series::points(
                    format!("{} cases × {} shots", cases.len(), self.shots),
                    cases.iter().flat_map(|c| shot(c, 1)).collect(),
                    cases.iter().flat_map(|c| shot(c, 2)).collect(),
                    PALETTE[0],
                )]
            };
            if let Some((r, d)) = self.aim {
                scatter.push(Series::crosses(
                    "undisturbed launcher",
                    vec![r],
                    vec![d],
                    (0, 0, 0),
                ));
            }
            panels.push(impact_panel(scatter));
        }
        panels
    }
}

/// The impacts' panel: range along the aim across, deviation up (+ =
/// right of the aim), the aim line dashed.
pub fn impact_panel(series: Vec<Series>) -> Panel {
    Panel {
        title: "impacts".into(),
        x_label: "range along the aim [m]".into(),
        y_label: "deviation, + = right [m]".into(),
        series,
        hlines: vec![crate::plot::HLine {
            label: "aim line".into(),
            y: 0.0,
            color: GREY,
        }],
        x_names: None,
    }
}
