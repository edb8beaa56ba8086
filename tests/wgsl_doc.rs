//! `docs/wgsl.md` is the reference user shaders are written against: every struct table in it
//! must match the composed module a user's function is compiled in (names, types, offsets, in
//! order), and every function and constant it names must exist there.

use shade::gpu::low_level::custom_shader_source;

const DOC: &str = include_str!("../docs/wgsl.md");

/// The WGSL spelling of a naga type.
fn wgsl_type(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    use naga::TypeInner as T;
    let scalar = |s: naga::Scalar| match (s.kind, s.width) {
        (naga::ScalarKind::Float, 4) => "f32",
        (naga::ScalarKind::Uint, 4) => "u32",
        (naga::ScalarKind::Sint, 4) => "i32",
        (naga::ScalarKind::Bool, _) => "bool",
        _ => "?",
    };
    let n = |s: naga::VectorSize| s as u8;
    match &module.types[ty].inner {
        T::Scalar(s) => scalar(*s).to_owned(),
        T::Vector { size, scalar: s } => format!("vec{}<{}>", n(*size), scalar(*s)),
        T::Matrix {
            columns,
            rows,
            scalar: s,
        } => format!("mat{}x{}<{}>", n(*columns), n(*rows), scalar(*s)),
        T::Array { base, size, .. } => match size {
            naga::ArraySize::Constant(n) => format!("array<{}, {n}>", wgsl_type(module, *base)),
            _ => format!("array<{}>", wgsl_type(module, *base)),
        },
        T::Struct { .. } => module.types[ty].name.clone().unwrap_or_default(),
        other => format!("{other:?}"),
    }
}

/// The rows `(field, type, offset)` of the table that follows `heading` in the doc.
fn table_after(heading: &str) -> Vec<(String, String, u32)> {
    let start = DOC
        .find(heading)
        .unwrap_or_else(|| panic!("docs/wgsl.md has no section {heading:?}"));
    DOC[start..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let unquote = |s: &str| s.trim_matches('`').to_owned();
            (
                unquote(cells[1]),
                unquote(cells[2]),
                cells[3].parse().unwrap_or_else(|_| panic!("offset in {l}")),
            )
        })
        .collect()
}

fn module() -> naga::Module {
    let user = "fn user_shade(s: Surface) -> vec3<f32> { return s.normal; }";
    naga::front::wgsl::parse_str(&custom_shader_source(user)).unwrap()
}

fn struct_rows(module: &naga::Module, name: &str) -> Vec<(String, String, u32)> {
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("struct {name} not in the module"));
    let _ = handle;
    let naga::TypeInner::Struct { members, .. } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    members
        .iter()
        .map(|m| {
            (
                m.name.clone().unwrap_or_default(),
                wgsl_type(module, m.ty),
                m.offset,
            )
        })
        .collect()
}

#[test]
fn every_struct_table_matches_the_shader_layout() {
    let module = module();
    for (heading, name) in [
        ("## `Surface`", "Surface"),
        ("## `frame`", "Frame"),
        ("| field of `Light`", "Light"),
        ("## `object`", "Object"),
    ] {
        assert_eq!(
            table_after(heading),
            struct_rows(&module, name),
            "docs/wgsl.md's table of {name} differs from the shader"
        );
    }
}

#[test]
fn every_function_and_constant_it_names_exists() {
    let module = module();
    let functions: Vec<&str> = module
        .functions
        .iter()
        .filter_map(|(_, f)| f.name.as_deref())
        .collect();
    let section = &DOC[DOC.find("## Functions you may call").unwrap()..];
    let section = &section[..section.find("\n## ").unwrap_or(section.len())];
    let mut named = 0;
    for line in section.lines().filter(|l| l.starts_with("| `")) {
        let call = line.split('`').nth(1).unwrap();
        let name = call.split('(').next().unwrap();
        assert!(
            functions.contains(&name),
            "docs/wgsl.md names {name}, not in the shader"
        );
        named += 1;
    }
    assert!(named >= 8, "the function table was not read ({named} rows)");
    for f in ["light_counts", "light_at", "user_shade"] {
        assert!(functions.contains(&f), "{f}");
    }
    let constants: Vec<&str> = module
        .constants
        .iter()
        .filter_map(|(_, c)| c.name.as_deref())
        .collect();
    let list = &section[section.find("Constants:").unwrap()..];
    for c in list.split('`').skip(1).step_by(2) {
        assert!(
            constants.contains(&c),
            "docs/wgsl.md names constant {c}, not in the shader"
        );
    }
}

#[test]
fn the_check_catches_a_wrong_row() {
    // The comparison can fail: a doc row with another offset is not the shader's.
    let module = module();
    let mut rows = table_after("## `frame`");
    rows[2].2 += 4;
    assert_ne!(rows, struct_rows(&module, "Frame"));
}
