//! `shade report`: error against run time of the shading modes, measured on this machine.

use std::path::PathBuf;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use shade::report::analysis::Findings;
use shade::report::timing::Bench;
use shade::report::{
    output, plots, run_sweep, shadow_plots, shadows, texture, Progress, SweepSpec,
};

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
    #[arg(long, value_name = "DB", default_value_t = shade::report::analysis::PSNR_BUDGET)]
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
    let (rows, adapter, texture_rows, shadow_rows) = match &args.from {
        Some(path) => {
            let (rows, adapter) = output::read_rows(path)?;
            let beside = |name: &str| path.with_file_name(name);
            (
                rows,
                adapter,
                read_beside(&beside("texture.json")),
                read_beside(&beside("shadows.json")),
            )
        }
        None => measure(args)?,
    };
    let findings = Findings::new(&rows, args.budget);
    if !args.no_table {
        print!("{}", output::table(&rows));
    }
    println!("\n{}", output::findings_markdown(&findings, &adapter));
    output::write_files(&args.out, &rows, &findings, &adapter)?;
    let plots = plots::draw_all(&args.out, &rows, &findings)?;
    println!(
        "wrote {} rows to {}/report.csv, report.json and findings.md",
        rows.len(),
        args.out.display()
    );
    for p in plots {
        println!("wrote {}", p.display());
    }
    if !texture_rows.is_empty() {
        if !args.no_table {
            println!("\n{}", texture::table(&texture_rows));
        }
        println!("{}", texture::finding(&texture_rows, args.budget));
        texture::write_files(&args.out, &texture_rows)?;
        println!(
            "wrote {} rows to {}/texture.csv and texture.json",
            texture_rows.len(),
            args.out.display()
        );
    }
    if !shadow_rows.is_empty() {
        if !args.no_table {
            println!("\n{}", shadows::table(&shadow_rows));
        }
        print!("{}", shadows::finding(&shadow_rows, args.budget));
        shadows::write_files(&args.out, &shadow_rows)?;
        println!(
            "wrote {} rows to {}/shadows.csv and shadows.json",
            shadow_rows.len(),
            args.out.display()
        );
        for p in shadow_plots::draw(&args.out, &shadow_rows, args.budget)? {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// The rows a run wrote beside a `report.json` (`texture.json`, `shadows.json`); none if it
/// wrote none (an older run), with a warning if the file is there but unreadable.
fn read_beside<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Vec<T> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    serde_json::from_str(&text).unwrap_or_else(|e| {
        eprintln!("warning: {}: {e}; its rows are left out", path.display());
        Vec::new()
    })
}

/// The sweep's rows, the machine, the texture rows and the shadow rows.
type Measurement = (
    Vec<shade::report::Row>,
    String,
    Vec<texture::TextureRow>,
    Vec<shadows::ShadowRow>,
);

fn measure(args: &ReportArgs) -> Result<Measurement> {
    let mut spec = if args.quick {
        SweepSpec::quick()
    } else {
        SweepSpec::full()
    };
    if let Some(frames) = args.frames {
        spec.warm_frames = frames.max(1);
    }
    let gpu = crate::exit::device_with_timestamps()?;
    let bench = Bench::new(gpu).context("creating the timing device")?;
    eprintln!(
        "measuring on {} ({}): {} configurations",
        bench.adapter(),
        if bench.has_timestamps() {
            "GPU time from timestamp queries"
        } else {
            "no timestamp queries: GPU time left empty"
        },
        spec.row_count()
    );
    let bar = progress_bar(spec.row_count());
    let rows = run_sweep(&spec, &bench, &mut |p| match p {
        Progress::Stage(s) => bar.set_message(s),
        Progress::Row(_) => bar.inc(1),
    })?;
    bar.finish_and_clear();
    // Cheap (four frames and a 16× reference), so the same size with --quick.
    let (width, height) = (256, 192);
    eprintln!("measuring texture filtering at {width}x{height}");
    let texture_rows = texture::run(&bench, width, height, spec.warm_frames)?;
    let shadow_spec = if args.quick {
        shadows::ShadowSpec::quick()
    } else {
        shadows::ShadowSpec::full()
    };
    eprintln!(
        "measuring shadow maps at {}x{}: {} configurations",
        shadow_spec.width,
        shadow_spec.height,
        shadow_spec.row_count()
    );
    let bar = progress_bar(shadow_spec.row_count() as u64);
    let shadow_rows = shadows::run(&bench, &shadow_spec, spec.warm_frames, &mut |r| {
        bar.set_message(format!("{} {} {}²", r.light, r.filter, r.resolution));
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    let machine = format!(
        "{} on {} CPU core(s)",
        bench.adapter(),
        std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
    );
    Ok((rows, machine, texture_rows, shadow_rows))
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
