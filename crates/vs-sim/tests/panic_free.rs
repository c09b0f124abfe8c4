//! No panic path in library code (issue 9), checked on the source tree of vs-core, vs-sim and vs-py:
//!
//! - the modules where sizes come from users keep `clippy::indexing_slicing` and
//!   `clippy::arithmetic_side_effects` on (CI's clippy runs with `-D warnings`);
//! - library code (outside `#[cfg(test)] mod` blocks, comments and doc comments) calls no `.unwrap()`,
//!   `.expect(`, `panic!(` or `unreachable!(` but those of [`ALLOWED`], each with its reason;
//! - every `allow` (or `expect`) of those two lints says why in a `reason = "…"`.
//!
//! The scan works on the code with comments and the contents of string and character literals blanked out
//! ([`code_of`]), so a message that mentions `.unwrap()` or a `'}'` does not fool it; its own tests below run
//! it on small sources.

use std::fs;
use std::path::{Path, PathBuf};

/// The lint attribute of the modules where sizes come from users.
const LINTS: &str = "#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]";

/// The modules that carry [`LINTS`] (paths under `crates/`). `pose_estimation/mod.rs` carries it to its
/// submodules.
const LINTED: &[&str] = &[
    "vs-sim/src/simulator.rs",
    "vs-sim/src/robot_loop.rs",
    "vs-sim/src/batch.rs",
    "vs-sim/src/feature_model.rs",
    "vs-sim/src/hand_eye.rs",
    "vs-sim/src/pose_estimation/mod.rs",
    "vs-sim/src/pose_estimation/ransac.rs",
    "vs-sim/src/projection.rs",
    "vs-sim/src/scene.rs",
    "vs-sim/src/camera.rs",
    "vs-sim/src/basis.rs",
    "vs-sim/src/blob.rs",
    "vs-sim/src/photometric_loop.rs",
    "vs-sim/src/rendered_points.rs",
    "vs-sim/src/render/mod.rs",
    "vs-sim/src/render/target.rs",
    "vs-sim/src/render/texture.rs",
    "vs-sim/src/render/sensor.rs",
    "vs-py/src/conv.rs",
    "vs-py/src/features.rs",
    "vs-py/src/sim.rs",
    "vs-py/src/image.rs",
    "vs-py/src/pixel_loop.rs",
    "vs-py/src/robot_loop.rs",
    "vs-py/src/robot.rs",
];

/// The library crates whose `src/` is scanned.
const CRATES: &[&str] = &["vs-core", "vs-sim", "vs-py"];

/// Calls that panic.
const PANICKING: &[&str] = &[".unwrap()", ".expect(", "panic!(", "unreachable!("];

/// Panicking calls allowed in library code: the file (under `crates/`), a fragment of the line that holds the
/// call, and why it cannot fire. None today; an entry that no longer matches anything fails the test.
const ALLOWED: &[Allowed] = &[];

/// An entry of [`ALLOWED`].
struct Allowed {
    file: &'static str,
    fragment: &'static str,
    reason: &'static str,
}

/// The lints whose `allow` must carry a reason.
const REASONED: &[&str] = &["clippy::indexing_slicing", "clippy::arithmetic_side_effects"];

fn crates_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("crates/vs-sim has a parent").to_path_buf()
}

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|x| x == "rs") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// `(path under crates/, text)` of every `.rs` file under `crates/<krate>/<sub>` of the library crates that
/// have a `<sub>` directory.
fn sources(sub: &str) -> Vec<(String, String)> {
    let root = crates_dir();
    CRATES
        .iter()
        .map(|krate| root.join(krate).join(sub))
        .filter(|dir| dir.is_dir())
        .flat_map(|dir| rust_files(&dir))
        .map(|path| {
            let name = path.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/");
            (name, fs::read_to_string(&path).unwrap())
        })
        .collect()
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// `text` with comments (doc comments included) and the contents of string and character literals replaced by
/// spaces: what is left is code, at the same line and column (in `char`s) as in `text`.
fn code_of(text: &str) -> Vec<char> {
    let src: Vec<char> = text.chars().collect();
    let mut out = src.clone();
    let blank = |out: &mut [char], from: usize, to: usize| {
        for c in &mut out[from..to.min(src.len())] {
            if *c != '\n' {
                *c = ' ';
            }
        }
    };
    let at = |i: usize| src.get(i).copied();
    let mut i = 0;
    while i < src.len() {
        let c = src[i];
        let prev_ident = i > 0 && is_ident(src[i - 1]);
        if c == '/' && at(i + 1) == Some('/') {
            let end = src[i..].iter().position(|&c| c == '\n').map_or(src.len(), |p| i + p);
            blank(&mut out, i, end);
            i = end;
        } else if c == '/' && at(i + 1) == Some('*') {
            let (mut depth, mut j) = (0, i);
            while j < src.len() {
                if src[j] == '/' && at(j + 1) == Some('*') {
                    depth += 1;
                    j += 2;
                } else if src[j] == '*' && at(j + 1) == Some('/') {
                    depth -= 1;
                    j += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    j += 1;
                }
            }
            blank(&mut out, i, j);
            i = j;
        } else if c == 'r' && (!prev_ident || (i >= 2 && src[i - 1] == 'b' && !is_ident(src[i - 2]))) && {
            let hashes = src[i + 1..].iter().take_while(|&&c| c == '#').count();
            at(i + 1 + hashes) == Some('"')
        } {
            // A raw string r#"…"#: it ends at a quote followed by as many hashes.
            let hashes = src[i + 1..].iter().take_while(|&&c| c == '#').count();
            let start = i + 2 + hashes;
            let mut j = start;
            while j < src.len() && !(src[j] == '"' && (1..=hashes).all(|k| at(j + k) == Some('#'))) {
                j += 1;
            }
            blank(&mut out, start, j);
            i = j + 1 + hashes;
        } else if c == '"' {
            let mut j = i + 1;
            while j < src.len() && src[j] != '"' {
                j += if src[j] == '\\' { 2 } else { 1 };
            }
            blank(&mut out, i + 1, j);
            i = j + 1;
        } else if c == '\'' && at(i + 1) == Some('\\') {
            // An escaped character: '\n', '\'', '\u{…}'.
            let mut j = i + 3;
            while j < src.len() && src[j] != '\'' {
                j += 1;
            }
            blank(&mut out, i + 1, j);
            i = j + 1;
        } else if c == '\'' && at(i + 2) == Some('\'') {
            blank(&mut out, i + 1, i + 2);
            i += 3;
        } else {
            // Anything else, a lifetime's quote included.
            i += 1;
        }
    }
    out
}

/// Whether a line of code (attributes stripped) declares a module.
fn is_mod(item: &str) -> bool {
    let item = item.strip_prefix("pub").map_or(item, |rest| {
        let rest = rest.trim_start();
        match rest.strip_prefix('(') {
            Some(scoped) => scoped.split_once(')').map_or(rest, |(_, after)| after),
            None => rest,
        }
    });
    item.trim_start().starts_with("mod ")
}

/// The lines of `text` (numbered from 1) that are library code: its code ([`code_of`]) outside
/// `#[cfg(test)] mod … { … }` blocks.
fn library_lines(text: &str) -> Vec<(usize, String)> {
    let code: String = code_of(text).into_iter().collect();
    let mut out = Vec::new();
    let mut depth: i64 = 0;
    // Inside a test module: the depth it closes at, and whether its brace was opened yet.
    let mut test_module: Option<(i64, bool)> = None;
    let mut cfg_test = false;
    for (index, line) in code.lines().enumerate() {
        if test_module.is_none() {
            let mut item = line.trim();
            while let Some(rest) = item.strip_prefix("#[") {
                let Some((attribute, after)) = rest.split_once(']') else { break };
                cfg_test |= attribute.replace(' ', "") == "cfg(test)";
                item = after.trim_start();
            }
            if cfg_test && is_mod(item) {
                assert!(!item.ends_with(';'), "line {}: a #[cfg(test)] file module is not scanned", index + 1);
                test_module = Some((depth, false));
            } else if !item.is_empty() {
                cfg_test = false;
            }
        }
        for c in line.chars() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                _ => {}
            }
            if let Some((closes_at, opened)) = &mut test_module {
                *opened |= depth > *closes_at;
            }
        }
        match test_module {
            Some((closes_at, true)) if depth <= closes_at => {
                test_module = None;
                cfg_test = false;
            }
            Some(_) => {}
            None => out.push((index + 1, line.to_string())),
        }
    }
    out
}

/// `(line, text)` of every panicking call ([`PANICKING`]) in the library code of `text`.
fn panicking_calls(text: &str) -> Vec<(usize, String)> {
    let lines: Vec<&str> = text.lines().collect();
    library_lines(text)
        .into_iter()
        .filter(|(_, code)| PANICKING.iter().any(|p| code.contains(p)))
        .map(|(n, _)| (n, lines[n - 1].trim().to_string()))
        .collect()
}

/// The lines of the `allow(…)` / `expect(…)` attributes of [`REASONED`] lints in `text` that carry no
/// non-empty `reason = "…"`.
fn unreasoned_allows(text: &str) -> Vec<usize> {
    let src: Vec<char> = text.chars().collect();
    let code = code_of(text);
    let line_of = |i: usize| code[..i].iter().filter(|&&c| c == '\n').count() + 1;
    let mut out = Vec::new();
    for start in 0..code.len() {
        let opens = ["allow(", "expect("].iter().find(|word| {
            let word: Vec<char> = word.chars().collect();
            code[start..].starts_with(&word) && (start == 0 || !is_ident(code[start - 1]))
        });
        let Some(word) = opens else { continue };
        // The attribute's parentheses (string contents are blanked: they cannot unbalance them).
        let open = start + word.chars().count() - 1;
        let mut depth = 0;
        let mut close = open;
        for (i, &c) in code.iter().enumerate().skip(open) {
            match c {
                '(' => depth += 1,
                ')' => depth -= 1,
                _ => {}
            }
            if depth == 0 {
                close = i;
                break;
            }
        }
        let args: String = code[open..=close].iter().filter(|c| !c.is_whitespace()).collect();
        if !REASONED.iter().any(|lint| args.contains(lint)) {
            continue;
        }
        let reason = args.find("reason=\"").map(|_| {
            // The reason's text, read from the source at the blanked string's place.
            let spaced: String = code[open..=close].iter().collect();
            let at = spaced.find("reason").unwrap();
            let quote = spaced[at..].find('"').unwrap() + at;
            let first = open + spaced[..=quote].chars().count();
            let end = code[first..].iter().position(|&c| c == '"').map_or(code.len(), |p| first + p);
            src[first..end].iter().collect::<String>()
        });
        if reason.is_none_or(|r| r.trim().is_empty()) {
            out.push(line_of(start));
        }
    }
    out
}

/// Whether `text` carries [`LINTS`] as an inner attribute of its header (before its first item).
fn has_lints(text: &str) -> bool {
    text.lines()
        .map(str::trim)
        .take_while(|l| l.is_empty() || l.starts_with("//") || l.starts_with("#!["))
        .any(|l| l == LINTS)
}

#[test]
fn the_modules_where_sizes_come_from_users_keep_the_lints_on() {
    let root = crates_dir();
    let missing: Vec<&str> = LINTED
        .iter()
        .copied()
        .filter(|file| {
            let text = fs::read_to_string(root.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
            !has_lints(&text)
        })
        .collect();
    assert!(missing.is_empty(), "without `{LINTS}` in their header:\ncrates/{}", missing.join("\ncrates/"));
}

#[test]
fn library_code_calls_no_unwrap_expect_panic_or_unreachable() {
    let mut found = Vec::new();
    let mut used = vec![false; ALLOWED.len()];
    let files = sources("src");
    assert!(files.len() > 30, "only {} library files found under crates/*/src", files.len());
    for (file, text) in files {
        for (line, code) in panicking_calls(&text) {
            match ALLOWED.iter().position(|a| a.file == file && code.contains(a.fragment)) {
                Some(k) => used[k] = true,
                None => found.push(format!("crates/{file}:{line}: {code}")),
            }
        }
    }
    assert!(
        found.is_empty(),
        "panicking calls in library code (rewrite, or allow with a reason):\n{}",
        found.join("\n")
    );
    for (a, used) in ALLOWED.iter().zip(used) {
        assert!(!a.reason.trim().is_empty(), "{}: `{}` is allowed without a reason", a.file, a.fragment);
        assert!(used, "{}: the allowed `{}` is gone; drop its entry", a.file, a.fragment);
    }
}

#[test]
fn every_allow_of_the_panic_lints_says_why() {
    let mut found = Vec::new();
    for sub in ["src", "tests", "benches", "examples"] {
        for (file, text) in sources(sub) {
            found.extend(unreasoned_allows(&text).into_iter().map(|line| format!("crates/{file}:{line}")));
        }
    }
    assert!(found.is_empty(), "allow of {REASONED:?} without `reason = \"…\"`:\n{}", found.join("\n"));
}

// The scan itself, on small sources.

#[test]
fn the_scan_ignores_comments_strings_and_characters() {
    let text = concat!(
        "//! Doc: x.unwrap()\n",
        "/// y.expect(\"m\")\n",
        "fn f() -> &'static str {\n",
        "    /* panic!( /* nested */ unreachable!( */\n",
        "    let _c = '\"'; let _d = '}'; let _e = '\\'';\n",
        "    let _r = r#\"a \" .unwrap() \"#;\n",
        "    \"escaped \\\" .unwrap()\" // trailing .unwrap()\n",
        "}\n",
        "fn g(v: Option<u8>) -> u8 { v.unwrap() }\n",
    );
    assert_eq!(panicking_calls(text), vec![(9, "fn g(v: Option<u8>) -> u8 { v.unwrap() }".to_string())]);
}

#[test]
fn the_scan_skips_test_modules_only() {
    let text = concat!(
        "fn a(v: Option<u8>) { v.unwrap(); }\n",
        "#[cfg(test)]\n",
        "#[allow(dead_code)]\n",
        "mod tests {\n",
        "    fn t() { let _ = '}'; None::<u8>.unwrap(); if true { panic!(\"x\") } }\n",
        "}\n",
        "#[cfg(test)]\n",
        "fn helper() { unreachable!(\"not a module\") }\n",
        "#[cfg(test)] pub(crate) mod more { fn u() { Some(1).expect(\"y\"); } }\n",
        "fn b(v: Option<u8>) { v.expect(\"m\"); }\n",
    );
    let lines: Vec<usize> = panicking_calls(text).into_iter().map(|(n, _)| n).collect();
    assert_eq!(lines, vec![1, 8, 10]);
}

#[test]
fn the_scan_finds_allows_without_a_reason() {
    let text = concat!(
        "#[allow(clippy::indexing_slicing, reason = \"i < N: the loop bound (and a ')' in the reason)\")]\n",
        "fn a() {}\n",
        "#[allow(clippy::indexing_slicing)]\n",
        "fn b() {}\n",
        "#[allow(\n    clippy::arithmetic_side_effects,\n    reason = \"  \"\n)]\n",
        "fn c() {}\n",
        "#[allow(clippy::too_many_arguments)]\n",
        "fn d() { x.expect(\"clippy::indexing_slicing\"); }\n",
        "#![expect(clippy::arithmetic_side_effects)]\n",
        "// #[allow(clippy::indexing_slicing)]\n",
    );
    assert_eq!(unreasoned_allows(text), vec![3, 5, 12]);
}

#[test]
fn the_header_check_wants_the_attribute_before_the_first_item() {
    assert!(has_lints(&format!("//! Doc.\n//! More.\n{LINTS}\n\nuse x;\n")));
    assert!(!has_lints(&format!("//! Doc.\nuse x;\n{LINTS}\n")));
    assert!(!has_lints("//! Doc.\n#![warn(clippy::indexing_slicing)]\nuse x;\n"));
}
