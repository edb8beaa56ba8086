//! `shade report`: error against run time of the shading modes, measured on this machine.

use std::path::PathBuf;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use shade::report::{Bench, Measurement, ShadowSpec, Step, SweepSpec};

/// Options of `shade report`.
#[derive(clap::Args)]
pub struct ReportArgs {
    /// Run a subset that finishes in under a minute (128x128, fewer tessellations and exponents).
    #[arg(long)]
    pub quick: bool,
    /// Folder for report.csv, report.json, findings.md and the plots.
    #[arg(long, value_name = "DIR", default_value = "report")]
    pub out: PathBuf,
    /// PSNR budget of the findings, in dB.
    #[arg(long, value_name = "DB", default_value_t = shade::report::PSNR_BUDGET)]
    pub budget: f64,
    /// Timed frames per configuration (default 5, or 2 with --quick).
    #[arg(long, value_name = "N")]
    pub frames: Option<u32>,
    /// Do not measure: redo the findings, files and plots from a report.json.
    #[arg(long, value_name = "REPORT_JSON")]
    pub from: Option<PathBuf>,
    /// Leave out the table of every row on stdout (the findings are still printed).
    #[arg(long)]
    pub no_table: bool,
}

/// Runs the sweep (or reads it back), prints the table and findings, writes files and plots.
pub fn run(args: &ReportArgs) -> Result<()> {
    let report = match &args.from {
        Some(path) => Measurement::read(path)?,
        None => measure(args)?,
    };
    print!("{}", report.text(args.budget, !args.no_table));
    for path in report.write(&args.out, args.budget)? {
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn measure(args: &ReportArgs) -> Result<Measurement> {
    let mut spec = if args.quick {
        SweepSpec::quick()
    } else {
        SweepSpec::full()
    };
    if let Some(frames) = args.frames {
        spec.warm_frames = frames.max(1);
    }
    let shadow_spec = if args.quick {
        ShadowSpec::quick()
    } else {
        ShadowSpec::full()
    };
    let gpu = crate::exit::device_with_timestamps()?;
    let bench = Bench::new(gpu).context("creating the timing device")?;
    eprintln!(
        "measuring on {} ({})",
        bench.adapter(),
        if bench.has_timestamps() {
            "GPU time from timestamp queries"
        } else {
            "no timestamp queries: GPU time left empty"
        },
    );
    let mut bar: Option<ProgressBar> = None;
    let report = Measurement::measure(&spec, &shadow_spec, &bench, &mut |step| match step {
        Step::Part { name, rows } => {
            if let Some(done) = bar.take() {
                done.finish_and_clear();
            }
            eprintln!("measuring {name}: {rows} configurations");
            bar = Some(progress_bar(rows));
        }
        Step::Stage(s) => {
            if let Some(b) = &bar {
                b.set_message(s);
            }
        }
        Step::Row(what) => {
            if let Some(b) = &bar {
                b.set_message(what);
                b.inc(1);
            }
        }
        _ => {}
    })?;
    if let Some(done) = bar {
        done.finish_and_clear();
    }
    Ok(report)
}

/// The progress bar of a run of `len` rows, on stderr.
fn progress_bar(len: u64) -> ProgressBar {
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40.cyan/blue} {pos}/{len} [{elapsed_precise} eta {eta}] {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}
