//! Hostile and broken files: truncated, corrupted, cyclic, overflowing, enormous, deeply nested.
//! Each fails with an error naming the file and the problem, quickly and without a panic.

use super::*;

#[test]
fn the_hostile_test_document_is_valid_to_begin_with() {
    let dir = temp_dir("valid");
    let path = write(&dir, "tri.gltf", serde_json::to_vec(&triangle()).unwrap());
    let scene = load_scene(&path).unwrap();
    assert_eq!(scene.objects.len(), 1);
    let mesh = load_file(&path).unwrap();
    assert_eq!(mesh.polygon_count(), 1);
}

#[test]
fn indices_out_of_range_and_restart_values_are_refused() {
    let dir = temp_dir("indices");
    let mut doc = triangle();
    let mut bytes: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bytes.extend([0u16, 1, 7, 0].iter().flat_map(|i| i.to_le_bytes()));
    doc["buffers"][0]["uri"] =
        format!("data:application/octet-stream;base64,{}", base64(&bytes)).into();
    refused(
        &dir,
        "oob.gltf",
        &doc,
        "entry 2 is vertex 7, but the primitive has 3 vertices",
    );
    let mut bytes = bytes.clone();
    bytes[40..42].copy_from_slice(&u16::MAX.to_le_bytes());
    doc["buffers"][0]["uri"] =
        format!("data:application/octet-stream;base64,{}", base64(&bytes)).into();
    refused(&dir, "restart.gltf", &doc, "primitive restart value 65535");
}

#[test]
fn cyclic_and_shared_nodes_are_refused_and_deep_trees_load() {
    let dir = temp_dir("nodes");
    let mut doc = triangle();
    doc["nodes"] = serde_json::json!([{"mesh": 0, "children": [1]}, {"children": [0]}]);
    refused(&dir, "cycle.gltf", &doc, "cycle");
    doc["nodes"] = serde_json::json!([{"mesh": 0, "children": [2]}, {"children": [2]}, {}]);
    refused(&dir, "two-parents.gltf", &doc, "nodes[2] has two parents");
    doc["scenes"] = serde_json::json!([{"nodes": [0, 0]}]);
    doc["nodes"] = serde_json::json!([{"mesh": 0}]);
    refused(&dir, "root-twice.gltf", &doc, "nodes[0] is reached twice");
    // A cycle no scene reaches is still a broken file.
    doc["scenes"] = serde_json::json!([{"nodes": [0]}]);
    doc["nodes"] = serde_json::json!([{"mesh": 0}, {"children": [2]}, {"children": [1]}]);
    refused(&dir, "unreached-cycle.gltf", &doc, "cycle through nodes[");
    // A chain 100 000 nodes deep (no recursion, so no stack overflow), each moving by +1e-5 x.
    let n = 100_000;
    let nodes: Vec<serde_json::Value> = (0..n)
        .map(|i| {
            if i + 1 < n {
                serde_json::json!({"children": [i + 1], "translation": [1e-5, 0, 0]})
            } else {
                serde_json::json!({"mesh": 0})
            }
        })
        .collect();
    doc["nodes"] = nodes.into();
    let path = write(&dir, "deep.gltf", serde_json::to_vec(&doc).unwrap());
    let t = Instant::now();
    let scene = load_scene(&path).unwrap();
    assert!(t.elapsed() < Duration::from_secs(10), "{:?}", t.elapsed());
    let x = scene.objects[0].transform.translate.x;
    assert!((x - 0.99999).abs() < 1e-6, "{x}");
}

#[test]
fn overflowing_accessors_and_views_are_refused() {
    let dir = temp_dir("accessors");
    let mut doc = triangle();
    doc["accessors"][0]["count"] = 1_000_000.into();
    refused(&dir, "count.gltf", &doc, "do not fit in bufferViews[0]");
    doc["accessors"][0]["count"] = (1u64 << 62).into();
    let err = refused(&dir, "count-huge.gltf", &doc, "(Limits::max_vertices)");
    assert!(matches!(err, ImportError::TooLarge { .. }), "{err}");
    let mut doc = triangle();
    doc["accessors"][0]["byteOffset"] = u64::MAX.into();
    refused(&dir, "offset.gltf", &doc, "do not fit");
    let mut doc = triangle();
    doc["bufferViews"][0]["byteOffset"] = (u64::MAX - 8).into();
    refused(
        &dir,
        "view-offset.gltf",
        &doc,
        "runs past the end of buffers[0]",
    );
    let mut doc = triangle();
    doc["bufferViews"][0]["byteStride"] = 252.into();
    refused(&dir, "stride.gltf", &doc, "do not fit");
    let mut doc = triangle();
    doc["bufferViews"][0]["byteStride"] = 4.into();
    refused(&dir, "small-stride.gltf", &doc, "smaller than an element");
    let mut doc = triangle();
    doc["accessors"][0]["byteOffset"] = 2.into();
    doc["bufferViews"][0]["byteLength"] = 40.into();
    refused(&dir, "unaligned.gltf", &doc, "not aligned");
    // No buffer view: zeros, as many as asked for, up to the vertex limit.
    let mut doc = triangle();
    doc["accessors"][0]
        .as_object_mut()
        .unwrap()
        .remove("bufferView");
    doc["accessors"][0]["count"] = 4_000_000_000u64.into();
    let err = refused(&dir, "zeros.gltf", &doc, "(Limits::max_vertices)");
    assert!(matches!(err, ImportError::TooLarge { .. }), "{err}");
    let mut doc = triangle();
    doc["accessors"][0]["sparse"] = serde_json::json!({"count": 1,
        "indices": {"bufferView": 1, "componentType": 5123},
        "values": {"bufferView": 0, "byteOffset": 1000}});
    refused(&dir, "sparse.gltf", &doc, "sparse.values run past the end");
}

#[test]
fn empty_truncated_and_enormous_declared_files_fail_quickly() {
    let dir = temp_dir("sizes");
    for name in ["empty.glb", "empty.gltf", "empty.obj"] {
        let path = write(&dir, name, b"");
        let err = load_scene(&path).unwrap_err();
        assert!(err.to_string().contains("empty (0 bytes)"), "{err}");
    }
    // A buffer declaring 5 GB with 44 bytes of data.
    let mut doc = triangle();
    doc["buffers"][0]["byteLength"] = 5_000_000_000u64.into();
    let path = write(&dir, "big-buffer.gltf", serde_json::to_vec(&doc).unwrap());
    let err = load_scene(&path).unwrap_err().to_string();
    assert!(
        err.contains("declares byteLength 5000000000 but its data has 44 bytes"),
        "{err}"
    );
    // An external buffer of 3 GiB (a sparse file: nothing is written) is over the byte limit and
    // refused before it is read.
    let big = std::fs::File::create(dir.join("huge.bin")).unwrap();
    big.set_len(3 << 30).unwrap();
    let mut doc = triangle();
    doc["buffers"][0]["uri"] = "huge.bin".into();
    let path = write(&dir, "huge.gltf", serde_json::to_vec(&doc).unwrap());
    let t = Instant::now();
    let err = load_scene(&path).unwrap_err();
    assert!(t.elapsed() < Duration::from_secs(2), "{:?}", t.elapsed());
    assert!(matches!(err, ImportError::TooLarge { .. }), "{err}");
    assert!(err.to_string().contains("3221225472 bytes"), "{err}");
    let _ = std::fs::remove_file(dir.join("huge.bin"));
    // A GLB whose header declares 4 GiB, and Box.glb cut at every length.
    let glb = std::fs::read(asset("khronos-sample-assets/Box/glTF-Binary/Box.glb")).unwrap();
    let mut lying = glb.clone();
    lying[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    let err = load_scene(&write(&dir, "lying.glb", &lying))
        .unwrap_err()
        .to_string();
    assert!(err.contains("declares 4294967295 bytes"), "{err}");
    let path = dir.join("cut.glb");
    let t = Instant::now();
    for len in 0..glb.len() {
        std::fs::write(&path, &glb[..len]).unwrap();
        let err = load_scene(&path).expect_err("a truncated GLB must not load");
        assert!(!matches!(err, ImportError::Panicked { .. }), "{len}: {err}");
    }
    std::fs::write(&path, &glb).unwrap();
    load_scene(&path).unwrap();
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
}

#[test]
fn corrupted_bytes_never_panic() {
    let dir = temp_dir("corrupt");
    let glb = std::fs::read(asset("khronos-sample-assets/Box/glTF-Binary/Box.glb")).unwrap();
    let gltf = serde_json::to_vec(&triangle()).unwrap();
    let obj = std::fs::read(asset("tinyobjloader/models/cube.obj")).unwrap();
    let t = Instant::now();
    let (mut ok, mut err) = (0, 0);
    for (name, original) in [("c.glb", &glb), ("c.gltf", &gltf), ("c.obj", &obj)] {
        let path = dir.join(name);
        for at in 0..original.len() {
            for value in [0x00, 0xff, b'9', b'"'] {
                let mut bytes = original.clone();
                bytes[at] = value;
                std::fs::write(&path, &bytes).unwrap();
                match load_scene(&path) {
                    Ok(_) => ok += 1,
                    Err(ImportError::Panicked { message, .. }) => {
                        panic!("{name} with byte {at} = {value}: panicked: {message}")
                    }
                    Err(e) => {
                        assert!(e.to_string().contains(name), "{e}");
                        err += 1;
                    }
                }
            }
        }
    }
    eprintln!(
        "corrupted files: {ok} loaded, {err} refused, in {:?}",
        t.elapsed()
    );
    assert!(ok > 0 && err > 0);
}

#[test]
fn deep_json_nesting_and_bad_uris_are_clean_errors() {
    let dir = temp_dir("json");
    // 100 000 levels of arrays, in an unknown key (skipped without recursion) and in a known
    // one (the JSON parser's depth limit refuses them): neither overflows the stack.
    for (key, fragment) in [
        ("unknown", "nothing to draw"),
        ("nodes", "not a valid glTF JSON document"),
    ] {
        let deep = format!(
            "{{\"asset\":{{\"version\":\"2.0\"}},\"{key}\":{}0{}}}",
            "[".repeat(100_000),
            "]".repeat(100_000)
        );
        let err = load_scene(&write(&dir, "deep.gltf", deep)).unwrap_err();
        assert!(err.to_string().contains(fragment), "{key}: {err}");
    }
    let mut doc = triangle();
    doc["buffers"][0]["uri"] = "http://example.com/a.bin".into();
    refused(
        &dir,
        "remote.gltf",
        &doc,
        "URI scheme \"http:\" is not supported",
    );
    doc["buffers"][0]["uri"] = "/etc/passwd".into();
    refused(&dir, "absolute.gltf", &doc, "absolute path");
    doc["buffers"][0]["uri"] = "missing.bin".into();
    refused(&dir, "missing.gltf", &doc, "file \"missing.bin\" not found");
    let mut doc = triangle();
    doc["asset"]["version"] = "1.0".into();
    refused(&dir, "v1.gltf", &doc, "asset.version 1.0 is not glTF 2");
    let mut doc = triangle();
    doc["extensionsRequired"] = serde_json::json!(["EXT_unknown"]);
    doc["extensionsUsed"] = serde_json::json!(["EXT_unknown"]);
    refused(&dir, "ext.gltf", &doc, "not supported by shade");
}

#[test]
fn broken_obj_files_are_clean_errors() {
    let dir = temp_dir("obj");
    let cases = [
        (
            "oob.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\n",
            "not a valid OBJ file",
        ),
        (
            "nan.obj",
            "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
            "non-finite position",
        ),
        (
            "lines.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nl 1 2 3 4\n",
            "nothing to draw",
        ),
        ("garbage.obj", "\u{0}\u{1}\u{2}", "nothing to draw"),
    ];
    for (name, text, fragment) in cases {
        let err = load_scene(&write(&dir, name, text))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(name) && err.contains(fragment),
            "{name}: {err}"
        );
    }
    // An OBJ over the byte limit is refused before parsing.
    let path = write(&dir, "big.obj", "v 0 0 0\n".repeat(1000));
    let options = ImportOptions::default().limits(Limits::default().max_bytes(100));
    let err = load_scene_with(&path, &options).unwrap_err();
    assert!(matches!(err, ImportError::TooLarge { .. }), "{err}");
}

#[test]
fn limits_bound_vertices_triangles_and_objects() {
    let path = asset("khronos-sample-assets/MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb");
    let with = |limits: Limits| load_scene_with(&path, &ImportOptions::default().limits(limits));
    let scene = with(Limits::default()).unwrap();
    let drawn: usize = scene
        .objects
        .iter()
        .map(|o| match &o.mesh {
            MeshSource::Shared(m) => m.0.triangle_count(),
            _ => 0,
        })
        .sum();
    assert!(drawn > 1_000_000, "{drawn}");
    for (limits, what) in [
        (Limits::default().max_triangles(100_000), "max_triangles"),
        (Limits::default().max_objects(10), "max_objects"),
        (Limits::default().max_vertices(1000), "max_vertices"),
    ] {
        let err = with(limits).unwrap_err();
        assert!(
            matches!(err, ImportError::TooLarge { .. }) && err.to_string().contains(what),
            "{err}"
        );
    }
}
