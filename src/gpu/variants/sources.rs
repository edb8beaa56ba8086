//! WGSL sources and their composition. `lighting.wgsl` holds the equation (no bindings);
//! `shadow_maps.wgsl` the shadow maps' bindings and reading (all in the `shadows` feature);
//! `mesh.wgsl` holds the other bindings and the entry points of the three shading modes, and
//! `maps.wgsl` the texture maps, emission and alpha they call; they are composed in that order; `custom.wgsl` or `floor.wgsl` may follow. A user's function goes first, so
//! that naga's errors in it name the user's own lines. All are embedded at build time, so the
//! binary needs no files at run time.

use super::key::{FeatureKey, PipelineKind};

/// `shaders/lighting.wgsl`.
pub const LIGHTING_WGSL: &str = include_str!("../../../shaders/lighting.wgsl");
/// `shaders/mesh.wgsl`.
pub const MESH_WGSL: &str = include_str!("../../../shaders/mesh.wgsl");
/// `shaders/maps.wgsl`.
pub const MAPS_WGSL: &str = include_str!("../../../shaders/maps.wgsl");

/// `shaders/custom.wgsl`.
pub const CUSTOM_WGSL: &str = include_str!("../../../shaders/custom.wgsl");

/// `shaders/floor.wgsl`.
pub const FLOOR_WGSL: &str = include_str!("../../../shaders/floor.wgsl");

/// `shaders/shadow_maps.wgsl`.
pub const SHADOW_MAPS_WGSL: &str = include_str!("../../../shaders/shadow_maps.wgsl");
/// `shaders/shadow.wgsl`.
pub const SHADOW_WGSL: &str = include_str!("../../../shaders/shadow.wgsl");
/// `interpolation = "screen"`: the vertex outputs' conversions (composed after mesh.wgsl).
pub const SCREEN_SPACE_WGSL: &str = include_str!("../../../shaders/screen_space.wgsl");

/// Every WGSL file of the crate, by name, for validation tests and `shade shader`.
pub const WGSL_FILES: [(&str, &str); 8] = [
    ("lighting.wgsl", LIGHTING_WGSL),
    ("shadow_maps.wgsl", SHADOW_MAPS_WGSL),
    ("mesh.wgsl", MESH_WGSL),
    ("maps.wgsl", MAPS_WGSL),
    ("screen_space.wgsl", SCREEN_SPACE_WGSL),
    ("custom.wgsl", CUSTOM_WGSL),
    ("floor.wgsl", FLOOR_WGSL),
    ("shadow.wgsl", SHADOW_WGSL),
];

/// The texts of shade's WGSL files that shaders are composed from: the built-in ones
/// ([`WgslFiles::default`]), or with some replaced ([`WgslFiles::replace`]) — how the WGSL
/// mutation test (`tests/mutations.rs`) swaps in mutated shaders without a rebuild, through
/// [`renderer_with_wgsl`](crate::gpu::low_level::renderer_with_wgsl). A value, not process state: a
/// renderer holds the files it was made with.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct WgslFiles {
    /// Replacement texts, by file name (each one of [`WGSL_FILES`]).
    replaced: Vec<(&'static str, String)>,
}

impl WgslFiles {
    /// These files with the text of `name` (one of [`WGSL_FILES`]) replaced by `text`.
    ///
    /// # Errors
    /// The unknown name, with the known ones, if `name` is not one of [`WGSL_FILES`].
    pub fn replace(mut self, name: &str, text: String) -> Result<Self, String> {
        let Some(name) = WGSL_FILES.iter().map(|(n, _)| *n).find(|n| *n == name) else {
            let known: Vec<&str> = WGSL_FILES.iter().map(|(n, _)| *n).collect();
            return Err(format!(
                "{name} is not a WGSL file of shade (known: {})",
                known.join(", ")
            ));
        };
        self.replaced.retain(|(n, _)| *n != name);
        self.replaced.push((name, text));
        Ok(self)
    }

    /// The text of the WGSL file `name` in this set.
    fn file<'a>(&'a self, name: &str, built_in: &'static str) -> &'a str {
        self.replaced
            .iter()
            .find(|(n, _)| *n == name)
            .map_or(built_in, |(_, text)| text.as_str())
    }

    /// The source of the shader variant for `key`: the composed files with the blocks of the
    /// features the key lacks removed.
    ///
    /// # Panics
    /// If a shader file has a malformed directive (a unit test checks the built-in ones have
    /// none).
    #[must_use]
    pub fn variant_source(&self, key: &FeatureKey) -> String {
        let mut source = self.mesh_shader_source();
        if matches!(key.kind, PipelineKind::Custom | PipelineKind::Fullscreen) {
            source.push('\n');
            source.push_str(self.file("custom.wgsl", CUSTOM_WGSL));
        }
        if let PipelineKind::Floor { .. } = key.kind {
            source.push('\n');
            source.push_str(self.file("floor.wgsl", FLOOR_WGSL));
        }
        let mut source = super::preprocess::specialise(&source, &key.features())
            .expect("the shader directives are well formed (checked by a test)");
        if key.shadows {
            // The PCF kernel: a constant, so the tap loops have fixed bounds.
            let reach = (key.shadow_kernel.saturating_sub(1) / 2).to_string();
            source = source.replace(
                "const SHADOW_REACH: i32 = 1;",
                &format!("const SHADOW_REACH: i32 = {reach};"),
            );
        }
        source
    }

    /// The source of the shadow pass's module: lighting.wgsl (its structs) and shadow.wgsl.
    ///
    /// # Panics
    /// As [`WgslFiles::variant_source`].
    #[must_use]
    pub fn shadow_pass_source(&self) -> String {
        let lighting = super::preprocess::specialise(
            self.file("lighting.wgsl", LIGHTING_WGSL),
            &std::collections::BTreeSet::new(),
        )
        .expect("the shader directives are well formed (checked by a test)");
        format!("{lighting}\n{}", self.file("shadow.wgsl", SHADOW_WGSL))
    }

    /// The complete source of the mesh shader module, every feature included (the general
    /// shader; directives are comments).
    #[must_use]
    pub fn mesh_shader_source(&self) -> String {
        let files = [
            self.file("lighting.wgsl", LIGHTING_WGSL),
            self.file("shadow_maps.wgsl", SHADOW_MAPS_WGSL),
            self.file("mesh.wgsl", MESH_WGSL),
            self.file("maps.wgsl", MAPS_WGSL),
            self.file("screen_space.wgsl", SCREEN_SPACE_WGSL),
        ];
        files.join("\n")
    }

    /// The source of the module of `key` running the user's WGSL (which defines `user_shade`)
    /// over shade's meshes and lights: the user's code first (WGSL declarations may be used
    /// before they appear, and so its lines keep their numbers in naga's errors), then the
    /// specialised variant. The renderer compiles exactly this, and validates it first.
    #[must_use]
    pub fn user_variant_source(&self, key: &FeatureKey, user_wgsl: &str) -> String {
        let mut s = String::with_capacity(user_wgsl.len() + 40_000);
        s.push_str(user_wgsl);
        if !user_wgsl.ends_with('\n') {
            s.push('\n');
        }
        s.push_str("// ---- shade: lighting.wgsl, shadow_maps.wgsl, mesh.wgsl, screen_space.wgsl, custom.wgsl ----\n");
        s.push_str(&self.variant_source(key));
        s
    }
}

/// The source of the shader variant for `key` from the built-in files:
/// [`WgslFiles::variant_source`].
#[must_use]
pub fn variant_source(key: &FeatureKey) -> String {
    WgslFiles::default().variant_source(key)
}

/// The built-in source of the mesh shader module, every feature included:
/// [`WgslFiles::mesh_shader_source`].
#[must_use]
pub fn mesh_shader_source() -> String {
    WgslFiles::default().mesh_shader_source()
}

/// The built-in source of `key` running the user's WGSL: [`WgslFiles::user_variant_source`].
#[must_use]
pub fn user_variant_source(key: &FeatureKey, user_wgsl: &str) -> String {
    WgslFiles::default().user_variant_source(key, user_wgsl)
}

/// [`user_variant_source`] for a mesh without vertex colours: what a user's function is checked
/// against.
#[must_use]
pub fn custom_shader_source(user_wgsl: &str) -> String {
    user_variant_source(&FeatureKey::general(PipelineKind::Custom), user_wgsl)
}

/// Parses and validates WGSL with naga, returning the module and its layout information.
///
/// # Errors
/// The parse or validation error, rendered with the source location.
pub fn validate_wgsl(
    name: &str,
    source: &str,
) -> Result<(naga::Module, naga::valid::ModuleInfo), String> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| e.emit_to_string_with_path(source, name))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string_with_path(source, name))?;
    Ok((module, info))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaced_files_are_a_value_each_renderer_holds() {
        let key = FeatureKey::floor();
        let built_in = WgslFiles::default();
        assert_eq!(built_in.variant_source(&key), variant_source(&key));
        let marked = format!("{FLOOR_WGSL}\n// planted\n");
        let replaced = built_in.clone().replace("floor.wgsl", marked).unwrap();
        assert!(replaced.variant_source(&key).contains("// planted"));
        // The built-in set is untouched: nothing process-wide changed.
        assert!(!WgslFiles::default()
            .variant_source(&key)
            .contains("// planted"));
        let err = built_in.replace("nope.wgsl", String::new()).unwrap_err();
        assert!(
            err.contains("nope.wgsl") && err.contains("mesh.wgsl"),
            "{err}"
        );
    }

    #[test]
    fn every_wgsl_file_parses_and_validates() {
        // lighting.wgsl stands alone; mesh.wgsl only after it.
        validate_wgsl("lighting.wgsl", LIGHTING_WGSL).unwrap_or_else(|e| panic!("{e}"));
        let (module, _) = validate_wgsl("lighting.wgsl + mesh.wgsl", &mesh_shader_source())
            .unwrap_or_else(|e| panic!("{e}"));
        let entries: Vec<&str> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        for want in [
            "vs_flat",
            "fs_flat",
            "vs_gouraud",
            "fs_gouraud",
            "vs_phong",
            "fs_phong",
        ] {
            assert!(
                entries.contains(&want),
                "missing entry point {want}: {entries:?}"
            );
        }
    }

    /// The floor variant: lighting, mesh and floor composed with no features; only the
    /// transforms and the frame and object bindings remain (no light binding).
    #[test]
    fn floor_wgsl_validates_without_lighting() {
        let source = variant_source(&FeatureKey::floor());
        let (module, _) = validate_wgsl("floor.wgsl", &source).unwrap_or_else(|e| panic!("{e}"));
        let entries: Vec<&str> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert_eq!(entries, ["vs_floor", "fs_floor"]);
        assert!(!source.contains("lights: array<Light"), "{source}");
    }

    #[test]
    fn shadow_wgsl_validates_after_lighting() {
        let (module, _) = validate_wgsl("shadow.wgsl", &WgslFiles::default().shadow_pass_source())
            .unwrap_or_else(|e| panic!("{e}"));
        let entries: Vec<&str> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert_eq!(entries, ["vs_shadow"]);
    }

    #[test]
    fn custom_wgsl_validates_with_a_user_function() {
        let user = "fn user_shade(s: Surface) -> vec3<f32> { return s.normal * 0.5 + 0.5; }";
        let (module, _) =
            validate_wgsl("custom", &custom_shader_source(user)).unwrap_or_else(|e| panic!("{e}"));
        assert!(module
            .entry_points
            .iter()
            .any(|e| e.name == "fs_fullscreen"));
        assert!(validate_wgsl("custom", &custom_shader_source("fn other() {}")).is_err());
    }

    #[test]
    fn an_error_in_a_users_shader_names_the_users_own_line() {
        let user = "// my toon shader\nfn user_shade(s: Surface) -> vec3<f32> {\n    return s.normal * 0.5 + 0.5;\n}\nfn broken() -> f32 {\n    return 1u;\n}\n";
        let err = validate_wgsl("user shader", &custom_shader_source(user)).unwrap_err();
        assert!(
            // naga 31 points at the offending expression (line 6, column 12).
            err.contains("user shader:6:12") && err.contains("6 │"),
            "{err}"
        );
    }

    #[test]
    fn every_directive_in_the_shaders_is_well_formed_and_every_feature_is_used() {
        use super::super::preprocess::{specialise, KNOWN_FEATURES};
        let all: std::collections::BTreeSet<&str> = KNOWN_FEATURES.iter().copied().collect();
        let mut used = std::collections::BTreeSet::new();
        for (name, src) in WGSL_FILES {
            specialise(src, &all).unwrap_or_else(|e| panic!("{name}: {e}"));
            for line in src.lines() {
                if let Some(c) = line.trim().strip_prefix("//#if ") {
                    for term in c.split("||") {
                        used.insert(term.trim().trim_start_matches('!').trim());
                    }
                }
            }
        }
        assert_eq!(
            used, all,
            "features declared but never tested, or the reverse"
        );
    }

    #[test]
    fn a_variant_keeps_the_line_numbers_of_the_files() {
        let general = variant_source(&FeatureKey::general(PipelineKind::Mode(
            crate::scene::ShadingMode::Phong,
        )));
        assert_eq!(
            general.lines().count(),
            mesh_shader_source().lines().count()
        );
    }

    #[test]
    fn every_wgsl_file_opens_with_a_symbol_table() {
        for (name, src) in WGSL_FILES {
            let head: String = src.lines().take(6).collect::<Vec<_>>().join("\n");
            assert!(
                head.starts_with(&format!("// {name}")),
                "{name} must open with its name"
            );
            assert!(
                src.contains("// Symbols"),
                "{name} needs a table of symbols"
            );
        }
    }

    #[test]
    fn validation_rejects_a_broken_shader() {
        assert!(validate_wgsl("bad.wgsl", "fn f() -> f32 { return 1u; }").is_err());
    }
}
