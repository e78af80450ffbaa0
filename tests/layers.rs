//! The library's layers point down, and unsafe code stays where ARCHITECTURE.md says.
//!
//! Every file under `src/` belongs to a room (`vk`, `error`, a module of `core`, `host` or
//! `tools`; a folder module such as `core::renderer` or `host::viewer` is one room), and every
//! room stands on a floor of [`FLOORS`]. A path that a file names (`crate::…`, `super::…`),
//! comments and strings left out, may reach its own room or a room on a lower floor, never one
//! on its own floor or above. The crate root's re-exports (`crate::Error`, `crate::spirv`) are
//! for users: inside the crate a path names the module that owns the item.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The rooms, bottom floor first. A room may import only from the floors below its own.
const FLOORS: &[&[&str]] = &[
    &["vk"],
    &["error"],
    &[
        "core::bvh",
        "core::color",
        "core::fast_map",
        "core::noise",
        "core::pack",
        "core::spirv",
    ],
    &["core::geometry", "core::params", "core::environment"],
    &[
        "core::properties",
        "core::camera",
        "core::mesh",
        "core::creases",
    ],
    &["core::presets", "core::push", "core::optics"],
    &["core::options"],
    &["core::renderer"],
    &["host::interrupt", "host::target"],
    &["host::output"],
    &["host::frame_capture", "host::headless"],
    &["host::viewer"],
    &[
        "tools::batch",
        "tools::bench",
        "tools::export",
        "tools::figures",
        "tools::turntable",
    ],
    &["tools::sweep"],
];

/// The layers whose modules are rooms of their own; `vk` and `error` are one room each.
const SPLIT_LAYERS: &[&str] = &["core", "host", "tools"];

/// The module path of a file under `src/` (`src/core/renderer/pipelines.rs` is
/// `core::renderer::pipelines`, `src/core/renderer/mod.rs` is `core::renderer`).
fn module_of(relative: &Path) -> Vec<String> {
    let mut parts: Vec<String> = relative
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().expect("a file");
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_string());
    }
    parts
}

/// The room of an absolute module path, or None for the crate root and the layers' own
/// `mod.rs` files (which only declare modules).
fn room_of(path: &[String]) -> Option<String> {
    let first = path.first()?;
    if SPLIT_LAYERS.contains(&first.as_str()) {
        let second = path.get(1)?;
        Some(format!("{first}::{second}"))
    } else {
        Some(first.clone())
    }
}

fn floor_of(room: &str) -> Option<usize> {
    FLOORS.iter().position(|floor| floor.contains(&room))
}

/// The source with comments, string and character literals blanked out (lines kept), so that
/// what is left is code.
fn code_only(source: &str) -> String {
    let b = source.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    let blank = |c: u8| if c == b'\n' { b'\n' } else { b' ' };
    while i < b.len() {
        let rest = &b[i..];
        if rest.starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                out.push(b' ');
                i += 1;
            }
        } else if rest.starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    out.extend_from_slice(b"  ");
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    out.extend_from_slice(b"  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
        } else if rest.starts_with(b"r#\"") || rest.starts_with(b"r\"") {
            // A raw string: up to the quote followed by as many hashes.
            let hashes = rest[1..].iter().take_while(|&&c| c == b'#').count();
            let mut end = b"\"".to_vec();
            end.extend(std::iter::repeat_n(b'#', hashes));
            let open = 2 + hashes;
            out.extend(std::iter::repeat_n(b' ', open));
            i += open;
            while i < b.len() && !b[i..].starts_with(&end) {
                out.push(blank(b[i]));
                i += 1;
            }
            out.extend(std::iter::repeat_n(b' ', end.len().min(b.len() - i)));
            i += end.len();
        } else if b[i] == b'"' {
            out.push(b' ');
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    out.push(b' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
            out.push(b' ');
            i += 1;
        } else if b[i] == b'\'' && is_char_literal(&b[i..]) {
            let len = char_literal_len(&b[i..]);
            out.extend(std::iter::repeat_n(b' ', len));
            i += len;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out[..out.len().min(b.len())]).into_owned()
}

/// `'x'`, `'\n'`, `'\u{..}'` (not a lifetime such as `'a`).
fn is_char_literal(b: &[u8]) -> bool {
    char_literal_len(b) > 0
}

fn char_literal_len(b: &[u8]) -> usize {
    if b.len() >= 3 && b[1] == b'\\' {
        return b[2..].iter().position(|&c| c == b'\'').map_or(0, |p| p + 3);
    }
    // One character, possibly several UTF-8 bytes.
    let width = match b.get(1) {
        Some(&c) if c < 0x80 => 1,
        Some(&c) if c >= 0xf0 => 4,
        Some(&c) if c >= 0xe0 => 3,
        Some(_) => 2,
        None => return 0,
    };
    if b.get(1 + width) == Some(&b'\'') {
        width + 2
    } else {
        0
    }
}

/// An import that breaks a rule: where, what, why.
#[derive(Debug)]
struct Finding {
    file: String,
    line: usize,
    path: String,
    why: String,
}

/// Every path a file names, resolved to an absolute module path, with its line.
fn paths_in(file_module: &[String], code: &str) -> Vec<(usize, Vec<String>, String)> {
    let mut found = Vec::new();
    // Inline modules (`mod tests {`, `pub mod requirements {`): `super::` inside one starts
    // from it. A stack of (module name, brace depth at which it opened).
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let bytes = code.as_bytes();
    let mut line = 1;
    let mut i = 0;
    let is_ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    while i < bytes.len() {
        let c = bytes[i];
        match c {
            b'\n' => line += 1,
            b'{' => depth += 1,
            b'}' => {
                depth = depth.saturating_sub(1);
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
            }
            _ => {}
        }
        let at_word = i == 0 || !is_ident(bytes[i - 1]);
        if at_word && code[i..].starts_with("mod ") {
            let rest = &code[i + 4..];
            let name: String = rest
                .trim_start()
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            let after = rest.trim_start()[name.len()..].trim_start();
            if !name.is_empty() && after.starts_with('{') {
                inline.push((name, depth));
            }
        }
        if at_word && (code[i..].starts_with("crate::") || code[i..].starts_with("super::")) {
            let text: String = code[i..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            let segments: Vec<&str> = text.split("::").filter(|s| !s.is_empty()).collect();
            let mut absolute: Vec<String> = if segments[0] == "crate" {
                Vec::new()
            } else {
                let mut here: Vec<String> = file_module.to_vec();
                here.extend(inline.iter().map(|(n, _)| n.clone()));
                here
            };
            let mut rest = &segments[..];
            if rest[0] == "crate" {
                rest = &rest[1..];
            }
            while rest.first() == Some(&"super") {
                absolute.pop();
                rest = &rest[1..];
            }
            absolute.extend(rest.iter().map(|s| s.to_string()));
            found.push((line, absolute, text.clone()));
            i += text.len();
            continue;
        }
        i += 1;
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("a readable folder") {
        let path = entry.expect("an entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The rooms of the library's files, and what breaks the rules in them.
fn check(src: &Path) -> (BTreeMap<String, usize>, Vec<Finding>) {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.sort();
    let mut rooms = BTreeMap::new();
    let mut findings = Vec::new();
    for file in files {
        let relative = file.strip_prefix(src).expect("under src").to_path_buf();
        if relative.starts_with("bin") {
            continue; // the command line: a crate of its own, on top of everything
        }
        let name = format!("src/{}", relative.display());
        let module = module_of(&relative);
        let source = std::fs::read_to_string(&file).expect("a readable file");
        let code = code_only(&source);
        let Some(room) = room_of(&module) else {
            // The crate root and the layers' mod.rs: module declarations and re-exports.
            continue;
        };
        let Some(floor) = floor_of(&room) else {
            findings.push(Finding {
                file: name,
                line: 1,
                path: room.clone(),
                why: format!("the room {room} stands on no floor: add it to FLOORS"),
            });
            continue;
        };
        *rooms.entry(room.clone()).or_default() += 1;
        for (line, absolute, text) in paths_in(&module, &code) {
            let Some(target) = room_of(&absolute) else {
                continue; // `super::*` in a layer's own module, say
            };
            if target == room {
                continue;
            }
            let first = absolute.first().map(String::as_str).unwrap_or_default();
            let is_layer = ["vk", "error"].contains(&first) || SPLIT_LAYERS.contains(&first);
            let why = if !is_layer {
                format!(
                    "reaches the crate root's re-export `{first}`: name the module that owns it"
                )
            } else {
                match floor_of(&target) {
                    None => format!("reaches {target}, which stands on no floor"),
                    Some(f) if f > floor => {
                        format!("reaches up from {room} (floor {floor}) to {target} (floor {f})")
                    }
                    Some(f) if f == floor => format!(
                        "reaches sideways from {room} to {target}, on the same floor {f}: one \
                         of them must stand lower"
                    ),
                    Some(_) => continue,
                }
            };
            findings.push(Finding {
                file: name.clone(),
                line,
                path: text,
                why,
            });
        }
    }
    (rooms, findings)
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn no_module_imports_one_above_it() {
    let (rooms, findings) = check(&src());
    assert!(
        rooms.len() > 20,
        "the walk found the rooms of src/: {rooms:?}"
    );
    for floor in FLOORS {
        for room in *floor {
            assert!(
                rooms.contains_key(*room),
                "FLOORS names {room}, which has no file under src/"
            );
        }
    }
    let report: Vec<String> = findings
        .iter()
        .map(|f| format!("{}:{}: `{}` {}", f.file, f.line, f.path, f.why))
        .collect();
    assert!(
        report.is_empty(),
        "imports against the layers:\n{}",
        report.join("\n")
    );
}

#[test]
fn the_check_sees_an_upward_import() {
    // A scratch copy of one file of each kind, with one import too many.
    let dir = tempfile::tempdir().expect("a scratch folder");
    let write = |path: &str, text: &str| {
        let p = dir.path().join(path);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    };
    write(
        "core/params.rs",
        "use crate::core::color::Srgb8;\n// crate::host::headless in a comment\nconst S: &str = \"crate::tools::batch\";\n",
    );
    write(
        "core/renderer/mod.rs",
        "use super::super::host::output;\nmod tests {\n    use super::*;\n}\n",
    );
    write("error.rs", "use crate::CrystalParams;\n");
    write(
        "core/options.rs",
        "pub mod requirements {\n    use super::RenderMode;\n}\nuse crate::core::renderer::Frame;\n",
    );
    let (_, findings) = check(dir.path());
    let lines: Vec<(String, usize)> = findings.iter().map(|f| (f.file.clone(), f.line)).collect();
    assert_eq!(
        lines,
        [
            ("src/core/options.rs".to_string(), 4),
            ("src/core/renderer/mod.rs".to_string(), 1),
            ("src/error.rs".to_string(), 1),
        ],
        "{findings:#?}"
    );
}

#[test]
fn unsafe_code_lives_under_vk() {
    let lib = std::fs::read_to_string(src().join("lib.rs")).unwrap();
    assert!(
        lib.contains("#![deny(unsafe_code)]"),
        "lib.rs denies unsafe code"
    );
    let bin = std::fs::read_to_string(src().join("bin/vkcrystal/main.rs")).unwrap();
    assert!(
        bin.contains("#![forbid(unsafe_code)]"),
        "the command line forbids unsafe code"
    );
    // Where the lint is allowed: the `vk` module, and the renderer's `unsafe fn`s, each a
    // contract its caller holds.
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let mut allowed = Vec::new();
    for file in files {
        let relative = file.strip_prefix(src()).unwrap().to_path_buf();
        let source = std::fs::read_to_string(&file).unwrap();
        let lines: Vec<&str> = source.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            if !line.contains("allow(unsafe_code)") {
                continue;
            }
            let next = lines.get(i + 1).map(|l| l.trim()).unwrap_or_default();
            let place = format!("src/{}:{}", relative.display(), i + 1);
            let ok = (relative == Path::new("lib.rs") && next == "pub mod vk;")
                || (relative.starts_with("core/renderer") && next.starts_with("pub unsafe fn "));
            assert!(
                ok,
                "{place}: unsafe code is allowed only on `mod vk` and on the renderer's \
                 `pub unsafe fn`s (next line: {next})"
            );
            allowed.push(place);
        }
    }
    assert!(allowed.len() >= 2, "{allowed:?}");
}
