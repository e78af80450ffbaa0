//! Property-based tests of the two ways properties come in: random TOML documents (as preset
//! files) and random `--set KEY=VALUE` strings. Never a panic; either accepted with every
//! property within its range, or refused with a message naming the key.

use proptest::prelude::*;
use vkcrystal::core::presets::parse_preset;
use vkcrystal::core::properties::{Kind, PROPERTIES};
use vkcrystal::CrystalParams;

/// Every property of `params` within its kind's range.
fn within_ranges(params: &CrystalParams) -> Result<(), String> {
    for p in PROPERTIES {
        let text = params.get(p.name).expect("every property has a value");
        let ok = match p.kind {
            Kind::Float {
                min,
                max,
                min_exclusive,
            } => {
                let v: f32 = text.parse().map_err(|_| format!("{}: '{text}'", p.name))?;
                v.is_finite() && v <= max && if min_exclusive { v > min } else { v >= min }
            }
            Kind::Int { min, max } => {
                let v: i64 = text.parse().map_err(|_| format!("{}: '{text}'", p.name))?;
                (min..=max).contains(&v)
            }
            Kind::Color => {
                text.len() == 7
                    && text.starts_with('#')
                    && text[1..].chars().all(|c| c.is_ascii_hexdigit())
            }
            Kind::Direction => {
                let v: Vec<f32> = text
                    .split(',')
                    .map(|x| x.parse().unwrap_or(f32::NAN))
                    .collect();
                v.len() == 3 && v.iter().all(|x| x.is_finite()) && v.iter().any(|x| *x != 0.0)
            }
            Kind::ColorMode => ["blend", "noise", "cells"].contains(&text.as_str()),
            Kind::Optics => ["report", "gem"].contains(&text.as_str()),
            Kind::Environment => !text.trim().is_empty(),
            Kind::Abbe => {
                text == "off"
                    || text
                        .parse::<f32>()
                        .is_ok_and(|v| (5.0..=1000.0).contains(&v))
            }
        };
        if !ok {
            return Err(format!(
                "{} = {text} is out of its range {:?}",
                p.name, p.kind
            ));
        }
    }
    Ok(())
}

/// A key: mostly real property names, sometimes near misses and junk.
fn key() -> impl Strategy<Value = String> {
    let names: Vec<String> = PROPERTIES.iter().map(|p| p.name.to_string()).collect();
    prop_oneof![
        6 => proptest::sample::select(names.clone()),
        1 => proptest::sample::select(names).prop_map(|n| format!("{n}x")),
        1 => "[a-z_]{1,16}",
        1 => Just("description".to_string()),
    ]
}

/// A TOML value of any type, biased towards numbers near and beyond the ranges.
fn toml_value() -> impl Strategy<Value = String> {
    prop_oneof![
        // Floats (TOML needs a digit after the point), special values, integers.
        (-1.0e4f64..1.0e4).prop_map(|f| format!("{f:.6}")),
        (-2.0f64..2.0).prop_map(|f| format!("{f:.4}")),
        prop_oneof![
            Just("inf".to_string()),
            Just("-inf".to_string()),
            Just("nan".to_string()),
            Just("1e309".to_string()),
            Just("0.0".to_string()),
            Just("-0.0".to_string()),
        ],
        any::<i64>().prop_map(|i| i.to_string()),
        (-300i64..300).prop_map(|i| i.to_string()),
        // Strings: colours, modes, junk.
        "#[0-9a-fA-F]{0,8}".prop_map(|s| format!("\"{s}\"")),
        prop_oneof![Just("blend"), Just("noise"), Just("cells"), Just("Cells")]
            .prop_map(|s| format!("\"{s}\"")),
        "[ -~&&[^\"\\\\]]{0,12}".prop_map(|s| format!("\"{s}\"")),
        // Lists, of numbers or not.
        proptest::collection::vec(-5.0f64..5.0, 0..5).prop_map(|v| format!(
            "[{}]",
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        )),
        Just("[\"a\", 1]".to_string()),
        Just("true".to_string()),
        Just("{ a = 1 }".to_string()),
        Just("1979-05-27".to_string()),
    ]
}

/// A whole document: lines of `key = value`, sometimes broken.
fn document() -> impl Strategy<Value = String> {
    proptest::collection::vec(
        prop_oneof![
            8 => (key(), toml_value()).prop_map(|(k, v)| format!("{k} = {v}")),
            1 => "[ -~]{0,20}",
            1 => Just("[table]".to_string()),
        ],
        0..8,
    )
    .prop_map(|lines| lines.join("\n"))
}

/// A `--set` value as people type them: plausible numbers, colours, directions and modes.
fn plain_value() -> impl Strategy<Value = String> {
    prop_oneof![
        (-2.0f64..2.0).prop_map(|f| format!("{f:.3}")),
        (-1.0f64..200.0).prop_map(|f| format!("{f}")),
        (-5i64..300).prop_map(|i| i.to_string()),
        "#[0-9a-fA-F]{6}",
        (-2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0)
            .prop_map(|(x, y, z)| format!("{x:.2},{y:.2}, {z:.2}")),
        prop_oneof![Just("blend"), Just("noise"), Just("cells")].prop_map(String::from),
    ]
}

/// A `--set` string.
fn assignment() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (key(), plain_value()).prop_map(|(k, v)| format!("{k}={v}")),
        4 => (key(), "[ -~]{0,14}").prop_map(|(k, v)| format!("{k}={v}")),
        2 => (key(), toml_value()).prop_map(|(k, v)| format!("{k}={}", v.trim_matches('"'))),
        1 => "[ -~]{0,24}",
        1 => key().prop_map(|k| format!(" {k} = ")),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 4000,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn preset_documents_are_accepted_in_range_or_refused_by_key(doc in document()) {
        let base = CrystalParams::default();
        match parse_preset(&doc, "fuzz.toml", &base) {
            Ok(preset) => {
                if let Err(e) = within_ranges(&preset.params) {
                    panic!("accepted out of range: {e}\n{doc}");
                }
            }
            Err(e) => {
                let text = e.to_string();
                prop_assert!(text.contains("fuzz.toml"), "{text}");
                // A refused key is named, unless the document is not TOML at all.
                let named = text.contains("malformed TOML")
                    || text.contains("description")
                    || doc.lines().any(|l| {
                        let l = l.trim();
                        let k = if l.starts_with('[') {
                            l.trim_matches(|c| c == '[' || c == ']').trim()
                        } else {
                            l.split('=').next().unwrap_or("").trim()
                        };
                        !k.is_empty() && text.contains(k)
                    });
                prop_assert!(named, "the message names no key: {text}\n{doc}");
            }
        }
    }

    #[test]
    fn set_strings_are_accepted_in_range_or_refused_by_key(set in assignment()) {
        let mut params = CrystalParams::default();
        match params.apply_assignment(&set) {
            Ok(()) => {
                if let Err(e) = within_ranges(&params) {
                    panic!("accepted out of range: {e} from --set {set}");
                }
            }
            Err(e) => {
                let text = e.to_string();
                match set.split_once('=') {
                    Some((k, _)) if !k.trim().is_empty() => {
                        prop_assert!(text.contains(k.trim()), "{text} (from --set {set})")
                    }
                    _ => prop_assert!(text.contains("KEY=VALUE") || text.contains("--set"), "{text}"),
                }
            }
        }
    }
}
