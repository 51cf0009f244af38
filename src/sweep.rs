//! `launchsim sweep`: the salvo study of seeds 000/001 over any profile
//! parameter — for each value, a salvo of `--shots` rounds at the profile's
//! delay, the bounce angle at muzzle exit (0.121 s after each shot: seed
//! 000 Table 2) and each rocket's range and lateral deviation from the
//! launcher's state at exit (seed 001 Table I: range along the aim, lateral
//! deviation in its sign, − = left); mean and spread over shots
//! 2..n (shot 1 fires from rest, as both papers exclude it). Cases run in
//! parallel on all cores, with progress on stderr; a table on stdout,
//! `DIR/sweep.csv` and `DIR/sweep.png`. Sweeping `salvo.delay_s` over the
//! papers' delays with 5 shots, each row is followed by the papers' own
//! (Table 2: bounce angles, mean and σ; Table I: range and lateral mean and
//! MSD).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use clap::Args;

use motion_profiles::ModelProfile;
use motion_profiles::bm21::model::Bm21Model;
use motion_profiles::bm21::{TABLE_2, TABLE_I};
use rt_core::model::{Model, ModelOutput};

use crate::plot::{Panel, Series, write_png};

/// `launchsim sweep`.
#[derive(Args, Clone, Debug)]
pub struct SweepArgs {
    /// Bundled profile name or path (the salvo measurements need `bm21`).
    #[arg(long, default_value = "bm21")]
    pub profile: String,
    /// KEY=START:STOP:STEP (inclusive) or KEY=V1,V2,… — any numeric key of
    /// the profile, e.g. salvo.delay_s=0.40:0.60:0.02.
    #[arg(long)]
    pub param: String,
    /// Rounds per salvo.
    #[arg(long, default_value_t = 5)]
    pub shots: usize,
    /// Directory for sweep.csv and sweep.png (created).
    #[arg(long, default_value = ".")]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Skip the rocket flights (bounce angles only).
    #[arg(long)]
    pub no_flight: bool,
}

/// One case's results.
struct Case {
    value: f64,
    bounce: Vec<f64>,
    range: Vec<f64>,
    lateral: Vec<f64>,
}

fn parse_values(spec: &str) -> Result<(String, Vec<f64>)> {
    let (key, vals) = spec
        .split_once('=')
        .with_context(|| format!("--param {spec}: expected KEY=START:STOP:STEP or KEY=V1,V2"))?;
    let num = |s: &str| -> Result<f64> {
        let v: f64 = s
            .trim()
            .parse()
            .with_context(|| format!("--param {spec}: {s:?} is not a number"))?;
        if !v.is_finite() {
            bail!("--param {spec}: {s} is not finite");
        }
        Ok(v)
    };
    let values = if let [a, b, c] = vals.split(':').collect::<Vec<_>>()[..] {
        let (a, b, c) = (num(a)?, num(b)?, num(c)?);
        if c <= 0.0 || b < a {
            bail!("--param {spec}: need START ≤ STOP and STEP > 0");
        }
        let n = ((b - a) / c + 1e-9).floor() as usize + 1;
        if n > 10_000 {
            bail!("--param {spec}: {n} cases (at most 10 000)");
        }
        (0..n).map(|i| a + i as f64 * c).collect()
    } else {
        vals.split(',').map(num).collect::<Result<Vec<_>>>()?
    };
    if values.is_empty() {
        bail!("--param {spec}: no values");
    }
    Ok((key.to_string(), values))
}

fn run_case(
    text: &str,
    source: &str,
    key: &str,
    value: f64,
    shots: usize,
    flights: bool,
) -> Result<Case> {
    let edited = motion_profiles::profile::with_value(source, text, key, value)?;
    let profile =
        motion_profiles::profile::from_text(&format!("{source} with {key} = {value}"), &edited)?;
    let ModelProfile::Bm21(p) = &profile.model else {
        bail!("sweep measures salvo bounce and rocket flight: only the bm21 model has them")
    };
    if shots == 0 || shots > p.salvo.tubes.len() {
        bail!(
            "--shots {shots}: the profile's salvo has {} tubes",
            p.salvo.tubes.len()
        );
    }
    let dt_ns = profile.dt_ns();
    let params = p.params(dt_ns);
    let delay = ((p.salvo.delay_s * 1e9 / dt_ns as f64).round() as u64).max(1);
    let exit = (params.force.t_c_s * 1e9 / dt_ns as f64).ceil() as u64;
    let mut m = Bm21Model::new(params);
    let mut out = ModelOutput::default();
    // The same flight model as a live run's flight thread.
    let fly = motion_profiles::flight_of(&profile)
        .ok_or_else(|| anyhow::anyhow!("the profile's model has no rocket flight"))?;
    let mut case = Case {
        value,
        bounce: Vec::new(),
        range: Vec::new(),
        lateral: Vec::new(),
    };
    // Each round's exit as the model reports it (the launcher's state in
    // the sub-step the rocket leaves), the bounce angle at the end of that
    // step (0.121 s after its shot at 1 kHz: a step boundary).
    let last = (shots as u64 - 1) * delay + exit + 1;
    for tick in 0..=last {
        if tick % delay == 0 && (tick / delay) < shots as u64 {
            m.fire()
                .map_err(|e| anyhow::anyhow!("shot at tick {tick}: {e}"))?;
        }
        m.step(&mut out);
        while let Some(e) = m.take_round_exit() {
            case.bounce.push(m.bounce_angle());
            if flights {
                let i = fly(&e);
                case.range.push(i.range_m);
                case.lateral.push(i.deviation_m);
            }
        }
        if case.bounce.len() == shots {
            break;
        }
    }
    if case.bounce.len() < shots {
        bail!(
            "{} of {shots} rounds left their tubes (a shot too close to the previous?)",
            case.bounce.len()
        );
    }
    Ok(case)
}

/// The progress bar on stderr: `[#####-----] d/n cases, elapsed, ETA`.
fn progress(done: usize, total: usize, elapsed_s: f64) {
    const W: usize = 30;
    let filled = done * W / total.max(1);
    let eta = elapsed_s / done.max(1) as f64 * (total - done) as f64;
    eprint!(
        "\rsweep [{}{}] {done}/{total} cases, {elapsed_s:.1} s, ETA {eta:.1} s ",
        "#".repeat(filled),
        "-".repeat(W - filled)
    );
}

fn stats(x: &[f64], sample: bool) -> (f64, f64) {
    if x.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let d = if sample { (n - 1.0).max(1.0) } else { n };
    (
        m,
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / d).sqrt(),
    )
}

pub fn run(a: SweepArgs) -> Result<()> {
    let (key, values) = parse_values(&a.param)?;
    let profile = motion_profiles::load(&a.profile)?;
    let (text, source) = (profile.text.clone(), profile.source.clone());
    // Fail on the first value now rather than in every worker.
    run_case(&text, &source, &key, values[0], a.shots, false)?;
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, values.len());
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let started = std::time::Instant::now();
    let mut results: Vec<Option<Result<Case>>> = (0..values.len()).map(|_| None).collect();
    let slots = std::sync::Mutex::new(&mut results);
    std::thread::scope(|sc| {
        for _ in 0..jobs {
            sc.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= values.len() {
                        break;
                    }
                    let r = run_case(&text, &source, &key, values[i], a.shots, !a.no_flight);
                    if let Ok(mut s) = slots.lock() {
                        s[i] = Some(r);
                    }
                    let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                    progress(d, values.len(), started.elapsed().as_secs_f64());
                }
            });
        }
    });
    eprintln!(
        "\nsweep: {} cases in {:.2} s on {jobs} thread(s)",
        values.len(),
        started.elapsed().as_secs_f64()
    );
    let cases: Vec<Case> = results
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err(anyhow::anyhow!("a case did not run"))))
        .collect::<Result<_>>()?;

    let mut table = String::new();
    let _ = writeln!(
        table,
        "{key:>12} | bounce θ at exit ×10⁻³ rad, shots 1..{} | mean, σ (n−1) over 2..{} | range mean [m], MSD (n) | lateral (− = left) mean [m], MSD (n)",
        a.shots, a.shots
    );
    let mut csv = key.to_string();
    for k in 1..=a.shots {
        let _ = write!(csv, ",bounce_{k}_rad,range_{k}_m,lateral_{k}_m");
    }
    csv.push_str(
        ",bounce_mean_rad,bounce_sd_rad,range_mean_m,range_msd_m,lateral_mean_m,lateral_msd_m\n",
    );
    let mut best: Option<(f64, f64)> = None;
    let mut series = (Vec::new(), Vec::new(), Vec::new());
    for c in &cases {
        let (bm, bs) = stats(&c.bounce[1..], true);
        let (rm, rs) = stats(c.range.get(1..).unwrap_or(&[]), false);
        let (lm, ls) = stats(c.lateral.get(1..).unwrap_or(&[]), false);
        let shots: Vec<String> = c
            .bounce
            .iter()
            .map(|b| format!("{:+.3}", b * 1e3))
            .collect();
        let _ = writeln!(
            table,
            "{:>12.4} | {} | {:+.3}, {:.3} | {:.1}, {:.2} | {:.2}, {:.2}",
            c.value,
            shots.join(" "),
            bm * 1e3,
            bs * 1e3,
            rm,
            rs,
            lm,
            ls
        );
        // Sweeping the delay over the papers' values: their rows beneath ours.
        if key == "salvo.delay_s" && a.shots == 5 {
            let near = |ts: f64| (ts - c.value).abs() < 1e-9;
            let t2 = TABLE_2.iter().find(|(ts, _)| near(*ts));
            let t1 = TABLE_I.iter().find(|(ts, _, _)| near(*ts));
            if t2.is_some() || t1.is_some() {
                let (b, bm, bs) = t2.map_or(
                    (String::from("(not in Table 2)"), f64::NAN, f64::NAN),
                    |(_, r)| {
                        let (m, s) = stats(&r[1..], true);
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
                    let (rm, rs) = stats(&fr[1..], false);
                    let (lm, ls) = stats(&ld[1..], false);
                    format!("{rm:.1}, {rs:.2} | {lm:.2}, {ls:.2}")
                });
                let _ = writeln!(
                    table,
                    "{:>12} | {b} | {bm:+.3}, {bs:.3} | {flights}",
                    "paper"
                );
            }
        }
        let _ = write!(csv, "{}", c.value);
        for k in 0..a.shots {
            let _ = write!(
                csv,
                ",{},{},{}",
                c.bounce[k],
                c.range.get(k).copied().unwrap_or(f64::NAN),
                c.lateral.get(k).copied().unwrap_or(f64::NAN)
            );
        }
        let _ = writeln!(csv, ",{bm},{bs},{rm},{rs},{lm},{ls}");
        if best.is_none_or(|b| bs < b.1) {
            best = Some((c.value, bs));
        }
        series.0.push(c.value);
        series.1.push(bs * 1e3);
        series.2.push(rs);
    }
    print!("{table}");
    if let Some((v, s)) = best {
        out!(
            "σ of the bounce angle (shots 2..{}) is smallest at {key} = {v} ({:.3}×10⁻³ rad)",
            a.shots,
            s * 1e3
        );
    }
    // And the paper's, over the same delays.
    if key == "salvo.delay_s" && a.shots == 5 {
        let paper = TABLE_2
            .iter()
            .filter(|(ts, _)| values.iter().any(|v| (v - ts).abs() < 1e-9))
            .map(|(ts, r)| (*ts, stats(&r[1..], true).1))
            .min_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((ts, sd)) = paper {
            out!("seed 000 Table 2 over the same delays: smallest at {ts} ({sd:.3}×10⁻³ rad)");
        }
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("--out {}", a.out.display()))?;
    let csv_path = a.out.join("sweep.csv");
    std::fs::write(&csv_path, csv).with_context(|| format!("writing {}", csv_path.display()))?;
    let mut panels = vec![Panel {
        title: "bounce angle spread, shots 2..n",
        y_label: "sigma [1e-3 rad]",
        series: vec![Series {
            label: "sigma",
            x: &series.0,
            y: &series.1,
            color: [214, 39, 40],
        }],
        hlines: Vec::new(),
    }];
    if !a.no_flight {
        panels.push(Panel {
            title: "range spread, shots 2..n",
            y_label: "MSD [m]",
            series: vec![Series {
                label: "range MSD",
                x: &series.0,
                y: &series.2,
                color: [31, 119, 180],
            }],
            hlines: Vec::new(),
        });
    }
    let png = a.out.join("sweep.png");
    write_png(
        &png,
        &format!("launchsim sweep {}", a.param),
        &key,
        &panels,
        2,
        520,
        320,
    )?;
    out!("wrote {} and {}", csv_path.display(), png.display());
    Ok(())
}
