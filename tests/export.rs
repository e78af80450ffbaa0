//! `vkcrystal export`: every format read back by an independent reader, the mesh
//! watertight and 2-manifold, its volume converging with the detail, its silhouette the
//! render's (IoU at 512x512 for every preset), the glTF clean under the Khronos validator, and
//! bad input refused before any file is made.

use crate::common;

use common::vkcrystal;
use glam::Vec4Swizzles;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use vkcrystal::core::mesh::CrystalMesh;
use vkcrystal::host::headless::HeadlessOptions;
use vkcrystal::CrystalParams;

const PRESETS: [&str; 6] = ["seed", "amethyst", "emerald", "ice", "cells", "backlit"];

/// The smallest silhouette IoU allowed between the exported mesh and the render (measured
/// 0.992 to 0.996 at 512², docs/mesh-export.md).
const MIN_IOU: f64 = 0.98;

fn export(out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["export", "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let run = vkcrystal(&args);
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert!(run.status.success(), "{args:?}: {stderr}");
    assert!(stderr.contains("triangles"), "{stderr}");
    stderr
}

/// The number after `key` in the export's report line.
fn reported(stderr: &str, after: &str) -> f64 {
    let rest = &stderr[stderr
        .find(after)
        .unwrap_or_else(|| panic!("{after}: {stderr}"))..];
    let word = rest[after.len()..]
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
        .find(|w| !w.is_empty())
        .unwrap();
    word.parse().unwrap()
}

fn reported_before(stderr: &str, word: &str) -> f64 {
    let end = stderr.find(word).unwrap();
    let start = stderr[..end - 1].rfind(' ').unwrap() + 1;
    stderr[start..end - 1].parse().unwrap()
}

/// A triangle soup welded by exact position, checked closed and 2-manifold with consistent
/// winding; returns its volume.
fn welded_volume(triangles: &[[[f32; 3]; 3]]) -> f64 {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let mut points = Vec::new();
    let mut tris = Vec::new();
    for t in triangles {
        tris.push(t.map(|p| {
            let key = p.map(f32::to_bits);
            let next = ids.len() as u32;
            *ids.entry(key).or_insert_with(|| {
                points.push(p);
                next
            })
        }));
    }
    let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
    for (i, t) in tris.iter().enumerate() {
        assert!(
            t[0] != t[1] && t[1] != t[2] && t[0] != t[2],
            "triangle {i} is degenerate"
        );
        for k in 0..3 {
            assert!(
                edges.insert((t[k], t[(k + 1) % 3]), i).is_none(),
                "edge used twice the same way: not manifold"
            );
        }
    }
    for &(a, b) in edges.keys() {
        assert!(edges.contains_key(&(b, a)), "open edge ({a}, {b})");
    }
    tris.iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| glam::Vec3::from(points[i as usize]).as_dvec3());
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// Positions and indices of a GLB's first primitive, through the gltf crate's reader.
fn glb_mesh(path: &Path) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>) {
    let bytes = std::fs::read(path).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let blob = gltf.blob.as_deref().expect("a GLB carries its buffer");
    let prim = gltf.meshes().next().unwrap().primitives().next().unwrap();
    let read = |a: gltf::Accessor| -> &[u8] {
        let view = a.view().unwrap();
        let start = view.offset() + a.offset();
        &blob[start..start + view.length()]
    };
    let floats = |a: gltf::Accessor| -> Vec<[f32; 3]> {
        read(a)
            .chunks_exact(12)
            .map(bytemuck::pod_read_unaligned::<[f32; 3]>)
            .collect()
    };
    let positions = floats(prim.get(&gltf::Semantic::Positions).unwrap());
    let normals = floats(prim.get(&gltf::Semantic::Normals).unwrap());
    let indices = read(prim.indices().unwrap())
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    (positions, normals, indices)
}

fn soup(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[[f32; 3]; 3]> {
    indices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|k| positions[t[k] as usize]))
        .collect()
}

#[test]
fn every_format_reads_back_closed_with_the_reported_numbers() {
    let dir = common::scratch_dir("export", "formats");
    let mut volumes = Vec::new();
    for ext in ["glb", "obj", "stl", "ply"] {
        let out = dir.join(format!("c.{ext}"));
        let stderr = export(&out, &["--detail", "48", "--preset", "cells"]);
        let triangles = reported_before(&stderr, "triangles") as usize;
        let volume = reported(&stderr, "volume ");
        let soup = match ext {
            "glb" => {
                let (p, n, i) = glb_mesh(&out);
                assert_eq!(p.len(), n.len());
                assert!(n
                    .iter()
                    .all(|n| (glam::Vec3::from(*n).length() - 1.0).abs() < 1e-4));
                soup(&p, &i)
            }
            "obj" => {
                let (models, materials) =
                    tobj::load_obj(&out, &tobj::LoadOptions::default()).unwrap();
                let materials = materials.expect("the .mtl beside the .obj");
                assert_eq!(materials.len(), 1);
                assert!(materials[0].dissolve.unwrap() < 1.0, "cells is transparent");
                assert_eq!(models.len(), 1);
                let m = &models[0].mesh;
                let p: Vec<[f32; 3]> = m
                    .positions
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]])
                    .collect();
                assert_eq!(m.normal_indices.len(), m.indices.len());
                soup(&p, &m.indices)
            }
            "stl" => {
                let mut file = std::fs::File::open(&out).unwrap();
                let mesh = stl_io::read_stl(&mut file).unwrap();
                mesh.validate().unwrap();
                mesh.faces
                    .iter()
                    .map(|f| f.vertices.map(|v| mesh.vertices[v].0))
                    .collect()
            }
            "ply" => {
                let mut file = std::fs::File::open(&out).unwrap();
                let ply = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new()
                    .read_ply(&mut file)
                    .unwrap();
                use ply_rs_bw::ply::Property;
                let f = |e: &ply_rs_bw::ply::DefaultElement, k: &str| match e[k] {
                    Property::Float(v) => v,
                    ref other => panic!("{k}: {other:?}"),
                };
                let p: Vec<[f32; 3]> = ply.payload["vertex"]
                    .iter()
                    .map(|e| [f(e, "x"), f(e, "y"), f(e, "z")])
                    .collect();
                let i: Vec<u32> = ply.payload["face"]
                    .iter()
                    .flat_map(|e| match &e["vertex_indices"] {
                        Property::ListUInt(v) => v.clone(),
                        other => panic!("{other:?}"),
                    })
                    .collect();
                soup(&p, &i)
            }
            _ => unreachable!(),
        };
        assert_eq!(soup.len(), triangles, "{ext}");
        let v = welded_volume(&soup);
        assert!(
            (v - volume).abs() < 1e-4 * volume,
            "{ext}: {v} against {volume}"
        );
        volumes.push(v);
        // Written atomically: nothing but the outputs in the folder.
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
    }
    // The four files are one mesh.
    assert!(
        volumes
            .windows(2)
            .all(|w| (w[0] - w[1]).abs() < 1e-6 * w[0]),
        "{volumes:?}"
    );
}

#[test]
fn scale_is_millimetres_for_stl() {
    let dir = common::scratch_dir("export", "scale");
    let one = export(&dir.join("one.stl"), &["--detail", "16"]);
    let mm = export(&dir.join("mm.stl"), &["--detail", "16", "--scale", "25"]);
    let (v1, v25) = (reported(&one, "volume "), reported(&mm, "volume "));
    assert!(
        (v25 / v1 - 25f64.powi(3)).abs() < 1e-3 * 25f64.powi(3),
        "{v1} {v25}"
    );
    let mut file = std::fs::File::open(dir.join("mm.stl")).unwrap();
    let mesh = stl_io::read_stl(&mut file).unwrap();
    let r = mesh
        .vertices
        .iter()
        .map(|v| glam::Vec3::from(v.0).length())
        .fold(0.0f32, f32::max);
    assert!(r > 25.0 && r < 25.0 * 2.0, "largest radius {r} mm");
}

#[test]
fn the_mesh_is_closed_and_its_volume_converges() {
    for preset in PRESETS {
        let params = vkcrystal::core::presets::builtin(preset).unwrap().params;
        let coarse = CrystalMesh::build(&params, 48).unwrap();
        let fine = CrystalMesh::build(&params, 96).unwrap();
        coarse.check_closed().unwrap();
        fine.check_closed().unwrap();
        let (a, b) = (coarse.stats(), fine.stats());
        assert!(a.volume > 0.0);
        assert!(
            (a.volume - b.volume).abs() < 0.01 * b.volume,
            "{preset}: volume {} at 48, {} at 96",
            a.volume,
            b.volume
        );
        assert!(a.min_area > 0.0 && b.min_area > 0.0);
    }
}

/// Which pixels' centres a triangle list covers, projected as the renderer projects.
fn rasterize(
    positions: &[[f32; 3]],
    indices: &[u32],
    view_proj: glam::Mat4,
    size: u32,
) -> Vec<bool> {
    let s = size as f32;
    let screen: Vec<glam::Vec2> = positions
        .iter()
        .map(|p| {
            let c = view_proj * glam::Vec3::from(*p).extend(1.0);
            let ndc = c.xy() / c.w;
            (ndc * 0.5 + 0.5) * s
        })
        .collect();
    let mut mask = vec![false; (size * size) as usize];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| screen[t[k] as usize]);
        let area = (b - a).perp_dot(c - a);
        if area == 0.0 {
            continue;
        }
        let lo = a.min(b).min(c).floor().max(glam::Vec2::ZERO);
        let hi = a.max(b).max(c).ceil().min(glam::Vec2::splat(s));
        for y in lo.y as u32..hi.y as u32 {
            for x in lo.x as u32..hi.x as u32 {
                let p = glam::vec2(x as f32 + 0.5, y as f32 + 0.5);
                let w = [
                    (b - a).perp_dot(p - a),
                    (c - b).perp_dot(p - b),
                    (a - c).perp_dot(p - c),
                ];
                // Either winding: the silhouette has front and back faces.
                if w.iter().all(|&e| e * area >= 0.0) {
                    mask[(y * size + x) as usize] = true;
                }
            }
        }
    }
    mask
}

#[test]
fn the_exported_mesh_has_the_renders_silhouette_for_every_preset() {
    const SIZE: u32 = 512;
    let dir = common::scratch_dir("export", "silhouette");
    let mut report = Vec::new();
    for preset in PRESETS {
        let out = dir.join(format!("{preset}.glb"));
        export(&out, &["--preset", preset]);
        let (positions, _, indices) = glb_mesh(&out);
        let mut params: CrystalParams = vkcrystal::core::presets::builtin(preset).unwrap().params;
        // Opaque, so that the render's alpha is its coverage; the geometry is the same.
        params.transparency = 0.0;
        let image = common::render(
            &params,
            &HeadlessOptions {
                width: SIZE,
                height: SIZE,
                transparent_background: true,
                ..Default::default()
            },
        );
        let camera = vkcrystal::core::camera::OrbitCamera::from_params(&params);
        let placement = vkcrystal::core::camera::Placement::orbit(&camera, &params, 1.0, false);
        let mesh = rasterize(&positions, &indices, placement.object_to_clip, SIZE);
        let (mut both, mut either) = (0u64, 0u64);
        for (i, px) in image.pixels().enumerate() {
            let rendered = px[3] >= 128;
            both += (rendered && mesh[i]) as u64;
            either += (rendered || mesh[i]) as u64;
        }
        let iou = both as f64 / either as f64;
        eprintln!("{preset}: silhouette IoU {iou:.4} ({either} pixels)");
        report.push((preset, iou));
    }
    let bad: Vec<_> = report.iter().filter(|(_, iou)| *iou < MIN_IOU).collect();
    assert!(bad.is_empty(), "IoU below {MIN_IOU}: {bad:?}");
}

/// The Khronos glTF validator, installed by `./dev.sh test` (npm package gltf-validator).
fn validator() -> PathBuf {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/npm/node_modules/gltf-validator");
    assert!(
        path.join("package.json").is_file(),
        "the Khronos glTF validator is not installed at {}: run the tests with ./dev.sh test, \
         which installs it with npm",
        path.display()
    );
    path
}

#[test]
fn the_khronos_validator_reports_nothing_for_every_preset() {
    let validator = validator();
    let dir = common::scratch_dir("export", "validator");
    let script = dir.join("validate.js");
    std::fs::write(
        &script,
        "const fs = require('fs');\n\
         const v = require(process.argv[2]);\n\
         v.validateBytes(new Uint8Array(fs.readFileSync(process.argv[3])), {maxIssues: 100})\n\
          .then(r => console.log(JSON.stringify(r.issues)))\n\
          .catch(e => { console.error(String(e)); process.exit(1); });\n",
    )
    .unwrap();
    for preset in ["seed", "cells", "diamond", "ruby", "glass"] {
        let glb = dir.join(format!("{preset}.glb"));
        export(&glb, &["--preset", preset, "--detail", "32"]);
        let run = std::process::Command::new("node")
            .arg(&script)
            .arg(&validator)
            .arg(&glb)
            .output()
            .expect("run node (./dev.sh test installs Node.js where it is missing)");
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let issues: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        for key in ["numErrors", "numWarnings", "numInfos", "numHints"] {
            assert_eq!(issues[key], 0, "{preset}: {key} in {stdout}");
        }
    }
}

/// The JSON chunk of a `.glb`.
fn glb_json(path: &Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap();
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    assert_eq!(&bytes[16..20], b"JSON");
    serde_json::from_slice(&bytes[20..20 + len]).unwrap()
}

/// A gem's `.glb` is its model in glTF's terms: a smooth, fully transmissive dielectric with
/// the preset's ior, absorption (distance in the file's units) and dispersion (20 / Abbe), no
/// vertex colours; the report's model keeps its colours and KHR_materials_specular.
#[test]
fn a_gem_exports_as_a_transmissive_dielectric() {
    let dir = common::scratch_dir("export", "gem");
    let close = |a: &serde_json::Value, b: f64| (a.as_f64().unwrap() - b).abs() < 1e-5;
    for (preset, ior, abbe, distance) in [
        ("diamond", 2.417, Some(55.0), None),
        ("ruby", 1.77, Some(72.0), Some(0.6)),
        ("glass", 1.5, None, None),
    ] {
        let glb = dir.join(format!("{preset}.glb"));
        export(
            &glb,
            &["--preset", preset, "--detail", "16", "--scale", "2"],
        );
        let json = glb_json(&glb);
        let used: Vec<&str> = json["extensionsUsed"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e.as_str().unwrap())
            .collect();
        assert_eq!(used, vkcrystal::tools::export::GEM_EXTENSIONS, "{preset}");
        let material = &json["materials"][0];
        let ext = &material["extensions"];
        assert!(close(
            &material["pbrMetallicRoughness"]["roughnessFactor"],
            0.0
        ));
        assert!(close(
            &material["pbrMetallicRoughness"]["metallicFactor"],
            0.0
        ));
        assert!(close(
            &ext["KHR_materials_transmission"]["transmissionFactor"],
            1.0
        ));
        assert!(
            close(&ext["KHR_materials_ior"]["ior"], ior),
            "{preset}: {ext}"
        );
        let dispersion = abbe.map_or(0.0, |v: f64| 20.0 / v);
        assert!(
            close(&ext["KHR_materials_dispersion"]["dispersion"], dispersion),
            "{preset}: {ext}"
        );
        let volume = &ext["KHR_materials_volume"];
        let params = vkcrystal::core::presets::builtin(preset).unwrap().params;
        assert!(close(
            &volume["attenuationDistance"],
            2.0 * f64::from(params.absorption_distance)
        ));
        if let Some(d) = distance {
            assert!(
                close(&volume["attenuationDistance"], 2.0 * d),
                "{preset}: {volume}"
            );
        }
        let color = params.absorption_color.to_linear();
        for k in 0..3 {
            assert!(close(&volume["attenuationColor"][k], f64::from(color[k])));
        }
        // Twice the unit crystal's mean extent (about 2 x 2.5).
        let thickness = volume["thicknessFactor"].as_f64().unwrap();
        assert!((4.0..6.0).contains(&thickness), "{preset}: {thickness}");
        let attributes = &json["meshes"][0]["primitives"][0]["attributes"];
        assert!(
            attributes.get("COLOR_0").is_none(),
            "{preset}: {attributes}"
        );
    }
    let glb = dir.join("seed.glb");
    export(&glb, &["--preset", "seed", "--detail", "16"]);
    let json = glb_json(&glb);
    assert_eq!(
        json["extensionsUsed"],
        serde_json::json!(["KHR_materials_specular"])
    );
    assert!(json["meshes"][0]["primitives"][0]["attributes"]
        .get("COLOR_0")
        .is_some());
}

#[test]
fn bad_exports_are_refused_before_any_file() {
    let dir = common::scratch_dir("export", "bad");
    // A folder that cannot be made: a file (a device) stands where it would go.
    let missing = std::path::Path::new("/dev/null/sub/c.glb");
    let folder = dir.join("folder.glb");
    std::fs::create_dir(&folder).unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["-o".into(), dir.join("c.fbx").display().to_string()],
            ".glb",
        ),
        (
            vec![
                "-o".into(),
                dir.join("c.glb").display().to_string(),
                "--detail".into(),
                "3".into(),
            ],
            "detail 3",
        ),
        (
            vec![
                "-o".into(),
                dir.join("c.stl").display().to_string(),
                "--detail".into(),
                "513".into(),
            ],
            "detail 513",
        ),
        (
            vec![
                "-o".into(),
                dir.join("c.ply").display().to_string(),
                "--scale".into(),
                "0".into(),
            ],
            "scale",
        ),
        (
            vec!["-o".into(), missing.display().to_string()],
            "cannot make the folder",
        ),
        (vec!["-o".into(), folder.display().to_string()], "folder"),
        (
            vec![
                "-o".into(),
                dir.join("c.obj").display().to_string(),
                "--set".into(),
                "cell_density=0".into(),
            ],
            "cell_density",
        ),
    ];
    for (args, needle) in cases {
        let mut full = vec!["export"];
        full.extend(args.iter().map(String::as_str));
        let out = vkcrystal(&full);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["folder.glb"], "files were made");
}

#[test]
fn the_library_mesh_is_what_the_file_holds() {
    let dir = common::scratch_dir("export", "library");
    let out = dir.join("c.glb");
    export(&out, &["--detail", "24"]);
    let mesh = CrystalMesh::build(&CrystalParams::SEED, 24)
        .unwrap()
        .shaded();
    let (p, n, i) = glb_mesh(&out);
    assert_eq!((p, n, i), (mesh.positions, mesh.normals, mesh.indices));
}
