//! Unit tests of `user_shader.rs`: the lexical scan, and errors told in the user's terms.

use super::*;

fn check(user: &str) -> Result<(), String> {
    check_user_wgsl(&WgslFiles::default(), "user shader", user)
}

#[test]
fn a_good_function_passes_with_comments_aliases_and_spelling_of_its_own() {
    for user in [
        "fn user_shade(s: Surface) -> vec3<f32> { return s.normal; }",
        "/* fn toon(s: Surface) /* nested */ */\n// fn user_shade() {}\nfn user_shade(\n    s : Surface,\n) -> vec3f {\n    return s.normal;\n}\n",
        "alias Rgb = vec3<f32>;\nfn user_shade(s: Surface) -> Rgb { return s.normal; }\n",
    ] {
        check(user).unwrap_or_else(|e| panic!("{user}\n{e}"));
    }
}

#[test]
fn the_scan_finds_module_scope_functions_only() {
    let d = scan("fn a(x: f32, y: array<f32, 2>) -> f32 { let f = 1.0; return x; }\n// fn b() {}\nfn c() {}\nalias T = f32;");
    let names: Vec<&str> = d.functions.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["a", "c"]);
    assert_eq!(d.functions[0].params, ["f32", "array<f32,2>"]);
    assert_eq!(d.functions[0].ret.as_ref().unwrap().0, "f32");
    assert!(d.functions[1].ret.is_none());
    assert_eq!(d.aliases, ["T"]);
}

#[test]
fn an_error_caused_in_the_wrapper_shows_no_wrapper_line() {
    // `illuminate` takes three arguments: naga's error lies in the user's call.
    let user = "fn user_shade(s: Surface) -> vec3<f32> {\n    return illuminate(s.position, s.normal);\n}\n";
    let err = check(user).unwrap_err();
    assert!(
        err.contains("error: function `user_shade` is invalid"),
        "{err}"
    );
    assert!(err.contains("the call to `illuminate` is invalid"), "{err}");
    assert!(err.contains("user shader:2:12"), "{err}");
    assert_eq!(
        wgsl_types("[1] (of type Vector { size: Tri, scalar: Scalar { kind: Float, width: 4 } }) and Scalar(Scalar { kind: Uint, width: 4 })"),
        "[1] (of type vec3<f32>) and u32"
    );
    for line in err.lines() {
        let n: String = line
            .trim_start()
            .chars()
            .take_while(char::is_ascii_digit)
            .collect();
        assert!(n.parse::<usize>().map_or(true, |n| n <= 3), "{err}");
    }
}

#[test]
fn a_file_path_names_the_errors() {
    let err = check_user_wgsl(
        &WgslFiles::default(),
        "toon.wgsl",
        "fn toon(s: Surface) -> vec3<f32> { return s.normal; }",
    )
    .unwrap_err();
    assert!(err.contains("toon.wgsl defines no `user_shade`"), "{err}");
    assert!(err.contains("toon.wgsl:1:4"), "{err}");
}
