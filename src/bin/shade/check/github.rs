//! Under GitHub Actions (`GITHUB_ACTIONS=true`): one `::error` workflow command per failing case
//! on stdout (an annotation on the scene file, in the run's summary and the pull request's diff),
//! and a Markdown step summary appended to `$GITHUB_STEP_SUMMARY`. Nothing anywhere else.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use shade::golden::results::{Case, Results};

/// Annotates the failures of `results` (whose artefacts are in `out`) where GitHub shows them.
///
/// A step summary that cannot be written is a warning, not the run's error: the check's own
/// outcome (its exit status) must not change because of it.
pub fn report(results: &Results, out: &Path) -> Result<()> {
    report_for(results, out, "shade check")
}

/// [`report`] for the command `tool` (`shade check` or `shade verify`), named in each title and
/// in the summary's heading.
pub fn report_for(results: &Results, out: &Path, tool: &str) -> Result<()> {
    if std::env::var("GITHUB_ACTIONS").as_deref() != Ok("true") {
        return Ok(());
    }
    let mut commands = String::new();
    for case in results.cases.iter().filter(|c| c.status.is_failure()) {
        commands.push_str(&annotation(case, out, tool));
        commands.push('\n');
    }
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(commands.as_bytes())
        .and_then(|()| stdout.flush())
        .context("cannot write the GitHub annotations")?;
    if let Some(path) = std::env::var_os("GITHUB_STEP_SUMMARY").filter(|p| !p.is_empty()) {
        let text = summary(results, out, tool);
        // Other steps write there too: append, in one write, never truncate.
        let appended = std::fs::OpenOptions::new()
            .append(true)
            .create(true)
            .open(&path)
            .and_then(|mut f| f.write_all(text.as_bytes()));
        if let Err(e) = appended {
            eprintln!(
                "warning: cannot append the step summary to {}: {e}",
                Path::new(&path).display()
            );
        }
    }
    Ok(())
}

/// The `::error` workflow command of a failing `case`.
fn annotation(case: &Case, out: &Path, tool: &str) -> String {
    let mut properties = Vec::new();
    if !case.scene.is_empty() {
        properties.push(format!("file={}", property(&case.scene)));
    }
    properties.push(format!(
        "title={}",
        property(&format!("{tool}: {} {}", case.name, case.status.label()))
    ));
    format!(
        "::error {}::{}",
        properties.join(","),
        data(&message(case, out).join("\n"))
    )
}

/// The lines of a failing case's annotation: why, the figures, the files and how to act.
fn message(case: &Case, out: &Path) -> Vec<String> {
    let mut lines = vec![case
        .message
        .lines()
        .next()
        .unwrap_or(case.status.label())
        .to_owned()];
    if let Some(figures) = &case.figures {
        lines.push(figures.summary());
    }
    if let Some(reference) = &case.reference {
        lines.push(format!("reference: {reference}"));
    }
    if let Some(actual) = &case.images.actual {
        lines.push(format!("actual: {}", out.join(actual).display()));
    }
    if let Some(fix) = &case.fix {
        lines.push(fix.clone());
    }
    lines
}

/// A workflow command's message, escaped as GitHub's toolkit does (`escapeData`).
fn data(text: &str) -> String {
    text.replace('%', "%25")
        .replace('\r', "%0D")
        .replace('\n', "%0A")
}

/// A workflow command's property value (`escapeProperty`).
fn property(text: &str) -> String {
    data(text).replace(':', "%3A").replace(',', "%2C")
}

/// The Markdown step summary of `results`.
fn summary(results: &Results, out: &Path, tool: &str) -> String {
    let mut s = String::new();
    // A blank line first: what another step wrote may end in a paragraph.
    let _ = writeln!(s, "\n## {tool}\n\n**{}**\n", results.summary());
    let _ = writeln!(
        s,
        "Adapter: {}; backend: {}.\n",
        inline(&results.adapter),
        inline(results.backend.as_deref().unwrap_or("unknown"))
    );
    let failing: Vec<&Case> = results
        .cases
        .iter()
        .filter(|c| c.status.is_failure())
        .collect();
    if failing.is_empty() {
        s.push_str("No case failed.\n\n");
        return s;
    }
    s.push_str("| case | status | max delta | bad pixels | reference | actual |\n");
    s.push_str("| --- | --- | ---: | ---: | --- | --- |\n");
    for case in &failing {
        let (delta, bad) = case.figures.as_ref().map_or_else(
            || ("—".to_owned(), "—".to_owned()),
            |f| {
                (
                    f.max_delta.to_string(),
                    format!("{} ({:.4} %)", f.bad_pixels, f.bad_fraction * 100.0),
                )
            },
        );
        let _ = writeln!(
            s,
            "| {} | {} | {delta} | {bad} | {} | {} |",
            cell(&case.name),
            case.status.label(),
            case.reference.as_deref().map_or("—".to_owned(), inline),
            case.images
                .actual
                .as_deref()
                .map_or("—".to_owned(), |a| inline(
                    &out.join(a).display().to_string()
                )),
        );
    }
    s.push('\n');
    let fixes: Vec<&&Case> = failing.iter().filter(|c| c.fix.is_some()).collect();
    if !fixes.is_empty() {
        s.push_str("How to act on each:\n\n");
        for case in fixes {
            let _ = writeln!(
                s,
                "- **{}**: {}",
                cell(&case.name),
                cell(case.fix.as_deref().unwrap_or_default())
            );
        }
        s.push('\n');
    }
    let folder = out.display().to_string();
    let act = if tool == "shade check" {
        ", and run `shade check --accept <folder>` (or `shade check --accept <folder> NAME …` \
         for some of the cases) to make its actual images the references"
    } else {
        ""
    };
    let _ = writeln!(
        s,
        "The artefacts (actual images, heat maps, reference copies, `results.json`, `index.html`) \
         are in {}: upload that `--out` folder as an artefact of the job (for instance with \
         `actions/upload-artifact`, `path: {folder}`, `if: failure()`), download it and look at \
         its `index.html`{act}.\n",
        inline(&folder),
    );
    s
}

/// `text` as Markdown inline code inside a table cell.
fn inline(text: &str) -> String {
    let fence = if text.contains('`') { "`` " } else { "`" };
    let close = if text.contains('`') { " ``" } else { "`" };
    format!(
        "{fence}{}{close}",
        text.replace('|', "\\|").replace('\n', " ")
    )
}

/// `text` safe inside a Markdown table cell (and as plain Markdown text).
fn cell(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    // Inside a code span entities are shown as typed, and `<` cannot open a tag.
    let mut code = false;
    for c in text.chars() {
        match c {
            '`' => {
                code = !code;
                out.push(c);
            }
            '|' => out.push_str("\\|"),
            '<' if !code => out.push_str("&lt;"),
            '>' if !code => out.push_str("&gt;"),
            '\r' => {}
            '\n' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_follows_the_toolkit() {
        assert_eq!(data("a%b\r\nc:d,e"), "a%25b%0D%0Ac:d,e");
        assert_eq!(property("a%b\r\nc:d,e"), "a%25b%0D%0Ac%3Ad%2Ce");
    }
}
