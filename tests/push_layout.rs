//! The push-constant blocks' member offsets in the compiled SPIR-V equal the Rust structs'.

use rspirv::dr::{Module, Operand};
use rspirv::spirv::{Decoration, Op};
use std::collections::BTreeMap;
use std::mem::offset_of;
use vkcrystal::push::{BackgroundPush, PushConstants};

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
        light_dir_oct, seed, flags, main_color, base_color, specular_color, light_color,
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
    ] {
        assert_eq!(members(spirv, "CrystalPush"), rust, "{stage}");
    }
    let last = rust.last().unwrap().1 + 4;
    assert_eq!(last as usize, std::mem::size_of::<PushConstants>());
    assert!(std::mem::size_of::<PushConstants>() <= 128);
}

#[test]
fn background_push_block_matches_rust_struct() {
    let rust = rust_members!(BackgroundPush: top_color, bottom_color);
    assert_eq!(
        members(vkcrystal::spirv::BACKGROUND_FRAG, "BackgroundPush"),
        rust
    );
}
