//! The layers of docs/ARCHITECTURE.md, as the imports of `src/` show them: every import points
//! down the table, no two rooms of one layer import each other round a circle, the crate's root
//! re-exports nothing but the prelude and the plants crate, and no source file outgrows one
//! concept.

use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::source_files;

/// Each layer of the library and the layers it may import from (docs/ARCHITECTURE.md).
const LAYERS: &[(&str, &[&str])] = &[
    ("error", &[]),
    ("stats", &[]),
    ("algorithm", &["error"]),
    ("experiment", &["algorithm", "error", "stats"]),
    ("results", &["experiment", "algorithm", "error", "stats"]),
    (
        "figures",
        &["results", "experiment", "algorithm", "error", "stats"],
    ),
    (
        "report",
        &[
            "figures",
            "results",
            "experiment",
            "algorithm",
            "error",
            "stats",
        ],
    ),
    (
        "study",
        &[
            "report",
            "figures",
            "results",
            "experiment",
            "algorithm",
            "error",
            "stats",
        ],
    ),
];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The layer a file of `src/` belongs to: its folder, or its own name at the root.
fn layer_of(path: &Path) -> String {
    let rel = path.strip_prefix(src()).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

/// The layers `text` names as `crate::LAYER`, outside comments and strings is not told apart:
/// doc links count too, so that the docs do not point up either.
fn named_layers(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let name: String = rest
            .chars()
            .take_while(|c| c.is_ascii_lowercase() || *c == '_')
            .collect();
        if !name.is_empty() {
            out.insert(name);
        }
    }
    out
}

#[test]
fn layers_import_only_downward() {
    let mut wrong = Vec::new();
    for path in &source_files(&src()) {
        let layer = layer_of(path);
        // The program uses the public API (`edhdp::…`), and the root declares the layers.
        if layer == "cli" || layer == "main" || layer == "lib" {
            continue;
        }
        let allowed = LAYERS
            .iter()
            .find(|(l, _)| *l == layer)
            .unwrap_or_else(|| panic!("{}: layer {layer} is not in LAYERS", path.display()))
            .1;
        // Test code may reach up (the agent's tests run it under a protocol and a runner arm):
        // only what the library is built from counts.
        if path.file_name().is_some_and(|n| n == "tests.rs") {
            continue;
        }
        let text = std::fs::read_to_string(path).unwrap();
        let code = without_test_items(&text);
        for named in named_layers(&code) {
            if named != layer && !allowed.contains(&named.as_str()) {
                wrong.push(format!("{}: {layer} imports {named}", path.display()));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports against the layers:\n{}",
        wrong.join("\n")
    );
}

/// `text` with its comments, string literals and character literals blanked (every byte a
/// space, line breaks kept): the code alone, at the same offsets.
fn blank_comments_and_strings(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = b.to_vec();
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let blank = |out: &mut Vec<u8>, r: Range<usize>| {
        for o in &mut out[r] {
            if *o != b'\n' {
                *o = b' ';
            }
        }
    };
    let mut i = 0;
    while i < b.len() {
        let start = i;
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if b[i] == b'r'
            && (i == 0 || !ident(b[i - 1]))
            && matches!(b.get(i + 1), Some(b'"' | b'#'))
        {
            let hashes = b[i + 1..].iter().take_while(|&&c| c == b'#').count();
            if b.get(i + 1 + hashes) != Some(&b'"') {
                i += 1;
                continue;
            }
            let close: Vec<u8> = std::iter::once(b'"')
                .chain(std::iter::repeat_n(b'#', hashes))
                .collect();
            i += 2 + hashes;
            while i < b.len() && !b[i..].starts_with(&close) {
                i += 1;
            }
            i = (i + close.len()).min(b.len());
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i = (i + 1).min(b.len());
        } else if b[i] == b'\'' {
            // A character literal ('x', '\n', '\''), else a lifetime ('a), left as code.
            let len = text[i + 1..].chars().next().map_or(0, char::len_utf8);
            if b.get(i + 1) == Some(&b'\\') {
                i += 3;
                while i < b.len() && b[i] != b'\'' {
                    i += 1;
                }
                i = (i + 1).min(b.len());
            } else if b.get(i + 1 + len) == Some(&b'\'') {
                i += len + 2;
            } else {
                i += 1;
                continue;
            }
        } else {
            i += 1;
            continue;
        }
        blank(&mut out, start..i);
    }
    String::from_utf8(out).unwrap()
}

/// Where the `#[cfg(test)]` items of `code` (blanked) lie: each from its attribute to its `;`
/// or the brace that closes it.
fn test_items(code: &str) -> Vec<Range<usize>> {
    let b = code.as_bytes();
    let mut items = Vec::new();
    let mut from = 0;
    while let Some(at) = code[from..].find("#[cfg(test)]") {
        let start = from + at;
        let mut i = start + "#[cfg(test)]".len();
        let mut depth = 0usize;
        while i < b.len() {
            match b[i] {
                b'{' => depth += 1,
                b'}' => {
                    depth -= 1;
                    if depth == 0 {
                        i += 1;
                        break;
                    }
                }
                b';' if depth == 0 => {
                    i += 1;
                    break;
                }
                _ => {}
            }
            i += 1;
        }
        items.push(start..i);
        from = i;
    }
    items
}

/// `text` without its `#[cfg(test)]` items (blanked, comments kept): what the library is built
/// from.
fn without_test_items(text: &str) -> String {
    let mut out = text.as_bytes().to_vec();
    for r in test_items(&blank_comments_and_strings(text)) {
        for o in &mut out[r] {
            if *o != b'\n' {
                *o = b' ';
            }
        }
    }
    String::from_utf8(out).unwrap()
}

/// The paths that `code` (blanked) names from `crate::`, `super::` or `self::`, each with its
/// byte offset, as the segments after that root: `use crate::a::{b::C, d}` gives `a::b::C` and
/// `a::d`.
fn named_paths(code: &str) -> Vec<(usize, String, Vec<String>)> {
    let b = code.as_bytes();
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let word_at = |mut i: usize| {
        let s = i;
        if s >= b.len() || !ident(b[s]) {
            return "";
        }
        while i < b.len() && ident(b[i]) {
            i += 1;
        }
        &code[s..i]
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let root = word_at(i);
        let before = i.checked_sub(1).map(|j| b[j]);
        if root.is_empty() || before.is_some_and(|c| ident(c) || c == b':') {
            i += root.len().max(1);
            continue;
        }
        let offset = i;
        i += root.len();
        if !matches!(root, "crate" | "super" | "self") || !b[i..].starts_with(b"::") {
            continue;
        }
        let mut segments = Vec::new();
        while b[i..].starts_with(b"::") {
            let word = word_at(i + 2);
            if word.is_empty() {
                break;
            }
            segments.push(word.to_string());
            i += 2 + word.len();
        }
        if b[i..].starts_with(b"::{") {
            // One level of a group: the first segment of each entry.
            let mut j = i + 3;
            let mut depth = 1;
            let mut entry_start = true;
            while j < b.len() && depth > 0 {
                match b[j] {
                    b'{' => depth += 1,
                    b'}' => depth -= 1,
                    b',' if depth == 1 => entry_start = true,
                    c if ident(c) && entry_start && depth == 1 => {
                        let word = word_at(j);
                        let mut path = segments.clone();
                        path.push(word.to_string());
                        out.push((offset, root.to_string(), path));
                        entry_start = false;
                        j += word.len();
                        continue;
                    }
                    _ => {}
                }
                j += 1;
            }
            i = j;
        } else {
            out.push((offset, root.to_string(), segments));
        }
    }
    out
}

/// The rooms of one layer's files that import each other round a circle, one line per arrow
/// of each circle with where it is written. A room is what a layer's folder holds: a file
/// (`experiment/config.rs`) or a folder (`algorithm/agent/`), and the layer's own `mod.rs`
/// (a name it re-exports counts as its room's). Imports are the code's paths from `crate::`,
/// `super::` or `self::`, and a layer's `mod.rs` naming a room; comments (doc links too) and
/// test code are not imports. `files` are paths relative to `src/` and their text.
fn circles(files: &[(PathBuf, String)]) -> Vec<String> {
    let parts = |p: &Path| -> Vec<String> {
        p.components()
            .map(|c| {
                c.as_os_str()
                    .to_string_lossy()
                    .trim_end_matches(".rs")
                    .to_string()
            })
            .collect()
    };
    let is_hall = |p: &[String]| p.len() == 2 && p[1] == "mod";
    let mut rooms: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (path, _) in files {
        let p = parts(path);
        if p.len() >= 2 && !is_hall(&p) {
            rooms.entry(p[0].clone()).or_default().insert(p[1].clone());
        }
    }
    // What each layer's `mod.rs` re-exports, and from which room.
    let mut reexported: BTreeMap<(String, String), String> = BTreeMap::new();
    let codes: Vec<String> = files
        .iter()
        .map(|(_, text)| blank_comments_and_strings(&without_test_items(text)))
        .collect();
    for ((path, _), code) in files.iter().zip(&codes) {
        let p = parts(path);
        if !is_hall(&p) {
            continue;
        }
        for statement in code.split(';') {
            let Some((_, used)) = statement.split_once("pub use ") else {
                continue;
            };
            let used = used.trim().trim_start_matches("self::");
            let Some((room, items)) = used.split_once("::") else {
                continue;
            };
            for item in items
                .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                .filter(|w| !w.is_empty())
            {
                reexported.insert((p[0].clone(), item.to_string()), room.to_string());
            }
        }
    }
    let name = |layer: &str, room: &str| {
        if room == "mod" {
            format!("{layer}/mod.rs")
        } else if files.iter().any(|(p, _)| parts(p) == [layer, room]) {
            format!("{layer}/{room}.rs")
        } else {
            format!("{layer}/{room}/")
        }
    };
    // Arrows between rooms of one layer, each with its first witness (file:line).
    let mut arrows: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for ((path, _), code) in files.iter().zip(&codes) {
        let p = parts(path);
        let Some(layer_rooms) = rooms.get(&p[0]) else {
            continue;
        };
        if p.len() < 2 || p.last().is_some_and(|l| l == "tests") {
            continue;
        }
        let layer = &p[0];
        let room = &p[1];
        let mut module: Vec<String> = p.clone();
        if module.last().is_some_and(|l| l == "mod") {
            module.pop();
        }
        let mut targets: Vec<(usize, Vec<String>)> = named_paths(code)
            .into_iter()
            .map(|(offset, root, segments)| {
                let mut absolute = match root.as_str() {
                    "crate" => Vec::new(),
                    "super" => module[..module.len() - 1].to_vec(),
                    _ => module.clone(),
                };
                for s in segments {
                    match s.as_str() {
                        "super" => {
                            absolute.pop();
                        }
                        "self" => {}
                        _ => absolute.push(s),
                    }
                }
                (offset, absolute)
            })
            .collect();
        if is_hall(&p) {
            // The layer's `mod.rs` names its rooms by their own names (`pub use plan::…`).
            for r in layer_rooms {
                let mut from = 0;
                while let Some(at) = code[from..].find(&format!("{r}::")) {
                    let offset = from + at;
                    let before = code[..offset].chars().next_back();
                    if !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                        targets.push((offset, vec![layer.clone(), r.clone()]));
                    }
                    from = offset + r.len();
                }
            }
        }
        for (offset, absolute) in targets {
            if absolute.len() < 2 || absolute[0] != *layer {
                continue;
            }
            let named = &absolute[1];
            let target = if layer_rooms.contains(named) {
                named.clone()
            } else {
                reexported
                    .get(&(layer.clone(), named.clone()))
                    .cloned()
                    .unwrap_or_else(|| "mod".to_string())
            };
            if target == *room {
                continue;
            }
            let line = code[..offset].matches('\n').count() + 1;
            arrows
                .entry(name(layer, room))
                .or_default()
                .entry(name(layer, &target))
                .or_insert_with(|| format!("{}:{line}", path.display()));
        }
    }
    // Tarjan's strongly connected components: each of more than one room is a circle.
    struct Walk<'a> {
        arrows: &'a BTreeMap<String, BTreeMap<String, String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        components: Vec<Vec<&'a str>>,
    }
    impl<'a> Walk<'a> {
        fn visit(&mut self, v: &'a str) {
            let arrows = self.arrows;
            let n = self.index.len();
            self.index.insert(v, n);
            self.low.insert(v, n);
            self.stack.push(v);
            for w in arrows.get(v).into_iter().flat_map(|a| a.keys()) {
                if !self.index.contains_key(w.as_str()) {
                    self.visit(w);
                    let low = self.low[v].min(self.low[w.as_str()]);
                    self.low.insert(v, low);
                } else if self.stack.contains(&w.as_str()) {
                    let low = self.low[v].min(self.index[w.as_str()]);
                    self.low.insert(v, low);
                }
            }
            if self.low[v] == self.index[v] {
                let at = self.stack.iter().rposition(|&s| s == v).unwrap();
                let component = self.stack.split_off(at);
                if component.len() > 1 {
                    self.components.push(component);
                }
            }
        }
    }
    let mut walk = Walk {
        arrows: &arrows,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        components: Vec::new(),
    };
    for v in arrows.keys() {
        if !walk.index.contains_key(v.as_str()) {
            walk.visit(v);
        }
    }
    let mut out = Vec::new();
    for component in &walk.components {
        for a in component {
            for (b, witness) in &arrows[*a] {
                if component.contains(&b.as_str()) {
                    out.push(format!("{a} -> {b} ({witness})"));
                }
            }
        }
    }
    out
}

/// Every file of the library's layers (not the program's), relative to `src/`, and its text.
fn library_files() -> Vec<(PathBuf, String)> {
    source_files(&src())
        .into_iter()
        .filter(|p| !matches!(layer_of(p).as_str(), "cli" | "main" | "lib"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p.strip_prefix(src()).unwrap().to_path_buf(), text)
        })
        .collect()
}

#[test]
fn no_two_rooms_of_a_layer_import_each_other_round_a_circle() {
    let found = circles(&library_files());
    assert!(
        found.is_empty(),
        "rooms of one layer that import each other round a circle:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_circle_check_sees_a_planted_circle() {
    let files = library_files();
    assert!(circles(&files).is_empty());
    let planted = |plants: &[(&str, &str)]| {
        let mut files = files.clone();
        for (file, text) in plants {
            let (_, body) = files
                .iter_mut()
                .find(|(p, _)| p == Path::new(file))
                .unwrap();
            body.push_str(text);
        }
        circles(&files)
    };
    // Every way a room names another: `crate::`, `super::` and a group, a name that the layer's
    // `mod.rs` re-exports, and that `mod.rs` naming a room (`pub use plan::…`) against a room
    // that names it.
    let circles_planted: &[&[(&str, &str)]] = &[
        &[("study/timing.rs", "\nuse crate::study::reproduce;\n")],
        &[
            (
                "study/sweep.rs",
                "\nuse super::{plan::Plan, timing::Timing};\n",
            ),
            (
                "study/timing.rs",
                "\nfn f() { super::sweep::sweep_cells(); }\n",
            ),
        ],
        &[("study/timing.rs", "\nfn f(_: &dyn super::Reporter) {}\n")],
        &[("study/plan.rs", "\nfn f() -> super::Hall { todo!() }\n")],
        &[(
            "algorithm/agent/mod.rs",
            "\nuse crate::algorithm::learner::LEARNERS;\n",
        )],
    ];
    for plants in circles_planted {
        let found = planted(plants);
        assert!(!found.is_empty(), "{plants:?}: no circle seen");
        let file = plants[0].0;
        assert!(found.iter().any(|l| l.contains(file)), "{found:?}");
    }
    // Comments, strings and test code are not imports.
    let not_imports = "\n// use super::reproduce::Reporter;\n/// [`crate::study::reproduce`]\n\
        const S: &str = \"crate::study::reproduce\";\n\
        #[cfg(test)]\nmod t {\n    use crate::study::reproduce::Reporter;\n}\n";
    assert_eq!(
        planted(&[("study/timing.rs", not_imports)]),
        Vec::<String>::new()
    );
}

#[test]
fn the_root_reexports_only_the_prelude_and_the_plants() {
    let lib = std::fs::read_to_string(src().join("lib.rs")).unwrap();
    let (outside, _prelude) = lib.split_once("pub mod prelude").unwrap();
    let reexports: Vec<&str> = outside
        .lines()
        .filter(|l| l.trim_start().starts_with("pub use"))
        .collect();
    assert_eq!(reexports, ["pub use edhdp_plants as plants;"]);
    assert!(
        !lib.contains("mod cli"),
        "the program is not part of the library"
    );
}

#[test]
fn no_source_file_outgrows_one_concept() {
    let mut files = source_files(&src());
    files.extend(source_files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("plants/src"),
    ));
    let long: Vec<String> = files
        .iter()
        .filter_map(|p| {
            let n = std::fs::read_to_string(p).unwrap().lines().count();
            (n > 800).then(|| format!("{}: {n} lines", p.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "files over 800 lines:\n{}",
        long.join("\n")
    );
}

/// The longest a function of `src/` may be, in lines from its `fn` to its closing brace.
const MAX_FUNCTION_LINES: usize = 120;

/// Each function of `text` (blanked) with a body: its name, first line and length in lines.
fn functions(code: &str) -> Vec<(String, usize, usize)> {
    let b = code.as_bytes();
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(at) = code[from..].find("fn ") {
        let start = from + at;
        from = start + 3;
        if start > 0 && ident(b[start - 1]) {
            continue;
        }
        let name: String = code[from..]
            .trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if name.is_empty() {
            continue;
        }
        // The body opens at the first `{` outside the parameters; a `;` first means none.
        let mut i = from;
        let mut parens = 0i32;
        let open = loop {
            match b.get(i) {
                None => break None,
                Some(b'(') => parens += 1,
                Some(b')') => parens -= 1,
                Some(b';') if parens == 0 => break None,
                Some(b'{') if parens == 0 => break Some(i),
                _ => {}
            }
            i += 1;
        };
        let Some(open) = open else { continue };
        let mut depth = 0usize;
        let mut close = open;
        for (j, c) in b.iter().enumerate().skip(open) {
            match c {
                b'{' => depth += 1,
                b'}' => {
                    depth -= 1;
                    if depth == 0 {
                        close = j;
                        break;
                    }
                }
                _ => {}
            }
        }
        let first = code[..start].matches('\n').count() + 1;
        let last = code[..close].matches('\n').count() + 1;
        out.push((name, first, last - first + 1));
    }
    out
}

#[test]
fn no_function_in_src_outgrows_120_lines() {
    let mut long = Vec::new();
    for path in &source_files(&src()) {
        let code = blank_comments_and_strings(&std::fs::read_to_string(path).unwrap());
        for (name, line, lines) in functions(&code) {
            if lines > MAX_FUNCTION_LINES {
                long.push(format!(
                    "{}:{line}: fn {name}, {lines} lines",
                    path.display()
                ));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_length_check_counts_a_function_from_fn_to_its_brace() {
    let code = blank_comments_and_strings(
        "trait T {\n    fn f(&self);\n}\nfn g(x: u8) -> u8 {\n    // }\n    let s = \"}\";\n    x\n}\n",
    );
    assert_eq!(functions(&code), [("g".to_string(), 4, 5)]);
}
