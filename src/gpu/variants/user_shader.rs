//! A user's WGSL function checked before it is compiled, with errors in the user's own terms:
//! a missing `user_shade` or a wrong signature said plainly, and every error of naga's located in
//! the user's source (line 1 = the first line the user wrote) with the caret diagram of the user's
//! own lines — never a line of the wrapper shade composes around it ([`WgslFiles::user_variant_source`]).
//!
//! The user's source goes first in the composed module, so a span inside it has the same byte
//! offsets in the user's text; spans beyond it lie in shade's wrapper and are dropped from the
//! diagram (or, for a name that collides with one of shade's, named in the message).

use std::ops::Range;

use super::key::{FeatureKey, PipelineKind};
use super::sources::WgslFiles;

/// The signature shade calls a user's function with.
pub const USER_SHADE_SIGNATURE: &str = "fn user_shade(s: Surface) -> vec3<f32>";

/// Checks the user's WGSL `user_wgsl` as shade composes it (for `files`), before anything is
/// built: naga's parse and validation of the whole module, with the function's name and
/// signature checked first.
///
/// # Errors
/// The message to show the user: `path` (a file name, or `user shader`) locates each error in
/// the user's own lines, with naga's caret diagram of them.
pub fn check_user_wgsl(files: &WgslFiles, path: &str, user_wgsl: &str) -> Result<(), String> {
    let decls = scan(user_wgsl);
    let Some(shade_fn) = decls.functions.iter().find(|f| f.name == "user_shade") else {
        return Err(missing(path, user_wgsl, &decls));
    };
    let wrong = signature_errors(path, user_wgsl, shade_fn, &decls.aliases);
    if !wrong.is_empty() {
        return Err(wrong.join("\n"));
    }
    let source = files.user_variant_source(&FeatureKey::general(PipelineKind::Custom), user_wgsl);
    let found = match naga::front::wgsl::parse_str(&source) {
        Err(e) => Found {
            message: e.message().to_owned(),
            labels: e.labels().map(|(s, l)| (s, l.to_owned())).collect(),
            notes: e.notes().map(|n| format!("note: {n}")).collect(),
        },
        Ok(module) => {
            let validated = naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::empty(),
            )
            .validate(&module);
            match validated {
                Ok(_) => return Ok(()),
                Err(e) => {
                    let mut notes = Vec::new();
                    let mut cause: &dyn std::error::Error = e.as_inner();
                    while let Some(next) = cause.source() {
                        notes.extend(plain_note(&module, &next.to_string()));
                        cause = next;
                    }
                    // Only the innermost spans, so the location is the offending expression
                    // rather than the start of the function holding it.
                    let spans: Vec<(naga::Span, String)> =
                        e.spans().map(|(s, l)| (*s, plain_label(l))).collect();
                    let holds_another = |outer: &naga::Span| {
                        spans.iter().any(|(inner, _)| {
                            inner != outer
                                && outer
                                    .to_range()
                                    .zip(inner.to_range())
                                    .is_some_and(|(o, i)| o.start <= i.start && i.end <= o.end)
                        })
                    };
                    let labels = spans
                        .iter()
                        .filter(|(s, _)| !holds_another(s))
                        .cloned()
                        .collect();
                    Found {
                        message: plain_message(&e.as_inner().to_string()),
                        labels,
                        notes,
                    }
                }
            }
        }
    };
    Err(found.in_users_terms(path, user_wgsl))
}

/// An error of naga's: its message, labelled spans (in the composed source) and notes.
struct Found {
    message: String,
    labels: Vec<(naga::Span, String)>,
    notes: Vec<String>,
}

impl Found {
    /// This error told over the user's source alone: the labels inside it kept, those in the
    /// wrapper dropped; a redefinition of one of shade's names says which.
    fn in_users_terms(self, path: &str, user: &str) -> String {
        let end = user.len();
        let in_user = |span: &naga::Span| span.to_range().is_some_and(|r| r.end <= end);
        let (mine, theirs): (Vec<_>, Vec<_>) =
            self.labels.into_iter().partition(|(s, _)| in_user(s));
        let primary_in_wrapper = theirs.first().is_some_and(|first| {
            mine.first().is_none_or(|m| {
                first.0.to_range().map(|r| r.start) < m.0.to_range().map(|r| r.start)
            })
        });
        if let (Some(name), false) = (redefined(&self.message), theirs.is_empty()) {
            let labels = mine
                .iter()
                .map(|(s, _)| (*s, format!("your `{name}`")))
                .collect();
            let notes = vec![format!(
                "note: shade's own code defines `{name}` (docs/wgsl.md lists what it defines); \
                 use another name for yours"
            )];
            return diagnostic(
                path,
                user,
                format!("`{name}` is a name shade defines: rename yours"),
                labels,
                notes,
            );
        }
        let mut notes = self.notes;
        let message = if mine.is_empty() {
            notes.push(
                "note: naga found this in shade's code that calls yours, not in your lines; \
                 `shade::gpu::low_level::custom_shader_source(wgsl)` prints the whole module it checked"
                    .to_owned(),
            );
            format!(
                "{} does not fit shade's wrapper: {}",
                who(path),
                self.message
            )
        } else {
            if primary_in_wrapper {
                notes.push(
                    "note: naga found this where shade's code uses your lines marked here"
                        .to_owned(),
                );
            }
            self.message
        };
        diagnostic(path, user, message, mine, notes)
    }
}

/// naga's label of a span of the IR (`naga::ir::Function [14]`) in words.
fn plain_label(label: &str) -> String {
    if label.starts_with("naga::ir::Function [") {
        "in this function".to_owned()
    } else if label.starts_with("naga::ir::Expression [") {
        "this expression".to_owned()
    } else {
        label.to_owned()
    }
}

/// naga's `Function [14] 'user_shade' is invalid` without the handle.
fn plain_message(message: &str) -> String {
    match message
        .strip_prefix("Function [")
        .and_then(|rest| rest.split_once("] '"))
        .and_then(|(_, rest)| rest.strip_suffix("' is invalid"))
    {
        Some(name) => format!("function `{name}` is invalid"),
        None => message.to_owned(),
    }
}

/// A note of naga's in words: `Call to [13] is invalid` with the called function's name for the
/// handle, `Expression [5] is invalid` (the label says which) left out.
fn plain_note(module: &naga::Module, note: &str) -> Option<String> {
    if note.starts_with("Expression [") && note.ends_with("] is invalid") {
        return None;
    }
    let called = note
        .strip_prefix("Call to [")
        .and_then(|rest| rest.strip_suffix("] is invalid"))
        .and_then(|index| index.parse::<usize>().ok())
        .and_then(|index| module.functions.iter().find(|(h, _)| h.index() == index))
        .and_then(|(_, f)| f.name.as_deref());
    Some(match called {
        Some(name) => format!("the call to `{name}` is invalid"),
        None => wgsl_types(note),
    })
}

/// `text` with naga's Debug form of the 32-bit scalar and vector types (`Vector { size: Tri,
/// scalar: Scalar { kind: Float, width: 4 } }`) spelled as in WGSL (`vec3<f32>`).
fn wgsl_types(text: &str) -> String {
    let mut out = text.to_owned();
    for (kind, wgsl) in [
        ("Float", "f32"),
        ("Sint", "i32"),
        ("Uint", "u32"),
        ("Bool", "bool"),
    ] {
        let scalar = format!(
            "Scalar {{ kind: {kind}, width: {} }}",
            if kind == "Bool" { 1 } else { 4 }
        );
        for (size, n) in [("Bi", 2), ("Tri", 3), ("Quad", 4)] {
            out = out.replace(
                &format!("Vector {{ size: {size}, scalar: {scalar} }}"),
                &format!("vec{n}<{wgsl}>"),
            );
        }
        out = out.replace(&format!("Scalar({scalar})"), wgsl);
    }
    out
}

/// The name in naga's "redefinition of `NAME`".
fn redefined(message: &str) -> Option<&str> {
    message
        .strip_prefix("redefinition of `")
        .and_then(|rest| rest.strip_suffix('`'))
}

/// `path` in prose: "the user shader" for the default name, else the path itself.
fn who(path: &str) -> String {
    if path == "user shader" {
        "the user shader".to_owned()
    } else {
        path.to_owned()
    }
}

/// naga's diagnostic (`error: …`, the caret diagram, `= note: …`) over the user's source alone.
fn diagnostic(
    path: &str,
    user: &str,
    message: String,
    labels: Vec<(naga::Span, String)>,
    notes: Vec<String>,
) -> String {
    let mut error = naga::WithSpan::new(Message::new(message, notes));
    for (span, label) in labels {
        error = error.with_span(span, label);
    }
    error.emit_to_string_with_path(user, path)
}

/// An error message whose notes are its chain of sources (how naga's [`naga::WithSpan`] prints
/// notes).
#[derive(Debug)]
struct Message {
    text: String,
    next: Option<Box<Message>>,
}

impl Message {
    fn new(text: String, notes: Vec<String>) -> Self {
        let next = notes
            .into_iter()
            .rev()
            .fold(None, |next, text| Some(Box::new(Message { text, next })));
        Message { text, next }
    }
}

impl std::fmt::Display for Message {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

impl std::error::Error for Message {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.next.as_deref().map(|m| m as _)
    }
}

/// The message for a source without `fn user_shade`, naming the functions that look like it.
fn missing(path: &str, user: &str, decls: &Decls) -> String {
    let message = format!(
        "{} defines no `user_shade`: define `{USER_SHADE_SIGNATURE}`",
        who(path)
    );
    // Those taking a `Surface`; else those of one parameter returning vec3<f32>.
    let takes_surface = |f: &&FnDecl| f.params.len() == 1 && f.params[0] == "Surface";
    let mut candidates: Vec<&FnDecl> = decls.functions.iter().filter(takes_surface).collect();
    if candidates.is_empty() {
        candidates = decls
            .functions
            .iter()
            .filter(|f| f.params.len() <= 1 && f.returns_vec3())
            .collect();
    }
    let labels = candidates
        .iter()
        .map(|f| (span(&f.name_at), "rename this to `user_shade`".to_owned()))
        .collect();
    let mut notes = Vec::new();
    if !candidates.is_empty() {
        let names: Vec<String> = candidates.iter().map(|f| format!("`{}`", f.name)).collect();
        notes.push(format!(
            "note: found {}; rename it to `user_shade`",
            names.join(", ")
        ));
    }
    notes.push("note: shade calls it once per pixel; docs/wgsl.md says what it may use".to_owned());
    diagnostic(path, user, message, labels, notes)
}

/// The plain messages for a `user_shade` of another signature than shade calls.
fn signature_errors(path: &str, user: &str, f: &FnDecl, aliases: &[String]) -> Vec<String> {
    let line = line_of(user, f.name_at.start);
    let mut out = Vec::new();
    let is_alias = |t: &str| aliases.iter().any(|a| a == t);
    let param_ok = f.params.len() == 1 && (f.params[0] == "Surface" || is_alias(&f.params[0]));
    if !param_ok {
        let declared = one_line(&user[f.params_at.clone()]);
        out.push(diagnostic(
            path,
            user,
            format!("`user_shade` must take one `Surface`; your line {line} declares `{declared}`"),
            vec![(
                span(&f.params_at),
                "shade passes one `s: Surface`".to_owned(),
            )],
            vec![format!("note: shade calls `{USER_SHADE_SIGNATURE}`")],
        ));
    }
    let ret_ok = f.returns_vec3()
        || f.ret
            .as_ref()
            .is_some_and(|(t, _)| is_alias(t) || t.starts_with('@'));
    if !ret_ok {
        let (message, at) = match &f.ret {
            Some((_, at)) => (
                format!(
                    "`user_shade` must return vec3<f32>; your line {line} declares `-> {}`",
                    one_line(&user[at.clone()])
                ),
                at.clone(),
            ),
            None => (
                format!(
                    "`user_shade` must return vec3<f32>; your line {line} declares no return type"
                ),
                f.params_at.clone(),
            ),
        };
        out.push(diagnostic(
            path,
            user,
            message,
            vec![(
                span(&at),
                "shade expects `-> vec3<f32>`: linear RGB".to_owned(),
            )],
            vec![format!("note: shade calls `{USER_SHADE_SIGNATURE}`")],
        ));
    }
    out
}

fn span(r: &Range<usize>) -> naga::Span {
    naga::Span::from(r.clone())
}

/// The 1-based line of byte `at` in `text`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at].matches('\n').count() + 1
}

/// `text` with its runs of white space as one space, and none just inside brackets.
fn one_line(text: &str) -> String {
    text.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .replace("( ", "(")
        .replace(" )", ")")
        .replace(" ,", ",")
}

/// `text` with every space removed: a type as written, compared.
fn squeeze(text: &str) -> String {
    text.chars().filter(|c| !c.is_whitespace()).collect()
}

/// The module-scope functions and type aliases of a user's source, found lexically (so even a
/// source naga cannot parse, or one that only parses with shade's wrapper, is understood).
#[derive(Debug, Default)]
struct Decls {
    functions: Vec<FnDecl>,
    aliases: Vec<String>,
}

/// One `fn NAME(PARAMS) -> RET` of the user's: byte ranges in the user's source.
#[derive(Debug)]
struct FnDecl {
    name: String,
    name_at: Range<usize>,
    /// The parameter list, parentheses included.
    params_at: Range<usize>,
    /// Each parameter's type, spaces removed.
    params: Vec<String>,
    /// The return type (spaces removed) and where it is written.
    ret: Option<(String, Range<usize>)>,
}

impl FnDecl {
    fn returns_vec3(&self) -> bool {
        self.ret
            .as_ref()
            .is_some_and(|(t, _)| t == "vec3<f32>" || t == "vec3f")
    }
}

/// `src` with its comments blanked out (newlines kept), so byte offsets stay those of `src`.
fn blank_comments(src: &str) -> Vec<u8> {
    let mut out = src.as_bytes().to_vec();
    let b = src.as_bytes();
    let mut i = 0;
    let mut depth = 0usize;
    let mut line_comment = false;
    while i < b.len() {
        if line_comment {
            if b[i] == b'\n' {
                line_comment = false;
            } else {
                out[i] = b' ';
            }
            i += 1;
        } else if depth > 0 || b[i..].starts_with(b"/*") {
            if b[i..].starts_with(b"/*") {
                depth += 1;
                out[i..i + 2].copy_from_slice(b"  ");
                i += 2;
            } else if b[i..].starts_with(b"*/") {
                depth -= 1;
                out[i..i + 2].copy_from_slice(b"  ");
                i += 2;
            } else {
                if b[i] != b'\n' {
                    out[i] = b' ';
                }
                i += 1;
            }
        } else if b[i..].starts_with(b"//") {
            line_comment = true;
        } else {
            i += 1;
        }
    }
    out
}

fn is_ident_byte(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_' || c >= 0x80
}

/// The functions and aliases declared at module scope in `src`.
fn scan(src: &str) -> Decls {
    let b = blank_comments(src);
    let mut decls = Decls::default();
    let mut depth = 0i32;
    let mut i = 0;
    let skip_ws = |mut i: usize| {
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        i
    };
    let ident = |i: usize| {
        let mut j = i;
        while j < b.len() && is_ident_byte(b[j]) {
            j += 1;
        }
        j
    };
    while i < b.len() {
        let c = b[i];
        if c == b'{' {
            depth += 1;
        } else if c == b'}' {
            depth -= 1;
        } else if is_ident_byte(c) && (i == 0 || !is_ident_byte(b[i - 1])) {
            let end = ident(i);
            let word = &src[i..end];
            if depth == 0 && word == "alias" {
                let at = skip_ws(end);
                decls.aliases.push(src[at..ident(at)].to_owned());
            } else if depth == 0 && word == "fn" {
                if let Some(f) = function(src, &b, end) {
                    decls.functions.push(f);
                }
            }
            i = end;
            continue;
        }
        i += 1;
    }
    decls
}

/// The function whose name follows `fn` ending at `at`, if it is well formed up to its body.
fn function(src: &str, b: &[u8], at: usize) -> Option<FnDecl> {
    let skip_ws = |mut i: usize| {
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        i
    };
    let start = skip_ws(at);
    let mut end = start;
    while end < b.len() && is_ident_byte(b[end]) {
        end += 1;
    }
    if end == start {
        return None;
    }
    let open = skip_ws(end);
    if b.get(open) != Some(&b'(') {
        return None;
    }
    let mut nesting = 0i32;
    let close = (open..b.len()).find(|&i| {
        match b[i] {
            b'(' => nesting += 1,
            b')' => nesting -= 1,
            _ => {}
        }
        nesting == 0
    })?;
    let params = split_params(&String::from_utf8_lossy(&b[open + 1..close]));
    let after = skip_ws(close + 1);
    let ret = if b[after..].starts_with(b"->") {
        let ty_start = skip_ws(after + 2);
        let body = (ty_start..b.len()).find(|&i| b[i] == b'{')?;
        let mut ty_end = body;
        while ty_end > ty_start && b[ty_end - 1].is_ascii_whitespace() {
            ty_end -= 1;
        }
        Some((squeeze(&src[ty_start..ty_end]), ty_start..ty_end))
    } else {
        None
    };
    Some(FnDecl {
        name: src[start..end].to_owned(),
        name_at: start..end,
        params_at: open..close + 1,
        params,
        ret,
    })
}

/// The types of a parameter list's parameters (`s: Surface, @location(0) k: f32`), spaces
/// removed.
fn split_params(list: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut nesting = 0i32;
    let mut current = String::new();
    for c in list.chars().chain(std::iter::once(',')) {
        match c {
            '(' | '<' => nesting += 1,
            ')' | '>' => nesting -= 1,
            _ => {}
        }
        if c == ',' && nesting == 0 {
            let p = squeeze(&current);
            if !p.is_empty() {
                out.push(p.split_once(':').map_or(p.clone(), |(_, t)| t.to_owned()));
            }
            current.clear();
        } else {
            current.push(c);
        }
    }
    out
}

#[cfg(test)]
#[path = "user_shader_tests.rs"]
mod tests;
