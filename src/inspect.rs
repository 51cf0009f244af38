//! `launchsim inspect FILE`: summarise a recording (studies::inspect), or
//! export its frames as CSV, or plot its launches.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;

use recordings::reader;

/// `launchsim inspect`.
#[derive(Args, Clone, Debug)]
pub struct InspectArgs {
    /// The recording.
    pub file: PathBuf,
    /// Export one topic as CSV to stdout (the raw frame topic `<ns>/motion_frame`).
    #[arg(long, value_name = "TOPIC")]
    pub csv: Option<String>,
    /// Also draw the launches (and impacts) as PNG and SVG into DIR.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
}

pub fn run(a: InspectArgs) -> Result<()> {
    let rec = reader::read_file(&a.file)?;
    let name = a.file.display().to_string();
    if let Some(topic) = &a.csv {
        if !topic.ends_with("/motion_frame") {
            bail!(
                "--csv {topic}: only the frame topic exports as CSV (here: {})",
                rec.counts
                    .keys()
                    .filter(|t| t.ends_with("/motion_frame"))
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        if !rec.counts.contains_key(topic) {
            bail!("--csv {topic}: no such topic in {name}");
        }
        let mut w = recordings::csv::CsvWriter::new(std::io::BufWriter::new(std::io::stdout()))?;
        for f in &rec.frames {
            w.write(f)?;
        }
        w.finish()?;
        return Ok(());
    }
    print!("{}", studies::inspect::summary(&name, &rec));
    if let Some(dir) = &a.plot {
        for w in studies::inspect::plot(&name, &rec, dir)? {
            out!("wrote {} and {}", w.png.display(), w.svg.display());
        }
    }
    Ok(())
}
