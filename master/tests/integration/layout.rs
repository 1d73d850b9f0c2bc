//! The layout holds: no import circles between the modules of the master and of cosim (each
//! crate's top-level modules, and the files of every folder), and no function outside tests
//! longer than a reader can hold.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Longest function body outside tests, in lines (signature to closing brace).
const MAX_FUNCTION_LINES: usize = 120;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_owned()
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

/// A file's code: its tests and its comments (doc links are not imports) left out.
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.split("#[cfg(test)]").next().unwrap_or_default();
    text.lines()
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

#[test]
fn no_import_circles() {
    let mut circles = Vec::new();
    let crates = [
        (
            root().join("src"),
            vec!["crate".to_owned(), "master".to_owned()],
        ),
        (root().join("cosim/src"), vec!["crate".to_owned()]),
    ]
    .into_iter()
    // Every other crate of the workspace, held to the same rule (issue 44).
    .chain(
        [
            "fmi-export",
            "fmu-engine",
            "fmu-driveline",
            "fmu-vehicle",
            "fmu-motor",
            "fmu-battery",
            "fmu-li-ion",
            "fmu-controller",
            "lookup",
            "ode",
            "modelDescription",
            "dp",
            "xtask",
        ]
        .iter()
        .map(|c| {
            (
                root().join("..").join(c).join("src"),
                vec!["crate".to_owned()],
            )
        }),
    )
    .collect::<Vec<_>>();
    for (src, prefixes) in &crates {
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

#[test]
fn functions_stay_short() {
    let mut long = Vec::new();
    for src in [root().join("src"), root().join("cosim/src")] {
        for file in rust_files(&src) {
            let rel = file
                .strip_prefix(&src)
                .unwrap()
                .to_string_lossy()
                .into_owned();
            let text = std::fs::read_to_string(&file).unwrap();
            let text = text.split("#[cfg(test)]").next().unwrap_or_default();
            for (name, lines) in functions(text) {
                if lines > MAX_FUNCTION_LINES {
                    long.push(format!(
                        "{rel}: fn {name} is {lines} lines (at most {MAX_FUNCTION_LINES})"
                    ));
                }
            }
        }
    }
    assert!(long.is_empty(), "functions too long:\n{}", long.join("\n"));
}

#[test]
fn the_checks_find_what_they_look_for() {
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
    let f = "fn short() {\n    1\n}\n    pub fn long() {\n\n\n    }\n";
    assert_eq!(
        functions(f),
        [("short".to_owned(), 3), ("long".to_owned(), 4)]
    );
}
