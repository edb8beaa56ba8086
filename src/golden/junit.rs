//! `--junit FILE`: one JUnit `testcase` per scene, as CI systems read it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::results::{Case, Results, Status};

/// The JUnit XML of `results`, whose artefacts are in `out`.
pub fn junit(results: &Results, out: &Path) -> String {
    junit_for(results, out, "shade check")
}

/// [`junit`] for the command `tool` (`shade check` or `shade verify`): the suite's name, and
/// each testcase's class with dots for spaces.
pub fn junit_for(results: &Results, out: &Path, tool: &str) -> String {
    let class = tool.replace(' ', ".");
    let failures = results
        .cases
        .iter()
        .filter(|c| matches!(c.status, Status::Fail | Status::Missing))
        .count();
    let errors = results.count(Status::Error);
    let seconds: f64 = results.cases.iter().map(|c| c.seconds).sum();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let head = format!(
        "name=\"{tool}\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{seconds:.3}\"",
        results.cases.len()
    );
    let _ = writeln!(x, "<testsuites {head}>");
    let _ = writeln!(
        x,
        "  <testsuite {head} skipped=\"{}\">",
        results.count(Status::Skipped)
    );
    let _ = writeln!(
        x,
        "    <properties><property name=\"adapter\" value=\"{}\"/></properties>",
        escape(&results.adapter)
    );
    for case in &results.cases {
        let _ = write!(
            x,
            "    <testcase classname=\"{class}\" name=\"{}\"{} time=\"{:.3}\"",
            escape(&case.name),
            if case.scene.is_empty() {
                String::new()
            } else {
                format!(" file=\"{}\"", escape(&case.scene))
            },
            case.seconds
        );
        match case.status {
            Status::Pass => x.push_str("/>\n"),
            Status::Blessed => {
                let _ = write!(
                    x,
                    ">\n      <system-out>{}</system-out>\n    </testcase>\n",
                    text(&case.message)
                );
            }
            Status::Fail => failed(&mut x, case, out, "mismatch", "failure"),
            Status::Missing => failed(&mut x, case, out, "missing-reference", "failure"),
            Status::Error => failed(&mut x, case, out, "error", "error"),
            _ => {
                let _ = write!(
                    x,
                    ">\n      <skipped message=\"{}\"/>\n    </testcase>\n",
                    escape(&case.message)
                );
            }
        }
    }
    x.push_str("  </testsuite>\n</testsuites>\n");
    x
}

/// The body of a failing `case`: a `failure` or `error` of `kind` saying why, where its reference
/// is and how to act on it, then its artefacts as `[[ATTACHMENT|path]]` lines in `system-out`
/// (as Jenkins' JUnit attachments plugin and GitLab's test reports read them).
fn failed(x: &mut String, case: &Case, out: &Path, kind: &str, tag: &str) {
    let mut summary = format!("{}: {}", case.status.label(), case.message);
    let mut body = case.message.clone();
    if let Some(figures) = &case.figures {
        let _ = write!(body, "\n{}", figures.summary());
    }
    if let Some(reference) = &case.reference {
        let _ = write!(summary, "\nreference: {reference}");
        let _ = write!(body, "\nreference: {reference}");
    }
    if let Some(fix) = &case.fix {
        let _ = write!(summary, "\n{fix}");
        let _ = write!(body, "\n{fix}");
    }
    let _ = write!(
        x,
        ">\n      <{tag} type=\"{kind}\" message=\"{}\">{}</{tag}>\n",
        escape(&summary),
        text(&body)
    );
    let images = &case.images;
    let attachments: Vec<String> = [
        &images.actual,
        &images.diff,
        &images.reference,
        &images.flip,
    ]
    .into_iter()
    .flatten()
    .map(|image| format!("[[ATTACHMENT|{}]]", absolute(&out.join(image)).display()))
    .collect();
    if !attachments.is_empty() {
        let _ = write!(
            x,
            "      <system-out>\n{}\n      </system-out>\n",
            text(&attachments.join("\n"))
        );
    }
    x.push_str("    </testcase>\n");
}

/// `path` absolute: canonical where it exists, else made absolute against the working folder.
fn absolute(path: &Path) -> PathBuf {
    path.canonicalize()
        .or_else(|_| std::path::absolute(path))
        .unwrap_or_else(|_| path.to_path_buf())
}

/// `text` as XML text, its line breaks kept.
fn text(text: &str) -> String {
    escape(text).replace("&#10;", "\n")
}

/// `text` safe inside XML attributes and text.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            c if (c as u32) < 0x20 && c != '\t' => {}
            c => out.push(c),
        }
    }
    out
}
