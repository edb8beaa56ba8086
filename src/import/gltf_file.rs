//! glTF 2.0 (.gltf, .glb) through the `gltf` crate's JSON model: the file is read with bounded
//! memory, split by [`super::glb`] when binary, parsed without the crate's importer, validated
//! (minus the checks where the crate is stricter than the specification), its buffers loaded by
//! [`super::buffers`], and its default scene built by [`super::gltf_nodes`].

use gltf::json::validation::{Error as Rule, Validate};

use super::{buffers, glb, gltf_nodes, ImportError, Imported, Reader};

/// At most this many validation problems are listed in one error.
const MAX_LISTED: usize = 8;

pub(super) fn load(reader: &mut Reader) -> Result<Imported, ImportError> {
    let path = reader.path.clone();
    let bytes = reader.read(&path, "the model file")?;
    if bytes.is_empty() {
        return Err(reader.parse_error("the file is empty (0 bytes)"));
    }
    let (json, blob) = if bytes.starts_with(b"glTF") {
        let glb = glb::split(&bytes)
            .map_err(|e| reader.parse_error(format!("not a valid GLB file: {e}")))?;
        (glb.json, glb.bin)
    } else {
        (&bytes[..], None)
    };
    let root = gltf::json::Root::from_slice(json)
        .map_err(|e| reader.parse_error(format!("not a valid glTF JSON document: {e}")))?;
    let document = gltf::Document::from_json_without_validation(root);
    check_version(reader, &document)?;
    check_position_references(reader, &document)?;
    validate(reader, &document)?;
    let buffers = buffers::load(reader, &document, blob)?;
    drop(bytes);
    gltf_nodes::build(reader, &document, &buffers)
}

/// `asset.version` must be 2.x, and `asset.minVersion` (if any) no newer than it.
fn check_version(reader: &Reader, doc: &gltf::Document) -> Result<(), ImportError> {
    let asset = &doc.as_json().asset;
    let Some(version) = parse_version(&asset.version) else {
        return Err(reader.invalid(format!(
            "asset.version {:?} is not of the form MAJOR.MINOR",
            asset.version
        )));
    };
    if version.0 != 2 {
        return Err(reader.invalid(format!(
            "asset.version {} is not glTF 2 (only glTF 2.x is read)",
            asset.version
        )));
    }
    if let Some(min) = &asset.min_version {
        match parse_version(min) {
            Some(m) if m <= version => {}
            _ => {
                return Err(reader.invalid(format!(
                    "asset.minVersion {min:?} is not a version at most asset.version {}",
                    asset.version
                )))
            }
        }
    }
    Ok(())
}

/// `MAJOR.MINOR` as numbers.
fn parse_version(v: &str) -> Option<(u32, u32)> {
    let (major, minor) = v.split_once('.')?;
    let number = |s: &str| {
        if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        s.parse().ok()
    };
    Some((number(major)?, number(minor)?))
}

/// The crate's validation indexes `accessors` with each primitive's POSITION without a bounds
/// check; refuse a dangling one here, with a clear message, before it runs.
fn check_position_references(reader: &Reader, doc: &gltf::Document) -> Result<(), ImportError> {
    let root = doc.as_json();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= root.accessors.len() {
                    return Err(reader.invalid(format!(
                        "meshes[{m}].primitives[{p}].attributes.{}: accessor {} does not exist \
                         (the file has {})",
                        semantic_name(semantic),
                        index.value(),
                        root.accessors.len()
                    )));
                }
            }
        }
    }
    Ok(())
}

fn semantic_name(s: &gltf::json::validation::Checked<gltf::json::mesh::Semantic>) -> String {
    match s {
        gltf::json::validation::Checked::Valid(s) => s.to_string(),
        gltf::json::validation::Checked::Invalid => "<invalid>".into(),
    }
}

/// Whether the crate reports `rule` at `path` although the specification allows it, and shade
/// does not need what is missing: an accessor without a buffer view (its data is zeros, or sparse
/// values over zeros) and a primitive without POSITION (skipped, as glTF 2.0.1 says). The crate's
/// own features cover the rest: `extras` reads application attributes named with a leading `_`,
/// `allow_empty_texture` a texture without a source.
fn allowed(path: &str, rule: &Rule) -> bool {
    if !matches!(rule, Rule::Missing) {
        return false;
    }
    if path.ends_with(".attributes[\"POSITION\"]") {
        return true;
    }
    let tail = |prefix: &str, field: &str| {
        path.strip_prefix(prefix)
            .and_then(|rest| rest.strip_suffix(field))
            .is_some_and(|index| {
                index.starts_with('[')
                    && index.ends_with(']')
                    && index[1..index.len() - 1]
                        .bytes()
                        .all(|b| b.is_ascii_digit())
            })
    };
    tail("accessors", ".bufferView")
}

fn validate(reader: &Reader, doc: &gltf::Document) -> Result<(), ImportError> {
    let root = doc.as_json();
    let mut problems: Vec<String> = Vec::new();
    let mut count = 0usize;
    root.validate(root, gltf::json::Path::new, &mut |path, rule| {
        let path = path();
        if allowed(path.as_str(), &rule) {
            return;
        }
        count += 1;
        if problems.len() < MAX_LISTED {
            problems.push(format!("{path}: {}", describe(&rule)));
        }
    });
    if problems.is_empty() {
        return Ok(());
    }
    let more = if count > problems.len() {
        format!(" (and {} more)", count - problems.len())
    } else {
        String::new()
    };
    Err(reader.invalid(format!("invalid glTF: {}{more}", problems.join("; "))))
}

fn describe(rule: &Rule) -> &'static str {
    match rule {
        Rule::IndexOutOfBounds => "refers to an object that does not exist",
        Rule::Invalid => "invalid value",
        Rule::Missing => "required but missing",
        Rule::Oversize => "size or offset too large",
        Rule::Unsupported => "extension required by the file but not supported by shade",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_spec_allowed_omissions_are_forgiven() {
        let ok = |p: &str, r: Rule| allowed(p, &r);
        assert!(ok("accessors[3].bufferView", Rule::Missing));
        assert!(ok(
            "meshes[0].primitives[0].attributes[\"POSITION\"]",
            Rule::Missing
        ));
        assert!(!ok("accessors[3].bufferView", Rule::IndexOutOfBounds));
        assert!(!ok("accessors[x].bufferView", Rule::Missing));
        assert!(!ok("accessors[3].count", Rule::Missing));
        assert!(!ok("accessors.bufferView", Rule::Missing));
        let custom = "meshes[0].primitives[0].attributes[\"<invalid semantic name>\"]";
        assert!(!ok(custom, Rule::Invalid));
    }

    /// The crate's `extras` and `allow_empty_texture` features forgive what the specification
    /// allows: application attributes named with a leading `_`, and a texture without a source;
    /// an unknown attribute without the underscore is still invalid.
    #[test]
    fn underscore_attributes_and_sourceless_textures_validate() {
        let problems = |json: &str| {
            let root = gltf::json::Root::from_slice(json.as_bytes()).unwrap();
            let mut found = Vec::new();
            root.validate(&root, gltf::json::Path::new, &mut |path, rule| {
                found.push(format!("{}: {rule:?}", path()));
            });
            found
        };
        let base = r#""asset":{"version":"2.0"},"accessors":[{"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,1]},{"componentType":5126,"count":3,"type":"SCALAR"}]"#;
        let with = |attrs: &str| {
            format!(r#"{{{base},"meshes":[{{"primitives":[{{"attributes":{{{attrs}}}}}]}}]}}"#)
        };
        let fine = |p: &Vec<String>| p.iter().all(|s| s.contains("bufferView"));
        let p = problems(&with(r#""POSITION":0,"_BARY":1"#));
        assert!(fine(&p), "{p:?}");
        assert!(!fine(&problems(&with(r#""POSITION":0,"UNKNOWN":1"#))));
        assert!(problems(&format!(r#"{{{base},"textures":[{{}}]}}"#))
            .iter()
            .all(|s| s.contains("bufferView")));
    }
}
