//! `<out>/index.html`: one self-contained page (inline style and script, images by relative
//! path, nothing fetched) that shows failures first, each with reference, actual and heat map
//! side by side, a slider and a blink between reference and actual, a zoom on the worst pixel,
//! and the figures and rules it broke, the reference it was compared with and how to act on it;
//! passing scenes are collapsed. Failing and missing cases have a box each, ticked, and the page
//! shows the `shade check --accept` command for the ticked ones, with a button to copy it.

use std::fmt::Write as _;
use std::path::Path;

use super::junit::escape;
use super::results::{Case, Results, Status, TermFiles};

/// How many times the zoom magnifies, and the side of the region it shows, in image pixels.
const ZOOM: u32 = 8;
const ZOOM_SIDE: u32 = 24;

const STYLE: &str = r#"
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; color: #222; background: #fafafa; }
h1 { margin: 0 0 .2em; } h2 { margin: 0 0 .4em; font-size: 1.15em; }
.summary { font-size: 1.1em; }
.case { background: #fff; border: 1px solid #ddd; border-left: 6px solid #c00; padding: 1em;
        margin: 1em 0; border-radius: 4px; }
.case[data-status=missing] { border-left-color: #e80; }
.case[data-status=blessed] { border-left-color: #06c; }
.badge { font-size: .8em; padding: .1em .5em; border-radius: 3px; color: #fff; background: #c00;
         vertical-align: middle; }
[data-status=missing] .badge { background: #e80; } [data-status=blessed] .badge { background: #06c; }
.row { display: flex; flex-wrap: wrap; gap: 1em; align-items: flex-start; }
figure { margin: 0; } figcaption { font-size: .85em; color: #555; }
img { image-rendering: pixelated; border: 1px solid #ccc; background: #000; max-width: 480px; }
.slider { position: relative; display: inline-block; line-height: 0; }
.slider img { max-width: none; }
.slider .over { position: absolute; top: 0; left: 0; bottom: 0; overflow: hidden; width: 50%;
                border-right: 2px solid #fff; }
.slider.blink .over { width: 100% !important; border: 0; animation: blink 1s steps(1) infinite; }
@keyframes blink { 50% { visibility: hidden; } }
.zoom { width: calc(var(--side) * 1px); height: calc(var(--side) * 1px); border: 1px solid #ccc;
        image-rendering: pixelated; background-repeat: no-repeat; }
table.figures td { padding: 0 1em 0 0; } .why li { color: #900; }
.legend span { display: inline-block; width: 1em; height: 1em; vertical-align: middle;
               border: 1px solid #999; }
.accept { background: #fff; border: 1px solid #ddd; border-left: 6px solid #06c; padding: .6em 1em;
          border-radius: 4px; }
.accept pre { background: #f3f3f3; padding: .5em; white-space: pre-wrap; word-break: break-all;
              margin: .4em 0; }
.pick { font-size: .8em; font-weight: normal; margin-left: 1em; }
.fix { color: #333; background: #f3f3f3; padding: .3em .5em; }
details.passed { background: #fff; border: 1px solid #ddd; border-left: 6px solid #2a2;
                 padding: .6em 1em; border-radius: 4px; }
"#;

/// Marks every image decoded or not once the page has loaded (`data-decoded`), and counts them
/// on the body, so a headless browser's DOM says whether the report really shows its images;
/// drives the sliders and blink toggles.
const SCRIPT: &str = r#"
for (const s of document.querySelectorAll('input.slide')) {
  s.addEventListener('input', () => {
    document.getElementById(s.dataset.for).querySelector('.over').style.width = s.value + '%';
  });
}
for (const b of document.querySelectorAll('input.blink')) {
  b.addEventListener('change', () => {
    document.getElementById(b.dataset.for).classList.toggle('blink', b.checked);
  });
}
// The accept command follows the ticked boxes. `#untick=NAME` (repeatable) unticks cases on
// load: a hook for tests that load the page in a headless browser.
const command = document.getElementById('accept-command');
if (command) {
  const picks = [...document.querySelectorAll('input.accept-pick')];
  const copy = document.getElementById('accept-copy');
  const said = document.getElementById('accept-said');
  const update = () => {
    const words = picks.filter(p => p.checked).map(p => p.dataset.arg);
    command.dataset.count = words.length;
    command.textContent = words.length
      ? command.dataset.base + ' ' + words.join(' ')
      : '(tick the cases to accept)';
    copy.disabled = words.length === 0;
    said.textContent = '';
  };
  const unticked = new URLSearchParams(location.hash.slice(1)).getAll('untick');
  for (const p of picks) {
    if (unticked.includes(p.dataset.case)) p.checked = false;
    p.addEventListener('change', update);
  }
  update();
  // The clipboard may be refused (a file:// page, no permission): then the text is selected.
  const select = () => {
    let ok = false;
    try {
      const range = document.createRange();
      range.selectNodeContents(command);
      const selection = window.getSelection();
      selection.removeAllRanges();
      selection.addRange(range);
      ok = document.execCommand('copy');
    } catch (e) { ok = false; }
    said.textContent = ok ? 'copied' : 'selected: press Ctrl+C to copy';
  };
  copy.addEventListener('click', () => {
    try {
      navigator.clipboard.writeText(command.textContent)
        .then(() => { said.textContent = 'copied'; }, select);
    } catch (e) { select(); }
  });
}
window.addEventListener('load', () => {
  const images = [...document.querySelectorAll('img')];
  let decoded = 0;
  for (const i of images) {
    const ok = i.complete && i.naturalWidth > 0;
    i.dataset.decoded = ok ? 'yes' : 'no';
    if (ok) decoded++;
  }
  document.body.dataset.imagesTotal = images.length;
  document.body.dataset.imagesDecoded = decoded;
});
"#;

/// The report page of `results`, written into the folder `out` (as the user named it: the accept
/// command names it so).
pub fn html(results: &Results, out: &Path) -> String {
    page(results, out, &Flavour::CHECK)
}

/// What differs between the pages of `shade check` and `shade verify`.
pub struct Flavour<'a> {
    /// The command, in the title and heading.
    pub tool: &'a str,
    /// The paragraph under the summary; `None`: `shade check`'s tolerance and heat map legend.
    pub intro: Option<&'a str>,
    /// Whether failing cases may be accepted as references (the accept box and ticks).
    pub accept: bool,
}

impl Flavour<'_> {
    /// `shade check`'s page.
    pub const CHECK: Flavour<'static> = Flavour {
        tool: "shade check",
        intro: None,
        accept: true,
    };
}

/// The report page of `results` in `out`, as `flavour` says.
pub fn page(results: &Results, out: &Path, flavour: &Flavour<'_>) -> String {
    let mut h = String::new();
    let tool = escape(flavour.tool);
    let title = format!("{}: {}", flavour.tool, results.summary());
    let _ = write!(
        h,
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{}</title><style>{STYLE}</style></head>\n<body data-cases=\"{}\">\n\
         <h1>{tool}</h1>\n<p class=\"summary\">{}</p>\n",
        escape(&title),
        results.cases.len(),
        escape(&results.summary()),
    );
    if let Some(intro) = flavour.intro {
        let _ = writeln!(h, "<p>{intro} Adapter: {}.</p>", escape(&results.adapter));
    } else if results.cases.iter().any(|c| c.verified.is_none()) {
        tolerance_legend(&mut h, results);
    }
    if flavour.intro.is_none() && results.cases.iter().any(|c| c.verified.is_some()) {
        h.push_str(
            "<p>Cases marked <em>verified</em> were compared with shade's f64 reference within \
             its derived bounds (<code>shade verify</code>), not with a stored image and the \
             tolerance: there is nothing of theirs to accept.</p>\n",
        );
    }
    if flavour.accept {
        accept_box(&mut h, results, out);
    }
    body(&mut h, results, flavour);
    let _ = write!(h, "<script>{SCRIPT}</script>\n</body></html>\n");
    h
}

/// `shade check`'s tolerance and heat map legend.
fn tolerance_legend(h: &mut String, results: &Results) {
    let t = &results.tolerance;
    let _ = write!(
        h,
        "<p>Tolerance: deltas up to {} ignored, at most {:.4} % of pixels beyond that, none beyond {}. \
         Adapter: {}.{}</p>\n\
         <p class=\"legend\">Heat map: <span style=\"background:#333\"></span> equal · \
         <span style=\"background:#a0a0a0\"></span> light grey: within the tolerance (delta ≤ {}) · \
         <span style=\"background:linear-gradient(90deg,#a00000,#ffe600)\"></span> red to yellow: \
         beyond it, from delta {} up to the case's worst delta (each heat map's legend gives its \
         range; a case's own rules may set other limits and mask regions, which have a colour of their own).</p>\n",
        t.per_channel,
        t.max_bad_fraction * 100.0,
        t.hard_max,
        escape(&results.adapter),
        results
            .shard
            .map(|(k, n)| format!(" Shard {k} of {n}."))
            .unwrap_or_default(),
        t.per_channel,
        u32::from(t.per_channel) + 1,
    );
}

/// The cases: failures first, each shown; the passes collapsed.
fn body(h: &mut String, results: &Results, flavour: &Flavour<'_>) {
    let order = [
        Status::Fail,
        Status::Error,
        Status::Missing,
        Status::Blessed,
        Status::Skipped,
    ];
    for status in order {
        for case in results.cases.iter().filter(|c| c.status == status) {
            shown_case(h, case, flavour);
        }
    }
    let passed: Vec<&Case> = results
        .cases
        .iter()
        .filter(|c| c.status == Status::Pass)
        .collect();
    if !passed.is_empty() {
        let _ = writeln!(
            h,
            "<details class=\"passed\"><summary>{} passed</summary><ul>",
            passed.len()
        );
        for case in passed {
            let _ = writeln!(
                h,
                "<li class=\"case-passed\" data-name=\"{}\" data-status=\"pass\">{} <small>({})</small></li>",
                escape(&case.name),
                escape(&case.name),
                passed_details(case)
            );
        }
        h.push_str("</ul></details>\n");
    }
}

/// What a passed case's line says after its name: its scene, figures and reference (or that it
/// was verified), each where known.
fn passed_details(case: &Case) -> String {
    let mut parts = Vec::new();
    if !case.scene.is_empty() {
        parts.push(escape(&case.scene));
    }
    if case.verified.is_some() {
        parts.push("verified".to_owned());
    } else if let Some(f) = &case.figures {
        parts.push(f.summary());
    }
    if let Some(r) = &case.reference {
        parts.push(format!("reference <code>{}</code>", escape(r)));
    }
    parts.join("; ")
}

/// A failing, missing or blessed case, shown open.
fn shown_case(h: &mut String, case: &Case, flavour: &Flavour<'_>) {
    let id = format!("case-{}", case.name);
    let name = escape(&case.name);
    let _ = writeln!(
        h,
        "<section class=\"case\" id=\"{}\" data-name=\"{name}\" data-status=\"{}\">\n\
         <h2>{name} <span class=\"badge\">{}</span>{}</h2>\n<p><code>{}</code></p>",
        escape(&id),
        status_word(case.status),
        case.status.label(),
        if flavour.accept {
            pick(case)
        } else {
            String::new()
        },
        escape(&case.scene)
    );
    if let Some(reference) = &case.reference {
        let _ = writeln!(
            h,
            "<p class=\"reference\">Reference: <code>{}</code></p>",
            escape(reference)
        );
    }
    if let Some(fix) = &case.fix {
        let _ = writeln!(h, "<p class=\"fix\">{}</p>", escape(fix));
    }
    if !case.message.is_empty() {
        h.push_str("<ul class=\"why\">");
        for line in case.message.lines() {
            let _ = write!(h, "<li>{}</li>", escape(line));
        }
        h.push_str("</ul>\n");
    }
    if let Some(f) = &case.figures {
        let _ = writeln!(
            h,
            "<table class=\"figures\"><tr><td>size</td><td>{}×{}</td></tr>\
             <tr><td>max delta</td><td>{}</td></tr>\
             <tr><td>bad pixels</td><td>{} ({:.4} %)</td></tr>\
             <tr><td>where</td><td>{}</td></tr></table>",
            f.size.0,
            f.size.1,
            f.max_delta,
            f.bad_pixels,
            f.bad_fraction * 100.0,
            f.bad_bbox
                .map(|[x0, y0, x1, y1]| format!("x {x0}–{x1}, y {y0}–{y1}"))
                .unwrap_or_else(|| "—".to_owned())
        );
    }
    h.push_str("<div class=\"row\">\n");
    let images = &case.images;
    for (label, src) in [
        ("reference", &images.reference),
        ("actual", &images.actual),
        ("heat map", &images.diff),
    ] {
        if let Some(src) = src {
            let _ = writeln!(
                h,
                "<figure><figcaption>{label}</figcaption><img src=\"{}\" alt=\"{label} of {name}\"></figure>",
                escape(src)
            );
        }
    }
    h.push_str("</div>\n");
    if let (Some(reference), Some(actual)) = (&images.reference, &images.actual) {
        let slider = format!("{id}-slider");
        let _ = writeln!(
            h,
            "<p>Reference (left) against actual (right of the line):</p>\n\
             <div class=\"slider\" id=\"{s}\"><img src=\"{r}\" alt=\"reference of {name}\">\
             <div class=\"over\"><img src=\"{a}\" alt=\"actual of {name}\"></div></div>\n\
             <p><input type=\"range\" class=\"slide\" data-for=\"{s}\" min=\"0\" max=\"100\" value=\"50\" \
             aria-label=\"slider between reference and actual\"> \
             <label><input type=\"checkbox\" class=\"blink\" data-for=\"{s}\"> blink</label></p>",
            s = escape(&slider),
            r = escape(reference),
            a = escape(actual),
        );
        if let Some((x, y)) = case.figures.as_ref().and_then(|f| f.worst) {
            zoom(h, case, (x, y), reference, actual);
        }
    }
    if let Some(verified) = &case.verified {
        term_images(h, &verified.terms);
    }
    h.push_str("</section>\n");
}

/// A verified case's guilty terms: each one's GPU image, reference and heat map.
fn term_images(h: &mut String, terms: &[TermFiles]) {
    for t in terms {
        let name = escape(&t.name);
        let _ = writeln!(
            h,
            "<h3 class=\"term\">{name}</h3>\n<div class=\"row term-images\">"
        );
        for (label, src) in [
            ("GPU", &t.gpu),
            ("reference", &t.reference),
            ("heat map", &t.heat),
        ] {
            let _ = writeln!(
                h,
                "<figure><figcaption>{label}</figcaption><img src=\"{}\" alt=\"{label} of {name}\"></figure>",
                escape(src)
            );
        }
        h.push_str("</div>\n");
    }
}

/// Whether `case` may be accepted (its actual image made its reference), and ticked at first.
fn acceptable(case: &Case) -> Option<bool> {
    if case.verified.is_some() {
        return None;
    }
    match case.status {
        Status::Fail | Status::Missing => Some(true),
        Status::Error if case.images.actual.is_some() => Some(false),
        _ => None,
    }
}

/// The box that puts `case` into the accept command, where it may be accepted.
fn pick(case: &Case) -> String {
    acceptable(case).map_or_else(String::new, |ticked| {
        format!(
            "<label class=\"pick\"><input type=\"checkbox\" class=\"accept-pick\" \
             data-case=\"{}\" data-arg=\"{}\"{}> accept</label>",
            escape(&case.name),
            escape(&shell_word(&case.name)),
            if ticked { " checked" } else { "" }
        )
    })
}

/// "Accept the ticked cases": the command, as the page opens (the script keeps it current).
fn accept_box(h: &mut String, results: &Results, out: &Path) {
    let cases: Vec<(&Case, bool)> = results
        .cases
        .iter()
        .filter_map(|c| acceptable(c).map(|ticked| (c, ticked)))
        .collect();
    if cases.is_empty() {
        return;
    }
    let folder = out.display().to_string();
    let base = format!("shade check --accept {}", shell_word(&folder));
    let ticked: Vec<String> = cases
        .iter()
        .filter(|(_, ticked)| *ticked)
        .map(|(c, _)| shell_word(&c.name))
        .collect();
    let command = if ticked.is_empty() {
        "(tick the cases to accept)".to_owned()
    } else {
        format!("{base} {}", ticked.join(" "))
    };
    let _ = writeln!(
        h,
        "<section class=\"accept\" id=\"accept\"><h2>Accept the ticked cases</h2>\n\
         <p>If the actual images of the ticked cases below are right, this makes them their \
         references (run it where the references live, with this folder, <code>{}</code>, as \
         it is here or downloaded from CI):</p>\n\
         <pre><code id=\"accept-command\" data-base=\"{}\" data-count=\"{}\">{}</code></pre>\n\
         <p><button type=\"button\" id=\"accept-copy\">Copy</button> \
         <span id=\"accept-said\" aria-live=\"polite\"></span></p></section>",
        escape(&folder),
        escape(&base),
        ticked.len(),
        escape(&command)
    );
}

/// `word` as one word of a POSIX shell command line: as it is where that is safe, else quoted.
fn shell_word(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_./=+:@%,".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_owned()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// The region around the worst pixel, magnified, in the reference and the actual image.
fn zoom(h: &mut String, case: &Case, (x, y): (u32, u32), reference: &str, actual: &str) {
    let (w, hgt) = case.figures.as_ref().map_or((0, 0), |f| f.size);
    let x0 = x
        .saturating_sub(ZOOM_SIDE / 2)
        .min(w.saturating_sub(ZOOM_SIDE));
    let y0 = y
        .saturating_sub(ZOOM_SIDE / 2)
        .min(hgt.saturating_sub(ZOOM_SIDE));
    let side = ZOOM_SIDE * ZOOM;
    let region = |src: &str| {
        format!(
            "style=\"--side:{side};background-image:url('{}');background-size:{}px {}px;\
             background-position:-{}px -{}px\"",
            escape(src),
            w * ZOOM,
            hgt * ZOOM,
            x0 * ZOOM,
            y0 * ZOOM
        )
    };
    let _ = writeln!(
        h,
        "<p>The worst pixel, ({x}, {y}), ×{ZOOM}:</p><div class=\"row\">\
         <figure><figcaption>reference</figcaption><div class=\"zoom\" {}></div></figure>\
         <figure><figcaption>actual</figcaption><div class=\"zoom\" {}></div></figure></div>",
        region(reference),
        region(actual)
    );
}

fn status_word(status: Status) -> &'static str {
    match status {
        Status::Pass => "pass",
        Status::Fail => "fail",
        Status::Missing => "missing",
        Status::Blessed => "blessed",
        Status::Error => "error",
        _ => "skipped",
    }
}
