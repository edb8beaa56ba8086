//! Where a command's time and memory went: named laps since a start, and the process's peak
//! resident memory, printed as one JSON object (`shade render --stats`, read by `shade bench`).

use std::path::Path;
use std::time::Instant;

/// Laps of one render.
pub struct Stats {
    start: Instant,
    last: Instant,
    laps: Vec<(&'static str, f64)>,
}

impl Stats {
    /// Laps counted from `start`.
    pub fn new(start: Instant) -> Self {
        Self {
            start,
            last: start,
            laps: Vec::new(),
        }
    }

    /// Milliseconds since the last lap, under `name`.
    pub fn lap(&mut self, name: &'static str) {
        let now = Instant::now();
        self.laps
            .push((name, (now - self.last).as_secs_f64() * 1e3));
        self.last = now;
    }

    /// Prints the laps, the total and the peak memory as one JSON line on stderr.
    pub fn print(&self, scene_path: Option<&Path>, (width, height): (u32, u32)) {
        let mut object = serde_json::Map::new();
        let name = scene_path.map_or_else(|| "demo".to_owned(), |p| p.display().to_string());
        object.insert("scene".into(), name.into());
        object.insert("width".into(), width.into());
        object.insert("height".into(), height.into());
        for (name, ms) in &self.laps {
            object.insert((*name).into(), round(*ms).into());
        }
        let total = self.last - self.start;
        object.insert("total_ms".into(), round(total.as_secs_f64() * 1e3).into());
        if let Some(mb) = peak_mb() {
            object.insert("peak_mb".into(), round(mb).into());
        }
        eprintln!("{}", serde_json::Value::Object(object));
    }
}

fn round(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// The process's peak resident memory in MiB (`VmHWM`), where the system reports it (Linux).
pub fn peak_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}
