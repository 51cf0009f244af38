//! `launchsim bench vertical-sweep`: the Table 2 sweep on the BM-21's
//! vertical 5-DOF model alone (no tyres, no mass update), RK4 at a fixed
//! step, single-threaded: the Rust side of `bench/vertical-vs-scipy.sh`,
//! which runs the same model with the same force through SciPy's
//! `solve_ivp` (RK45) and compares values and wall time.

use anyhow::Result;
use clap::Args;

use motion_profiles::ModelProfile;
use motion_profiles::bm21::vertical::generalised_force;

/// `launchsim bench vertical-sweep`.
#[derive(Args, Clone, Debug)]
pub struct VerticalSweepArgs {
    /// Bundled profile name or path (bm21).
    #[arg(long, default_value = "bm21")]
    pub profile: String,
    /// RK4 step, s.
    #[arg(long, default_value_t = 5e-4)]
    pub step_s: f64,
    /// Rounds per salvo.
    #[arg(long, default_value_t = 5)]
    pub shots: usize,
    /// Repeat the whole sweep this often (for a measurable time).
    #[arg(long, default_value_t = 20)]
    pub repeat: usize,
}

/// `launchsim bench vertical-sweep`.
pub fn run(a: VerticalSweepArgs) -> Result<()> {
    let profile = motion_profiles::load(&a.profile)?;
    let ModelProfile::Bm21(bp) = &profile.model else {
        anyhow::bail!("vertical-sweep needs the bm21 profile");
    };
    let p = bp.params(profile.dt_ns());
    let (m, c, k) = p.vertical.matrices();
    let minv: [f64; 5] = std::array::from_fn(|i| 1.0 / m[(i, i)]);
    let kk: [[f64; 5]; 5] = std::array::from_fn(|i| std::array::from_fn(|j| k[(i, j)]));
    let cc: [[f64; 5]; 5] = std::array::from_fn(|i| std::array::from_fn(|j| c[(i, j)]));
    let u = p.tube_direction();
    let unit: Vec<[f64; 5]> = (0..a.shots)
        .map(|s| generalised_force(p.tube_points[p.order[s]], u))
        .collect();
    let f = p.force;
    let h = a.step_s;
    let delays: Vec<f64> = (0..11).map(|i| 0.40 + 0.02 * i as f64).collect();
    let rhs = |t: f64, ts: f64, y: &[f64; 10]| -> [f64; 10] {
        let mut q = [0.0; 5];
        for (s, e) in unit.iter().enumerate() {
            let fs = f.along_tube(t - s as f64 * ts);
            for i in 0..5 {
                q[i] += e[i] * fs;
            }
        }
        let mut d = [0.0; 10];
        for i in 0..5 {
            d[i] = y[5 + i];
            let mut acc = q[i];
            for j in 0..5 {
                acc -= kk[i][j] * y[j] + cc[i][j] * y[5 + j];
            }
            d[5 + i] = acc * minv[i];
        }
        d
    };
    let mut result = Vec::new();
    let t0 = std::time::Instant::now();
    for _ in 0..a.repeat.max(1) {
        result.clear();
        for &ts in &delays {
            let mut y = [0.0f64; 10];
            let mut t = 0.0;
            let mut row = Vec::with_capacity(a.shots);
            for s in 0..a.shots {
                let target = s as f64 * ts + f.t_c_s;
                let n = ((target - t) / h).round() as usize;
                for _ in 0..n {
                    let k1 = rhs(t, ts, &y);
                    let y2: [f64; 10] = std::array::from_fn(|i| y[i] + 0.5 * h * k1[i]);
                    let k2 = rhs(t + 0.5 * h, ts, &y2);
                    let y3: [f64; 10] = std::array::from_fn(|i| y[i] + 0.5 * h * k2[i]);
                    let k3 = rhs(t + 0.5 * h, ts, &y3);
                    let y4: [f64; 10] = std::array::from_fn(|i| y[i] + h * k3[i]);
                    let k4 = rhs(t + h, ts, &y4);
                    for i in 0..10 {
                        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                    }
                    t += h;
                }
                t = target;
                row.push(y[1]);
            }
            result.push((ts, row));
        }
    }
    let secs = t0.elapsed().as_secs_f64() / a.repeat.max(1) as f64;
    for (ts, row) in &result {
        let r: Vec<String> = row.iter().map(|v| format!("{v:.9e}")).collect();
        out!("TS {ts:.2} {}", r.join(" "));
    }
    out!(
        "RESULT vertical_sweep_s {secs:.6} step {h} cases {}",
        delays.len()
    );
    Ok(())
}
