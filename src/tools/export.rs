//! Mesh export: [`crate::core::mesh::CrystalMesh`] written as glTF binary, Wavefront OBJ (with
//! its MTL), binary STL or binary PLY, the format by extension.
//!
//! What each file holds:
//!
//! - `.glb`: the shaded mesh (a vertex per point and facet: positions, the facets' normals and
//!   `COLOR_0`, the render's albedo and alpha in linear light), 32-bit indices, and a PBR
//!   material: metallic 0, roughness from the specular power (the Blinn-Phong exponent `n` as
//!   the GGX width `a = sqrt(2 / (n + 2))`, perceptual roughness `sqrt(a)`), the specular
//!   colour and strength through `KHR_materials_specular`, and alpha blending where the
//!   crystal is transparent. A gem (`optics = gem`) is instead what its model is: a smooth,
//!   fully transmissive dielectric without vertex colours, through `KHR_materials_transmission`,
//!   `KHR_materials_ior`, `KHR_materials_volume` (the absorption's colour and distance) and
//!   `KHR_materials_dispersion` (20 / Abbe number). Written with the `gltf` crate's JSON types
//!   and GLB container.
//! - `.obj` + `.mtl`: the welded points (watertight), the facets' normals, one material
//!   (`Kd` the mean albedo, `Ks` the specular colour, `Ns` the specular power, `d` the mean
//!   alpha). No crate writes OBJ well-kept and current, so this is the one format written
//!   here by hand (a few lines of text per element).
//! - `.stl`: binary, the welded triangles with their geometric normals (`stl_io`). Slicers read
//!   STL in millimetres: `--scale` sets the size.
//! - `.ply`: binary little-endian, the welded points with their colour (sRGB bytes) and the
//!   triangles (`ply-rs-bw`).
//!
//! Every file is written atomically; the OBJ's MTL first, so an OBJ never names a missing
//! material.

use crate::core::color::linear_to_srgb;
use crate::core::mesh::{self, CrystalMesh, MeshStats, ShadedMesh};
use crate::core::params::{CrystalParams, Optics};
use crate::error::Error;
use crate::host::output;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The formats, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// glTF 2.0 binary.
    Glb,
    /// Wavefront OBJ with an MTL beside it.
    Obj,
    /// Binary STL.
    Stl,
    /// Binary little-endian PLY.
    Ply,
}

impl MeshFormat {
    /// The format of `path`'s extension, or a message naming the path and the formats.
    pub fn from_path(path: &Path) -> Result<Self, Error> {
        let ext = output::extension_of(path);
        Ok(match ext.as_str() {
            "glb" => Self::Glb,
            "obj" => Self::Obj,
            "stl" => Self::Stl,
            "ply" => Self::Ply,
            _ => {
                return Err(Error::Input(format!(
                    "{}: unknown mesh format; use .glb (glTF binary), .obj (with .mtl), .stl \
                     (binary) or .ply (binary)",
                    path.display()
                )))
            }
        })
    }

    /// The format's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Glb => "glTF binary",
            Self::Obj => "Wavefront OBJ",
            Self::Stl => "binary STL",
            Self::Ply => "binary PLY",
        }
    }
}

/// What to export.
#[derive(Debug, Clone)]
pub struct ExportOptions {
    /// Grid segments per icosahedron edge ([`mesh::check_detail`]).
    pub detail: u32,
    /// Factor on every coordinate (1: the renderer's object space, sphere radius 1; for STL,
    /// millimetres per unit).
    pub scale: f32,
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self {
            detail: mesh::DEFAULT_DETAIL,
            scale: 1.0,
        }
    }
}

/// Checks everything about an export before any work: the format, the detail, the scale and
/// the output path (and the MTL's, for OBJ). Returns the format and the files to be written.
pub fn check(path: &Path, options: &ExportOptions) -> Result<(MeshFormat, Vec<PathBuf>), Error> {
    let format = MeshFormat::from_path(path)?;
    mesh::check_detail(options.detail).map_err(Error::Input)?;
    if !(options.scale.is_finite() && options.scale > 0.0 && options.scale <= 1e6) {
        return Err(Error::Input(format!(
            "scale {} is out of range: a positive factor up to 1e6",
            options.scale
        )));
    }
    let mut files = vec![output::check_output_path(path)?];
    if format == MeshFormat::Obj {
        files.push(output::check_output_path(&path.with_extension("mtl"))?);
    }
    Ok((format, files))
}

/// The export's measurements, in the file's units.
#[derive(Debug, Clone)]
pub struct ExportReport {
    /// The format written.
    pub format: MeshFormat,
    /// The mesh (volume and bounds scaled).
    pub stats: MeshStats,
    /// Vertices in the file (split per facet for glTF, welded otherwise).
    pub vertices: usize,
    /// Each file written and its size in bytes.
    pub files: Vec<(PathBuf, u64)>,
}

/// Builds the crystal's mesh and writes it to `path` (checked with [`check`] first).
pub fn export(
    params: &CrystalParams,
    options: &ExportOptions,
    path: &Path,
) -> Result<ExportReport, Error> {
    let (format, files) = check(path, options)?;
    let mut mesh = CrystalMesh::build(params, options.detail).map_err(Error::Input)?;
    crate::host::interrupt::check()?;
    // Scaled once here: the writers and the stats see the file's units. (Normals come from the
    // sphere points, which stay on the unit sphere.)
    if options.scale != 1.0 {
        for p in &mut mesh.points {
            *p = p.map(|c| c * options.scale);
        }
    }
    let stats = mesh.stats();
    let vertices = match format {
        MeshFormat::Glb => write_glb(&mesh, params, options.scale, path)?,
        MeshFormat::Obj => write_obj(&mesh, params, path, &files[1])?,
        MeshFormat::Stl => write_stl(&mesh, path)?,
        MeshFormat::Ply => write_ply(&mesh, params, path)?,
    };
    let files = files
        .into_iter()
        .map(|f| {
            let size = std::fs::metadata(&f).map(|m| m.len()).unwrap_or(0);
            (f, size)
        })
        .collect();
    Ok(ExportReport {
        format,
        stats,
        vertices,
        files,
    })
}

/// Perceptual roughness for a Blinn-Phong exponent.
pub fn roughness(specular_power: f32) -> f32 {
    (2.0 / (specular_power.max(0.0) + 2.0))
        .sqrt()
        .sqrt()
        .clamp(0.0, 1.0)
}

/// The mean of the render's albedo and alpha over the triangles (at each one's first corner).
fn mean_albedo(mesh: &CrystalMesh, params: &CrystalParams) -> [f32; 4] {
    let mut sum = [0.0f64; 4];
    for (t, &f) in mesh.triangles.iter().zip(&mesh.triangle_facets) {
        let c = mesh.albedo(params, t[0], f);
        for k in 0..4 {
            sum[k] += f64::from(c[k]);
        }
    }
    let n = mesh.triangles.len().max(1) as f64;
    sum.map(|v| (v / n) as f32)
}

// The material extension's struct grows a field for each KHR extension a build enables (cargo
// features unify across a dependency graph), so its `..Default::default()` stays.
#[allow(clippy::needless_update)]
fn write_glb(
    mesh: &CrystalMesh,
    params: &CrystalParams,
    scale: f32,
    path: &Path,
) -> Result<usize, Error> {
    use gltf::json;
    use json::validation::Checked::Valid;
    use json::validation::USize64;

    let shaded: ShadedMesh = mesh.shaded();
    let n = shaded.positions.len();
    // A gem is a clear dielectric: no vertex colours (glTF would tint the transmitted light
    // by them), its colour is the volume's absorption.
    let gem = params.optics == Optics::Gem;
    // One buffer: positions, normals, colours (unsigned short, normalised), indices.
    let mut bin: Vec<u8> = Vec::with_capacity(n * (12 + 12 + 8) + shaded.indices.len() * 4);
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    for p in &shaded.positions {
        for k in 0..3 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
        bin.extend_from_slice(bytemuck::cast_slice(p));
    }
    let normals_at = bin.len();
    for nrm in &shaded.normals {
        bin.extend_from_slice(bytemuck::cast_slice(nrm));
    }
    let colors_at = bin.len();
    if !gem {
        for (&p, &f) in shaded.point_of.iter().zip(&shaded.facet_of) {
            let c = mesh.albedo(params, p, f);
            let q = c.map(|v| (v.clamp(0.0, 1.0) * 65535.0).round() as u16);
            bin.extend_from_slice(bytemuck::cast_slice(&q));
        }
    }
    let indices_at = bin.len();
    bin.extend_from_slice(bytemuck::cast_slice(&shaded.indices));

    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(format!("vkcrystal {}", env!("CARGO_PKG_VERSION"))),
            version: "2.0".into(),
            ..Default::default()
        },
        extensions_used: if gem {
            GEM_EXTENSIONS.iter().map(|e| e.to_string()).collect()
        } else {
            vec!["KHR_materials_specular".into()]
        },
        ..Default::default()
    };
    let buffer = root.push(json::Buffer {
        byte_length: USize64::from(bin.len()),
        name: None,
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    let view = |root: &mut json::Root, offset: usize, len: usize, target: json::buffer::Target| {
        root.push(json::buffer::View {
            buffer,
            byte_length: USize64::from(len),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: Some(Valid(target)),
            extensions: None,
            extras: Default::default(),
        })
    };
    let v_pos = view(&mut root, 0, n * 12, json::buffer::Target::ArrayBuffer);
    let v_nrm = view(
        &mut root,
        normals_at,
        n * 12,
        json::buffer::Target::ArrayBuffer,
    );
    let v_col = (!gem).then(|| {
        view(
            &mut root,
            colors_at,
            n * 8,
            json::buffer::Target::ArrayBuffer,
        )
    });
    let v_idx = view(
        &mut root,
        indices_at,
        shaded.indices.len() * 4,
        json::buffer::Target::ElementArrayBuffer,
    );
    let accessor = |root: &mut json::Root,
                    view: json::Index<json::buffer::View>,
                    count: usize,
                    component: json::accessor::ComponentType,
                    type_: json::accessor::Type,
                    normalized: bool,
                    bounds: Option<([f32; 3], [f32; 3])>| {
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(count),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(type_),
            min: bounds.map(|b| json::Value::from(b.0.to_vec())),
            max: bounds.map(|b| json::Value::from(b.1.to_vec())),
            name: None,
            normalized,
            sparse: None,
        })
    };
    use json::accessor::{ComponentType as C, Type as T};
    let a_pos = accessor(
        &mut root,
        v_pos,
        n,
        C::F32,
        T::Vec3,
        false,
        Some((min, max)),
    );
    let a_nrm = accessor(&mut root, v_nrm, n, C::F32, T::Vec3, false, None);
    let a_col = v_col.map(|v| accessor(&mut root, v, n, C::U16, T::Vec4, true, None));
    let a_idx = accessor(
        &mut root,
        v_idx,
        shaded.indices.len(),
        C::U32,
        T::Scalar,
        false,
        None,
    );

    let material = if gem {
        let size = (0..3).map(|k| max[k] - min[k]).sum::<f32>() / 3.0;
        root.push(gem_material(params, scale, size))
    } else {
        let specular = crate::core::mesh::specular_linear(params);
        root.push(json::Material {
            name: Some("vkcrystal crystal".into()),
            alpha_mode: Valid(if params.transparency > 0.0 {
                json::material::AlphaMode::Blend
            } else {
                json::material::AlphaMode::Opaque
            }),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor([1.0, 1.0, 1.0, 1.0]),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(roughness(params.specular_power)),
                ..Default::default()
            },
            extensions: Some(json::extensions::material::Material {
                specular: Some(json::extensions::material::Specular {
                    specular_factor: json::extensions::material::SpecularFactor(1.0),
                    specular_texture: None,
                    specular_color_factor: json::extensions::material::SpecularColorFactor(
                        specular,
                    ),
                    specular_color_texture: None,
                    extras: Default::default(),
                }),
                ..Default::default()
            }),
            ..Default::default()
        })
    };
    let mut attributes = std::collections::BTreeMap::new();
    attributes.insert(Valid(json::mesh::Semantic::Positions), a_pos);
    attributes.insert(Valid(json::mesh::Semantic::Normals), a_nrm);
    if let Some(a_col) = a_col {
        attributes.insert(Valid(json::mesh::Semantic::Colors(0)), a_col);
    }
    let gltf_mesh = root.push(json::Mesh {
        name: Some("crystal".into()),
        primitives: vec![json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(a_idx),
            material: Some(material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }],
        weights: None,
        extensions: None,
        extras: Default::default(),
    });
    let node = root.push(json::Node {
        mesh: Some(gltf_mesh),
        name: Some("crystal".into()),
        ..Default::default()
    });
    let scene = root.push(json::Scene {
        name: Some("vkcrystal".into()),
        nodes: vec![node],
        extensions: None,
        extras: Default::default(),
    });
    root.scene = Some(scene);

    let json_bytes = json::serialize::to_vec(&root)
        .map_err(|e| Error::write_failed(path, format_args!("glTF JSON: {e}")))?;
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            // to_writer fills in the length.
            length: 0,
        },
        json: std::borrow::Cow::Owned(json_bytes),
        bin: Some(std::borrow::Cow::Owned(bin)),
    };
    output::write_atomic(path, |file| {
        glb.to_writer(file)
            .map_err(|e| Error::write_failed(path, format_args!("GLB: {e}")))
    })?;
    Ok(n)
}

/// The glTF extensions a gem's material uses.
pub const GEM_EXTENSIONS: [&str; 4] = [
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_materials_volume",
    "KHR_materials_dispersion",
];

/// A gem's material: the gem model as glTF states it, a smooth dielectric (the model reflects
/// and refracts the environment as a perfect mirror would; `specular_power` shapes only the
/// light's highlight, which glTF's lights make by themselves), fully transmissive, with the
/// ior, the volume's absorption (colour and distance, the distance in the file's units) and
/// the dispersion as glTF defines it, 20 / Abbe number (0: none). The volume's thickness, which
/// rasterisers use to fake the path inside, is the crystal's mean extent `size`.
#[allow(clippy::needless_update)]
fn gem_material(params: &CrystalParams, scale: f32, size: f32) -> gltf::json::Material {
    use gltf::json;
    use json::extensions::material as ext;
    let optics = params.gem_optics();
    let dispersion = optics.abbe.map_or(0.0, |v| 20.0 / f64::from(v));
    let dispersion_ext: json::Value = [("dispersion", json::Value::from(dispersion))]
        .into_iter()
        .collect();
    json::Material {
        name: Some("vkcrystal gem".into()),
        alpha_mode: json::validation::Checked::Valid(json::material::AlphaMode::Opaque),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor([1.0, 1.0, 1.0, 1.0]),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(0.0),
            ..Default::default()
        },
        extensions: Some(ext::Material {
            transmission: Some(ext::Transmission {
                transmission_factor: ext::TransmissionFactor(1.0),
                transmission_texture: None,
                extras: Default::default(),
            }),
            ior: Some(ext::Ior {
                ior: ext::IndexOfRefraction(optics.ior),
                extras: Default::default(),
            }),
            volume: Some(ext::Volume {
                thickness_factor: ext::ThicknessFactor(size),
                thickness_texture: None,
                attenuation_distance: ext::AttenuationDistance(optics.absorption_distance * scale),
                attenuation_color: ext::AttenuationColor(optics.absorption_color),
                extras: Default::default(),
            }),
            others: [("KHR_materials_dispersion".to_string(), dispersion_ext)]
                .into_iter()
                .collect(),
            ..Default::default()
        }),
        ..Default::default()
    }
}

fn write_obj(
    mesh: &CrystalMesh,
    params: &CrystalParams,
    path: &Path,
    mtl: &Path,
) -> Result<usize, Error> {
    let albedo = mean_albedo(mesh, params);
    let specular = crate::core::mesh::specular_linear(params);
    let mtl_name = mtl
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "crystal.mtl".into());
    let mut m = String::new();
    let _ = writeln!(m, "# vkcrystal {}", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(m, "newmtl crystal");
    let _ = writeln!(m, "Kd {:.6} {:.6} {:.6}", albedo[0], albedo[1], albedo[2]);
    let _ = writeln!(m, "Ka 0 0 0");
    let _ = writeln!(
        m,
        "Ks {:.6} {:.6} {:.6}",
        specular[0], specular[1], specular[2]
    );
    let _ = writeln!(m, "Ns {:.4}", params.specular_power);
    let _ = writeln!(m, "d {:.6}", albedo[3]);
    let _ = writeln!(m, "illum 2");
    output::write_bytes_atomic(mtl, m.as_bytes())?;

    // Normals: one per (point, facet), shared by the triangles of the facet at the point.
    let shaded = mesh.shaded();
    let mut text = String::with_capacity(mesh.points.len() * 40 + mesh.triangles.len() * 40);
    let _ = writeln!(text, "# vkcrystal {}", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(text, "mtllib {mtl_name}");
    let _ = writeln!(text, "o crystal");
    for p in &mesh.points {
        let _ = writeln!(text, "v {} {} {}", p[0], p[1], p[2]);
    }
    for n in &shaded.normals {
        let _ = writeln!(text, "vn {} {} {}", n[0], n[1], n[2]);
    }
    let _ = writeln!(text, "usemtl crystal");
    for t in shaded.indices.chunks_exact(3) {
        // OBJ counts from 1; positions are the welded points, normals the shaded vertices.
        let corner = |k: usize| (shaded.point_of[t[k] as usize] + 1, t[k] + 1);
        let (a, b, c) = (corner(0), corner(1), corner(2));
        let _ = writeln!(text, "f {}//{} {}//{} {}//{}", a.0, a.1, b.0, b.1, c.0, c.1);
    }
    output::write_bytes_atomic(path, text.as_bytes())?;
    Ok(mesh.points.len())
}

fn write_stl(mesh: &CrystalMesh, path: &Path) -> Result<usize, Error> {
    let triangles: Vec<stl_io::Triangle> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.points[i as usize]);
            let [va, vb, vc] = [a, b, c].map(glam::Vec3::from);
            let n = (vb - va).cross(vc - va).normalize_or_zero();
            stl_io::Triangle {
                normal: stl_io::Normal::new(n.to_array()),
                vertices: [a, b, c].map(stl_io::Vertex::new),
            }
        })
        .collect();
    output::write_atomic(path, |file| {
        stl_io::write_stl(&mut &mut *file, triangles.iter()).map_err(|e| Error::io(path, e))
    })?;
    Ok(mesh.points.len())
}

fn write_ply(mesh: &CrystalMesh, params: &CrystalParams, path: &Path) -> Result<usize, Error> {
    use ply_rs_bw::ply::{
        Addable, DefaultElement, ElementDef, Encoding, Ply, Property, PropertyDef, PropertyType,
        ScalarType,
    };
    let mut ply = Ply::<DefaultElement>::new();
    ply.header.encoding = Encoding::BinaryLittleEndian;
    ply.header
        .comments
        .push(format!("vkcrystal {}", env!("CARGO_PKG_VERSION")));
    let mut vertex = ElementDef::new("vertex".to_string());
    for name in ["x", "y", "z"] {
        vertex.properties.add(PropertyDef::new(
            name.to_string(),
            PropertyType::Scalar(ScalarType::Float),
        ));
    }
    for name in ["red", "green", "blue", "alpha"] {
        vertex.properties.add(PropertyDef::new(
            name.to_string(),
            PropertyType::Scalar(ScalarType::UChar),
        ));
    }
    ply.header.elements.add(vertex);
    let mut face = ElementDef::new("face".to_string());
    face.properties.add(PropertyDef::new(
        "vertex_indices".to_string(),
        PropertyType::List(ScalarType::UChar, ScalarType::UInt),
    ));
    ply.header.elements.add(face);

    // A point's colour: that of the first triangle's facet that uses it.
    let mut facet_of_point = vec![u32::MAX; mesh.points.len()];
    for (t, &f) in mesh.triangles.iter().zip(&mesh.triangle_facets) {
        for &p in t {
            if facet_of_point[p as usize] == u32::MAX {
                facet_of_point[p as usize] = f;
            }
        }
    }
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let vertices: Vec<DefaultElement> = mesh
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let c = mesh.albedo(params, i as u32, facet_of_point[i]);
            let mut e = DefaultElement::new();
            e.insert("x".into(), Property::Float(p[0]));
            e.insert("y".into(), Property::Float(p[1]));
            e.insert("z".into(), Property::Float(p[2]));
            e.insert("red".into(), Property::UChar(byte(linear_to_srgb(c[0]))));
            e.insert("green".into(), Property::UChar(byte(linear_to_srgb(c[1]))));
            e.insert("blue".into(), Property::UChar(byte(linear_to_srgb(c[2]))));
            e.insert("alpha".into(), Property::UChar(byte(c[3])));
            e
        })
        .collect();
    let faces: Vec<DefaultElement> = mesh
        .triangles
        .iter()
        .map(|t| {
            let mut e = DefaultElement::new();
            e.insert("vertex_indices".into(), Property::ListUInt(t.to_vec()));
            e
        })
        .collect();
    ply.payload.insert("vertex".into(), vertices);
    ply.payload.insert("face".into(), faces);
    output::write_atomic(path, |file| {
        ply_rs_bw::writer::Writer::new()
            .write_ply(&mut &mut *file, &mut ply)
            .map(|_| ())
            .map_err(|e| Error::io(path, e))
    })?;
    Ok(mesh.points.len())
}
