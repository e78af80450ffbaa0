//! The push-constant blocks' member offsets in the compiled SPIR-V equal the Rust structs'.

use rspirv::dr::{Module, Operand};
use rspirv::spirv::{Decoration, Op};
use std::collections::BTreeMap;
use std::mem::offset_of;
use vkcrystal::core::push::{BackgroundPush, PushConstants};

/// (member name, offset) of the struct type named `block` in `spirv`.
fn members(spirv: &[u8], block: &str) -> Vec<(String, u32)> {
    let module: Module = rspirv::dr::load_bytes(spirv).expect("parse SPIR-V");
    let id = module
        .debug_names
        .iter()
        .find(|i| {
            i.class.opcode == Op::Name
                && matches!(&i.operands[1], Operand::LiteralString(s) if s == block)
        })
        .and_then(|i| i.operands[0].id_ref_any())
        .unwrap_or_else(|| panic!("no type named {block}"));
    let mut names = BTreeMap::new();
    for i in &module.debug_names {
        if i.class.opcode == Op::MemberName && i.operands[0].id_ref_any() == Some(id) {
            if let (Operand::LiteralBit32(index), Operand::LiteralString(name)) =
                (&i.operands[1], &i.operands[2])
            {
                names.insert(*index, name.clone());
            }
        }
    }
    let mut offsets = BTreeMap::new();
    for i in &module.annotations {
        if i.class.opcode == Op::MemberDecorate
            && i.operands[0].id_ref_any() == Some(id)
            && i.operands[2] == Operand::Decoration(Decoration::Offset)
        {
            if let (Operand::LiteralBit32(index), Operand::LiteralBit32(offset)) =
                (&i.operands[1], &i.operands[3])
            {
                offsets.insert(*index, *offset);
            }
        }
    }
    assert_eq!(
        names.len(),
        offsets.len(),
        "every member has a name and an offset"
    );
    names
        .into_iter()
        .map(|(index, name)| (name, offsets[&index]))
        .collect()
}

macro_rules! rust_members {
    ($ty:ty: $($field:ident),* $(,)?) => {
        vec![$((stringify!($field).to_string(), offset_of!($ty, $field) as u32)),*]
    };
}

#[test]
fn crystal_push_block_matches_rust_struct() {
    let rust = rust_members!(PushConstants: view_proj, camera_pos, cell_density, displacement,
        light_dir_oct, seed, tess_level, main_color, base_color, specular_color, light_color,
        ambient_color, blend_transparency, power_translucency, viewport);
    for (stage, spirv) in [
        ("crystal.tesc", vkcrystal::spirv::CRYSTAL_TESC),
        ("crystal.tese", vkcrystal::spirv::CRYSTAL_TESE),
        ("mesh.vert", vkcrystal::spirv::MESH_VERT),
        ("crystal.frag", vkcrystal::spirv::CRYSTAL_FRAG),
        (
            "crystal_reference.frag",
            vkcrystal::spirv::CRYSTAL_REFERENCE_FRAG,
        ),
        ("crystal_gem.frag", vkcrystal::spirv::CRYSTAL_GEM_FRAG),
        (
            "crystal_gem_image.frag",
            vkcrystal::spirv::CRYSTAL_GEM_IMAGE_FRAG,
        ),
        ("environment.vert", vkcrystal::spirv::ENVIRONMENT_VERT),
        ("environment.frag", vkcrystal::spirv::ENVIRONMENT_FRAG),
        (
            "environment_image.frag",
            vkcrystal::spirv::ENVIRONMENT_IMAGE_FRAG,
        ),
    ] {
        assert_eq!(members(spirv, "CrystalPush"), rust, "{stage}");
    }
    let last = rust.last().unwrap().1 + 4;
    assert_eq!(last as usize, std::mem::size_of::<PushConstants>());
    assert!(std::mem::size_of::<PushConstants>() <= 128);
}

#[test]
fn background_push_block_matches_rust_struct() {
    let rust = rust_members!(BackgroundPush: top_color, bottom_color, rows_start, rows_scale);
    assert_eq!(
        members(vkcrystal::spirv::BACKGROUND_VERT, "BackgroundPush"),
        rust
    );
}

/// (name, SpecId) of every specialisation constant in `spirv`.
fn spec_constants(spirv: &[u8]) -> BTreeMap<String, u32> {
    let module: Module = rspirv::dr::load_bytes(spirv).expect("parse SPIR-V");
    let mut out = BTreeMap::new();
    for a in &module.annotations {
        if a.class.opcode == Op::Decorate
            && a.operands[1] == Operand::Decoration(Decoration::SpecId)
        {
            let id = a.operands[0].id_ref_any();
            let name = module
                .debug_names
                .iter()
                .find(|n| n.class.opcode == Op::Name && n.operands[0].id_ref_any() == id)
                .and_then(|n| match &n.operands[1] {
                    Operand::LiteralString(s) => Some(s.clone()),
                    _ => None,
                })
                .expect("a named specialisation constant");
            let Operand::LiteralBit32(spec_id) = a.operands[2] else {
                panic!("SpecId without a literal")
            };
            out.insert(name, spec_id);
        }
    }
    out
}

#[test]
fn fragment_specialisation_ids_match_rust() {
    use vkcrystal::core::renderer::spec_id;
    let rust = BTreeMap::from([
        ("VIEW".to_string(), spec_id::VIEW),
        ("COLOR_MODE".to_string(), spec_id::COLOR_MODE),
        ("OUTPUT_ENCODING".to_string(), spec_id::OUTPUT_ENCODING),
    ]);
    assert_eq!(
        spec_constants(vkcrystal::spirv::CRYSTAL_REFERENCE_FRAG),
        rust,
        "crystal_reference.frag"
    );
    // The default stage also draws occluding ridges through the sample mask, by sample count.
    let mut default = rust.clone();
    default.insert("SAMPLES".to_string(), spec_id::SAMPLES);
    assert_eq!(
        spec_constants(vkcrystal::spirv::CRYSTAL_FRAG),
        default,
        "crystal.frag"
    );
    // The gem's pixels: its optics, not a view or colour mode; the sample count for the
    // coverage of its view rays.
    let mut gem = rust.clone();
    gem.remove("COLOR_MODE");
    gem.remove("VIEW");
    gem.insert("GEM_DISPERSION".to_string(), spec_id::GEM_DISPERSION);
    gem.insert("SAMPLES".to_string(), spec_id::SAMPLES);
    assert_eq!(
        spec_constants(vkcrystal::spirv::CRYSTAL_GEM_FRAG),
        gem,
        "crystal_gem.frag"
    );
    assert_eq!(
        spec_constants(vkcrystal::spirv::CRYSTAL_GEM_IMAGE_FRAG),
        gem,
        "crystal_gem_image.frag"
    );
    // The control stage's switch between adaptive and uniform (reference) tessellation, and
    // the colour mode the control stage mixes the albedo for.
    let tesc = spec_constants(vkcrystal::spirv::CRYSTAL_TESC);
    assert_eq!(tesc.get("ADAPTIVE"), Some(&spec_id::ADAPTIVE), "{tesc:?}");
    assert_eq!(
        tesc.get("COLOR_MODE"),
        Some(&spec_id::COLOR_MODE),
        "{tesc:?}"
    );
    // The flat baseline uses COLOR_MODE and OUTPUT_ENCODING (the compiler drops the unused
    // VIEW); the sky's fragment stage only OUTPUT_ENCODING.
    let flat = spec_constants(vkcrystal::spirv::FLAT_FRAG);
    assert_eq!(flat.get("COLOR_MODE"), Some(&spec_id::COLOR_MODE));
    assert_eq!(flat.get("OUTPUT_ENCODING"), Some(&spec_id::OUTPUT_ENCODING));
    let sky = spec_constants(vkcrystal::spirv::BACKGROUND_FRAG);
    assert_eq!(
        sky,
        BTreeMap::from([("OUTPUT_ENCODING".to_string(), spec_id::OUTPUT_ENCODING)]),
        "background.frag"
    );
    for (name, id) in &flat {
        assert_eq!(rust.get(name), Some(id), "flat.frag {name}");
    }
}

#[test]
fn shader_enums_match_rust() {
    // The values the fragment stage compares VIEW and COLOR_MODE with.
    let glsl = include_str!("../shaders/include/spec_constants.glsl");
    let define = |name: &str| -> u32 {
        let line = glsl
            .lines()
            .find(|l| l.starts_with(&format!("#define {name} ")))
            .unwrap_or_else(|| panic!("no #define {name}"));
        line.split_whitespace()
            .nth(2)
            .unwrap()
            .trim_end_matches('u')
            .parse()
            .unwrap()
    };
    use vkcrystal::core::params::ColorMode;
    use vkcrystal::core::push::View;
    for view in View::ALL {
        let name = format!("VIEW_{}", view.name().to_uppercase());
        assert_eq!(define(&name), view as u32, "{name}");
    }
    for mode in ColorMode::ALL {
        let name = format!("COLOR_MODE_{}", mode.name().to_uppercase());
        assert_eq!(define(&name), mode.index(), "{name}");
    }
    use vkcrystal::OutputEncoding;
    for (encoding, name) in [
        (OutputEncoding::Linear, "OUTPUT_LINEAR"),
        (OutputEncoding::Srgb, "OUTPUT_SRGB"),
    ] {
        assert_eq!(define(name), encoding as u32, "{name}");
    }
}
