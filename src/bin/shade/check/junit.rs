//! `--junit FILE`: one JUnit `testcase` per scene, as CI systems read it.

use std::fmt::Write as _;

use shade::golden::results::{Results, Status};

/// The JUnit XML of `results`.
pub fn junit(results: &Results, _out: &std::path::Path) -> String {
    let failures = results
        .cases
        .iter()
        .filter(|c| matches!(c.status, Status::Fail | Status::Missing))
        .count();
    let errors = results.count(Status::Error);
    let seconds: f64 = results.cases.iter().map(|c| c.seconds).sum();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let head = format!(
        "name=\"shade check\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{seconds:.3}\"",
        results.cases.len()
    );
    let _ = writeln!(x, "<testsuites {head}>");
    let _ = writeln!(x, "  <testsuite {head} skipped=\"0\">");
    let _ = writeln!(
        x,
        "    <properties><property name=\"adapter\" value=\"{}\"/></properties>",
        escape(&results.adapter)
    );
    for case in &results.cases {
        let _ = write!(
            x,
            "    <testcase classname=\"shade.check\" name=\"{}\" file=\"{}\" time=\"{:.3}\"",
            escape(&case.name),
            escape(&case.scene),
            case.seconds
        );
        let figures = case
            .figures
            .as_ref()
            .map(|f| f.summary())
            .unwrap_or_default();
        let body = |kind: &str, tag: &str| {
            format!(
                ">\n      <{tag} type=\"{kind}\" message=\"{}\">{}</{tag}>\n    </testcase>\n",
                escape(&format!("{}: {}", case.status.label(), case.message)),
                escape(&format!("{}\n{figures}", case.message)).replace("&#10;", "\n")
            )
        };
        match case.status {
            Status::Pass => x.push_str("/>\n"),
            Status::Blessed => {
                let _ = write!(
                    x,
                    ">\n      <system-out>{}</system-out>\n    </testcase>\n",
                    escape(&case.message).replace("&#10;", "\n")
                );
            }
            Status::Fail => x.push_str(&body("mismatch", "failure")),
            Status::Missing => x.push_str(&body("missing-reference", "failure")),
            Status::Error => x.push_str(&body("error", "error")),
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
