//! The core library's layers: each top-level module of `src/` may use only the modules of the
//! layers below its own (and its own), so the folders never form a circle and no arrow points up.
//! `docs/architecture.md` draws the same picture.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The layers, bottom first. A module may use its own layer's modules only where listed in
/// [`SIBLINGS`].
const LAYERS: &[&[&str]] = &[
    &["error"],
    &["shipped"],
    &["config"],
    &["world"],
    &["robot"],
    &["belief"],
    &["policy"],
    &["wrt"],
    &["sim"],
    &["model", "probe"],
    &["generate"],
    &["render"],
    &["experiment"],
    &["bench"],
];

/// Uses allowed inside a layer: none, so far.
const SIBLINGS: &[(&str, &str)] = &[];

/// Names the crate root re-exports, and the module they come from.
const ROOT_REEXPORTS: &[(&str, &str)] = &[
    ("Error", "error"),
    ("ErrorKind", "error"),
    ("Result", "error"),
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The top-level modules that `code` names through `crate::`, comments left out.
fn used_modules(code: &str) -> Vec<String> {
    let code: String = code
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let mut used = Vec::new();
    let mut rest = code.as_str();
    while let Some(at) = rest.find("crate::") {
        rest = &rest[at + "crate::".len()..];
        let names: Vec<&str> = if let Some(group) = rest.strip_prefix('{') {
            // `crate::{a::{B, C}, D}`: the first segment of each item at depth 0.
            let (mut depth, mut start, mut items) = (0, 0, Vec::new());
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => {
                        items.push(&group[start..i]);
                        break;
                    }
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        items.push(&group[start..i]);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            items
                .into_iter()
                .map(|item| item.trim().split("::").next().unwrap_or(""))
                .collect()
        } else {
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            vec![&rest[..end]]
        };
        for name in names.into_iter().filter(|n| !n.is_empty()) {
            let module = ROOT_REEXPORTS
                .iter()
                .find(|(n, _)| *n == name)
                .map_or(name, |(_, m)| m);
            used.push(module.to_owned());
        }
    }
    used
}

/// Every use of another top-level module by a file of `src/` (the binaries left out), as
/// (user, used) with the file it is in.
fn edges() -> BTreeMap<(String, String), PathBuf> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut edges = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        if first == "bin" || first == "lib.rs" {
            continue;
        }
        let user = first.trim_end_matches(".rs").to_owned();
        let code = std::fs::read_to_string(&f).unwrap();
        for used in used_modules(&code) {
            if used != user {
                edges
                    .entry((user.clone(), used))
                    .or_insert_with(|| rel.to_owned());
            }
        }
    }
    edges
}

#[test]
fn every_top_level_module_has_a_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let declared: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|l| l.trim_end_matches(';'))
        .collect();
    assert!(declared.len() > 5, "lib.rs declares {declared:?}");
    for m in &declared {
        assert!(layer_of(m).is_some(), "src/{m} is in no layer of LAYERS");
    }
    for layer in LAYERS {
        for m in *layer {
            assert!(
                declared.contains(m),
                "LAYERS names {m}, which lib.rs does not declare"
            );
        }
    }
}

#[test]
fn modules_use_only_the_layers_below_them() {
    let edges = edges();
    assert!(
        !edges.is_empty(),
        "no use of one module by another was found"
    );
    let wrong: Vec<String> = edges
        .iter()
        .filter(|((user, used), _)| {
            let (Some(a), Some(b)) = (layer_of(user), layer_of(used)) else {
                return true;
            };
            b > a || (a == b && !SIBLINGS.contains(&(user.as_str(), used.as_str())))
        })
        .map(|((user, used), file)| format!("{user} uses {used} (src/{})", file.display()))
        .collect();
    assert!(
        wrong.is_empty(),
        "arrows up or across:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_scanner_sees_groups_paths_and_root_reexports() {
    let used = used_modules(
        "use crate::{\n    Error,\n    belief::{Grid, Belief},\n};\n// crate::render in a comment\nlet x = crate::policy::select(1);",
    );
    assert_eq!(used, ["error", "belief", "policy"]);
}
