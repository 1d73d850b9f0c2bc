//! The layout holds in every crate of the repository: no import circles between its modules
//! (each crate's top-level modules, and the files of every folder), no function outside tests
//! longer than a reader can hold, and no file, before its tests, longer than a reader can find
//! their way in.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Longest function body outside tests, in lines (signature to closing brace).
const MAX_FUNCTION_LINES: usize = 120;

/// Longest file before its tests, in lines, but those [`LONG_FILES`] names.
const MAX_FILE_LINES: usize = 600;

/// The files allowed past [`MAX_FILE_LINES`], each with the reason.
const LONG_FILES: &[(&str, &str)] = &[];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_owned()
}

/// The repository: the workspace and the Python package's crate beside it.
fn repo() -> PathBuf {
    root().parent().unwrap().to_owned()
}

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut dirs = vec![dir.to_owned()];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// A file's text before its inline test module (`#[cfg(test)] mod name { … }`); a test module
/// declared from another file (`#[cfg(test)] mod tests;`) cuts nothing, the code after it is
/// the file's.
fn before_tests(text: &str) -> &str {
    test_mods(text)
        .find(|&(_, _, inline)| inline)
        .map_or(text, |(at, _, _)| &text[..at])
}

/// Each test module `text` declares (`#[cfg(test)]`, then `mod name` or `pub(crate) mod
/// name`): where its attribute starts, its name, and whether it is inline (`{ … }`) rather than
/// a file of its own (`;`).
fn test_mods(text: &str) -> impl Iterator<Item = (usize, String, bool)> + '_ {
    text.match_indices("#[cfg(test)]").filter_map(|(at, attr)| {
        let rest = text[at + attr.len()..].trim_start();
        let rest = rest.strip_prefix("pub(crate) ").unwrap_or(rest);
        let decl = rest.strip_prefix("mod ")?;
        let name = first_segment(decl);
        match decl[name.len()..].trim_start().chars().next() {
            Some('{') => Some((at, name, true)),
            Some(';') => Some((at, name, false)),
            _ => None,
        }
    })
}

/// A file's code: its tests and its comments (doc links are not imports) left out.
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    before_tests(&text)
        .lines()
        .map(|l| l.split("//").next().unwrap_or_default())
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first path segments `text` names after `prefix::`, as in `prefix::a::b` and in
/// `prefix::{a, b::c}`.
fn named_after(text: &str, prefix: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    let head = format!("{prefix}::");
    let mut rest = text;
    while let Some(i) = rest.find(&head) {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + head.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 0;
            let mut item = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        names.insert(first_segment(&item));
                        item.clear();
                    }
                    _ if depth == 0 => item.push(c),
                    _ => {}
                }
            }
            names.insert(first_segment(&item));
        } else {
            names.insert(first_segment(rest));
        }
    }
    names.remove("");
    names
}

fn first_segment(text: &str) -> String {
    text.trim()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// The modules of `dir` (its files and folders, but `skip`), each with the files it is made
/// of.
fn modules(dir: &Path, skip: &[&str]) -> BTreeMap<String, Vec<PathBuf>> {
    let mut modules = BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if skip.contains(&name.as_str()) {
            continue;
        }
        let files = if path.is_dir() {
            rust_files(&path)
        } else if path.extension().is_some_and(|e| e == "rs") {
            vec![path]
        } else {
            continue;
        };
        modules.insert(name, files);
    }
    modules
}

/// Which of `modules` each uses, through any of the path `prefixes`.
fn uses(
    modules: &BTreeMap<String, Vec<PathBuf>>,
    prefixes: &[String],
) -> BTreeMap<String, BTreeSet<String>> {
    modules
        .iter()
        .map(|(name, files)| {
            let used = files
                .iter()
                .flat_map(|f| {
                    let text = code(f);
                    prefixes
                        .iter()
                        .flat_map(|p| named_after(&text, p))
                        .collect::<Vec<_>>()
                })
                .filter(|m| m != name && modules.contains_key(m))
                .collect();
            (name.clone(), used)
        })
        .collect()
}

/// A circle among `graph`'s modules, as `a → b → a`, if there is one.
fn circle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<String> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<String> {
        if let Some(i) = path.iter().position(|p| p == node) {
            let mut loop_ = path[i..].to_vec();
            loop_.push(node.to_owned());
            return Some(loop_.join(" → "));
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_owned());
        for next in &graph[node] {
            if let Some(c) = visit(next, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(node.to_owned());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|n| visit(n, graph, &mut Vec::new(), &mut done))
}

/// Every crate of the repository (each folder beside the master with a Cargo.toml and a src,
/// the Python package's included, and cosim inside the master): its source folder and the
/// paths its own modules are named by (the master's integration tests name it `master::`).
fn crates() -> Vec<(PathBuf, Vec<String>)> {
    let repo = repo();
    let mut crates: Vec<(PathBuf, Vec<String>)> = std::fs::read_dir(&repo)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|d| d.join("Cargo.toml").is_file() && d.join("src").is_dir())
        .map(|d| {
            let mut prefixes = vec!["crate".to_owned()];
            if d.file_name().is_some_and(|n| n == "master") {
                prefixes.push("master".to_owned());
            }
            (d.join("src"), prefixes)
        })
        .collect();
    crates.push((root().join("cosim/src"), vec!["crate".to_owned()]));
    crates.sort();
    assert!(crates.len() >= 16, "the crates were not found: {crates:?}");
    crates
}

#[test]
fn no_import_circles() {
    let mut circles = Vec::new();
    for (src, prefixes) in &crates() {
        let top = modules(src, &["lib", "main"]);
        if let Some(c) = circle(&uses(&top, prefixes)) {
            circles.push(format!("{}: {c}", src.display()));
        }
        // Inside each folder, between its files (its mod.rs is the folder's face, and uses
        // them all).
        for file in rust_files(src) {
            let dir = file.parent().unwrap();
            if file.file_name().unwrap() != "mod.rs" {
                continue;
            }
            let path = dir
                .strip_prefix(src)
                .unwrap()
                .to_string_lossy()
                .replace('/', "::");
            let mut inner: Vec<String> = vec!["super".into()];
            inner.extend(prefixes.iter().map(|p| format!("{p}::{path}")));
            if let Some(c) = circle(&uses(&modules(dir, &["mod"]), &inner)) {
                circles.push(format!("{}: {c}", dir.display()));
            }
        }
    }
    assert!(
        circles.is_empty(),
        "import circles:\n{}",
        circles.join("\n")
    );
}

/// Each function's name and length in lines in `text` (outside its tests).
fn functions(text: &str) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut found = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let indent = &line[..line.len() - trimmed.len()];
        let Some(after) = ["pub fn ", "pub(crate) fn ", "pub(super) fn ", "fn "]
            .iter()
            .find_map(|p| trimmed.strip_prefix(p))
        else {
            continue;
        };
        if line.trim_end().ends_with(';') {
            continue;
        }
        let name = first_segment(after);
        let end = lines[i..]
            .iter()
            .position(|l| *l == format!("{indent}}}"))
            .map_or(1, |n| n + 1);
        found.push((name, end));
    }
    found
}

/// Every Rust file of every crate.
fn all_files() -> Vec<PathBuf> {
    crates()
        .iter()
        .flat_map(|(src, _)| rust_files(src))
        .collect()
}

/// The files that are test modules: each a `mod name;` under `#[cfg(test)]` in its parent.
fn test_modules(files: &[PathBuf]) -> BTreeSet<PathBuf> {
    let mut tests = BTreeSet::new();
    for file in files {
        let text = std::fs::read_to_string(file).unwrap();
        let dir = match file.file_stem().unwrap().to_str().unwrap() {
            "mod" | "lib" | "main" => file.parent().unwrap().to_owned(),
            stem => file.parent().unwrap().join(stem),
        };
        for (_, name, _) in test_mods(&text).filter(|&(_, _, inline)| !inline) {
            tests.insert(dir.join(format!("{name}.rs")));
        }
    }
    tests
}

/// Each file's text before its tests, and its path from the repository's root, but the files
/// that are test modules.
fn non_test_files() -> Vec<(String, String)> {
    let files = all_files();
    let tests = test_modules(&files);
    files
        .into_iter()
        .filter(|f| !tests.contains(f))
        .map(|file| {
            let rel = file
                .strip_prefix(repo())
                .unwrap()
                .to_string_lossy()
                .into_owned();
            let text = std::fs::read_to_string(&file).unwrap();
            (rel, before_tests(&text).to_owned())
        })
        .collect()
}

#[test]
fn functions_stay_short() {
    let mut long = Vec::new();
    for (rel, text) in non_test_files() {
        for (name, lines) in functions(&text) {
            if lines > MAX_FUNCTION_LINES {
                long.push(format!(
                    "{rel}: fn {name} is {lines} lines (at most {MAX_FUNCTION_LINES})"
                ));
            }
        }
    }
    assert!(long.is_empty(), "functions too long:\n{}", long.join("\n"));
}

#[test]
fn files_stay_short() {
    let mut long = Vec::new();
    for (rel, text) in non_test_files() {
        let lines = text.lines().count();
        if lines > MAX_FILE_LINES && !LONG_FILES.iter().any(|(f, _)| *f == rel) {
            long.push(format!(
                "{rel} is {lines} lines before its tests (at most {MAX_FILE_LINES})"
            ));
        }
    }
    assert!(long.is_empty(), "files too long:\n{}", long.join("\n"));
}

#[test]
fn the_checks_find_what_they_look_for() {
    let declared = "fn a() {}\n#[cfg(test)]\nmod tests;\nfn b() {}\n";
    assert_eq!(before_tests(declared), declared);
    let inline = "fn a() {}\n#[cfg(test)]\nmod tests {\n    fn t() {}\n}\n";
    assert_eq!(before_tests(inline), "fn a() {}\n");
    let text = "use crate::{run::x, truck};\nfn f() { master::units::mpg(); }";
    let mut found = named_after(text, "crate");
    found.extend(named_after(text, "master"));
    assert_eq!(
        found.into_iter().collect::<Vec<_>>(),
        ["run", "truck", "units"]
    );
    let graph: BTreeMap<String, BTreeSet<String>> = [
        ("a".to_owned(), BTreeSet::from(["b".to_owned()])),
        ("b".to_owned(), BTreeSet::from(["a".to_owned()])),
    ]
    .into();
    assert_eq!(circle(&graph).as_deref(), Some("a → b → a"));
    let files = all_files();
    let tests = test_modules(&files);
    for t in [
        "fmu-driveline/src/model/tests.rs",
        "fmi-export/src/tests.rs",
    ] {
        assert!(tests.contains(&repo().join(t)), "{t} is a test module");
    }
    assert!(!tests.contains(&repo().join("fmu-driveline/src/model/mod.rs")));
    let checked = non_test_files();
    assert!(
        checked.len() > 100 && checked.len() + tests.len() == files.len(),
        "{} files checked, {} test modules, of {}",
        checked.len(),
        tests.len(),
        files.len()
    );
    let f = "fn short() {\n    1\n}\n    pub fn long() {\n\n\n    }\n";
    assert_eq!(
        functions(f),
        [("short".to_owned(), 3), ("long".to_owned(), 4)]
    );
}
