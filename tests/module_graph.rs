//! The layering of docs/architecture.md holds: every `crate::` path in `src/` names a module
//! its module may import, by the document's own "Import rules" table, and the command files of
//! `src/cli/` share only the helpers that document lists.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const DOC: &str = "docs/architecture.md";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The markdown table of the document whose first header cell is `header_cell`: first column →
/// the comma-separated names of the second (for the import rules: module → what it may import).
fn table(doc: &str, header_cell: &str) -> BTreeMap<String, BTreeSet<String>> {
    let mut rows = BTreeMap::new();
    let mut inside = false;
    for line in doc.lines() {
        let line = line.trim();
        if !line.starts_with('|') {
            if inside {
                break;
            }
            continue;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        if !inside {
            inside = cells.first() == Some(&header_cell);
            continue;
        }
        if cells[0].starts_with("---") {
            continue;
        }
        let name = cells[0].trim_matches('`').to_string();
        let allowed = cells
            .get(1)
            .map(|c| {
                c.split(',')
                    .map(|m| m.trim().trim_matches('`').to_string())
                    .filter(|m| !m.is_empty())
                    .collect()
            })
            .unwrap_or_default();
        assert!(
            rows.insert(name.clone(), allowed).is_none(),
            "{DOC}: module `{name}` is listed twice in the `{header_cell}` table"
        );
    }
    assert!(
        !rows.is_empty(),
        "{DOC}: no table with a `{header_cell}` column"
    );
    rows
}

/// Source with `//` comments removed (doc links are not imports).
fn code_of(text: &str) -> String {
    text.lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

fn ident_at(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// The first path segment after each `prefix` in `code`: `crate::a::b` gives `a`,
/// `crate::{a::x, b}` gives `a` and `b` (with the line number of the path).
fn imports(code: &str, prefix: &str) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    let mut rest = code;
    let mut offset = 0;
    while let Some(i) = rest.find(prefix) {
        let start = offset + i + prefix.len();
        let line = code[..start].matches('\n').count() + 1;
        let after = &code[start..];
        if let Some(group) = after.strip_prefix('{') {
            let mut depth = 1;
            let mut item = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                if depth == 0 || (depth == 1 && c == ',') {
                    let name = ident_at(item.trim());
                    if !name.is_empty() {
                        out.push((name.to_string(), line));
                    }
                    item.clear();
                    if depth == 0 {
                        break;
                    }
                } else {
                    item.push(c);
                }
            }
        } else {
            let name = ident_at(after);
            if !name.is_empty() {
                out.push((name.to_string(), line));
            }
        }
        rest = &code[start..];
        offset = start;
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The library's top-level modules on disk: `src/NAME.rs` and `src/NAME/`.
fn modules_on_disk(src: &Path) -> BTreeSet<String> {
    std::fs::read_dir(src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter_map(|p| {
            let stem = p.file_stem()?.to_str()?.to_string();
            let is_module = p.is_dir() || p.extension().is_some_and(|e| e == "rs");
            (is_module && !["lib", "main", "cli"].contains(&stem.as_str())).then_some(stem)
        })
        .collect()
}

/// Fails with the cycle when the rules allow one (a layering must be a DAG).
fn check_acyclic(rules: &BTreeMap<String, BTreeSet<String>>) {
    fn visit<'a>(
        m: &'a str,
        rules: &'a BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
    ) {
        if done.contains(m) {
            return;
        }
        if let Some(i) = path.iter().position(|&p| p == m) {
            panic!(
                "{DOC}: the import rules form a cycle: {} -> {m}",
                path[i..].join(" -> ")
            );
        }
        path.push(m);
        for next in rules.get(m).into_iter().flatten() {
            visit(next, rules, path, done);
        }
        path.pop();
        done.insert(m);
    }
    let mut done = BTreeSet::new();
    for m in rules.keys() {
        visit(m, rules, &mut Vec::new(), &mut done);
    }
}

fn read_doc() -> String {
    std::fs::read_to_string(root().join(DOC)).unwrap_or_else(|e| panic!("{DOC}: {e}"))
}

#[test]
fn the_import_rules_are_a_layering_of_the_modules_on_disk() {
    let rules = table(&read_doc(), "module");
    let on_disk = modules_on_disk(&root().join("src"));
    let listed: BTreeSet<String> = rules.keys().cloned().collect();
    assert_eq!(
        listed, on_disk,
        "{DOC}'s import rules must list exactly the library's modules"
    );
    for (m, allowed) in &rules {
        for a in allowed {
            assert!(
                rules.contains_key(a),
                "{DOC}: `{m}` may import `{a}`, which is no module"
            );
        }
    }
    check_acyclic(&rules);
}

#[test]
fn every_crate_import_is_allowed_by_the_architecture_document() {
    let rules = table(&read_doc(), "module");
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut violations = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_str()
            .unwrap();
        let module = first.trim_end_matches(".rs");
        if ["lib", "main", "cli"].contains(&module) {
            continue;
        }
        let allowed = &rules[module];
        let code = code_of(&std::fs::read_to_string(file).unwrap());
        for (name, line) in imports(&code, "crate::") {
            if name != module && !allowed.contains(&name) {
                violations.push(format!(
                    "src/{}:{line}: `{module}` imports `crate::{name}`",
                    rel.display()
                ));
            }
        }
    }
    assert!(
        violations.is_empty(),
        "imports that {DOC} forbids (fix the code, or change the rule there with a reason):\n{}",
        violations.join("\n")
    );
}

#[test]
fn cli_commands_share_only_the_listed_helpers() {
    let helpers: BTreeSet<String> = table(&read_doc(), "cli helper").into_keys().collect();
    let cli = root().join("src/cli");
    let mut files = Vec::new();
    rust_files(&cli, &mut files);
    let commands: BTreeSet<String> = files
        .iter()
        .map(|f| f.file_stem().unwrap().to_str().unwrap().to_string())
        .filter(|s| s != "mod" && !helpers.contains(s))
        .collect();
    for h in &helpers {
        assert!(
            cli.join(format!("{h}.rs")).exists(),
            "{DOC}: cli helper `{h}` is no file in src/cli/"
        );
    }
    let mut violations = Vec::new();
    for file in &files {
        let me = file.file_stem().unwrap().to_str().unwrap();
        if me == "mod" {
            continue;
        }
        let code = code_of(&std::fs::read_to_string(file).unwrap());
        for (name, line) in imports(&code, "super::") {
            if name != me && commands.contains(&name) {
                violations.push(format!("src/cli/{me}.rs:{line}: imports command `{name}`"));
            }
        }
    }
    assert!(
        violations.is_empty(),
        "a command may import only {helpers:?} of src/cli/ ({DOC}):\n{}",
        violations.join("\n")
    );
}

#[test]
fn the_path_reader_sees_grouped_and_nested_imports() {
    let code = "use crate::{genome::{A, B}, rig};\nfn f() { crate::render::x(); }";
    let names: Vec<String> = imports(code, "crate::").into_iter().map(|x| x.0).collect();
    assert_eq!(names, ["genome", "rig", "render"]);
    assert_eq!(imports(code, "crate::")[2].1, 2);
    assert!(imports(&code_of("// see crate::batch"), "crate::").is_empty());
}
