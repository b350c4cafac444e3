//! The size limits the code keeps (ARCHITECTURE.md, "Habits"): every source file at most
//! [`FILE_LINES`] lines and every function at most [`FN_LINES`], counted from its `fn` line to
//! its closing brace. The functions still above the limit are listed in [`LONGER`] with their
//! length now: one that grows fails, one that has been brought under the limit must leave the
//! list, and no other may pass it.

use std::path::{Path, PathBuf};

/// The most lines a source file may have (a table of data included).
const FILE_LINES: usize = 600;
/// The most lines a function may have.
const FN_LINES: usize = 80;
/// The functions above [`FN_LINES`] today, with their length: `(file under src/, name, lines)`.
const LONGER: &[(&str, &str, usize)] = &[];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("src/ is readable").flatten() {
        let p = e.path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The line without its comment and with its string and character literals emptied, so that
/// braces inside them are not counted (a string that spans lines is rare in this code and
/// would only make a count longer, never hide a long function).
fn code_of(line: &str) -> String {
    let mut out = String::new();
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => break,
            '"' => {
                while let Some(d) = chars.next() {
                    match d {
                        '\\' => {
                            chars.next();
                        }
                        '"' => break,
                        _ => {}
                    }
                }
            }
            '\'' => {
                // A char literal ('{', '\n') or a lifetime ('a): skip a literal only.
                let rest: String = chars.clone().take(3).collect();
                if rest.starts_with('\\') {
                    chars.nth(2);
                } else if rest.chars().nth(1) == Some('\'') {
                    chars.nth(1);
                }
            }
            _ => out.push(c),
        }
    }
    out
}

/// The name of the function a line declares, if it does (`fn name` after optional `pub`,
/// `pub(...)`, `const`, `unsafe`).
fn declared_fn(line: &str) -> Option<&str> {
    let mut rest = line.trim_start();
    for prefix in ["pub(crate) ", "pub(super) ", "pub ", "const ", "unsafe "] {
        if let Some(r) = rest.strip_prefix(prefix) {
            rest = r;
        }
    }
    let rest = rest.strip_prefix("fn ")?;
    let end = rest.find(|c: char| !(c.is_alphanumeric() || c == '_'))?;
    Some(&rest[..end])
}

/// `(name, first line, lines)` of every function with a body in `text`.
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(name) = declared_fn(line) else { continue };
        let (mut depth, mut started) = (0i64, false);
        for (j, l) in lines.iter().enumerate().skip(i) {
            let code = code_of(l);
            if !started && code.contains(';') && !code.contains('{') {
                break; // a declaration without a body (a trait's)
            }
            for c in code.chars() {
                match c {
                    '{' => {
                        depth += 1;
                        started = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if started && depth == 0 {
                out.push((name.to_string(), i + 1, j - i + 1));
                break;
            }
        }
    }
    out
}

#[test]
fn files_and_functions_keep_their_size_limits() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&root, &mut files);
    files.sort();
    let mut problems = Vec::new();
    let mut seen = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&root).unwrap_or(f).to_string_lossy().replace('\\', "/");
        let text = std::fs::read_to_string(f).expect("readable source");
        let n = text.lines().count();
        if n > FILE_LINES {
            problems.push(format!("src/{rel}: {n} lines, the limit is {FILE_LINES}"));
        }
        for (name, at, len) in functions(&text) {
            let listed = LONGER.iter().find(|(file, fname, _)| *file == rel && *fname == name);
            match listed {
                Some(&(_, _, max)) => {
                    seen.push((rel.clone(), name.clone()));
                    if len > max {
                        problems.push(format!("src/{rel}:{at}: `{name}` grew to {len} lines (listed at {max})"));
                    } else if len <= FN_LINES {
                        problems.push(format!(
                            "src/{rel}:{at}: `{name}` is {len} lines now, within the limit: take it off LONGER"
                        ));
                    }
                }
                None if len > FN_LINES => {
                    problems.push(format!("src/{rel}:{at}: `{name}` is {len} lines, the limit is {FN_LINES}"))
                }
                None => {}
            }
        }
    }
    for (file, name, _) in LONGER {
        if !seen.iter().any(|(f, n)| f == file && n == name) {
            problems.push(format!("LONGER lists src/{file} `{name}`, which is not there"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The top-level modules of the crate and which others each one's code names (`crate::X`,
/// comments left out).
fn module_graph(root: &Path) -> std::collections::BTreeMap<String, std::collections::BTreeSet<String>> {
    let mut files = Vec::new();
    sources(root, &mut files);
    let top = |p: &Path| {
        let rel = p.strip_prefix(root).unwrap_or(p);
        let first = rel.components().next().map(|c| c.as_os_str().to_string_lossy().to_string());
        first.map(|f| f.trim_end_matches(".rs").to_string()).unwrap_or_default()
    };
    let modules: std::collections::BTreeSet<String> =
        files.iter().map(|f| top(f)).filter(|m| !matches!(m.as_str(), "lib" | "main" | "layout_tests")).collect();
    let mut graph = std::collections::BTreeMap::new();
    for f in &files {
        let from = top(f);
        if !modules.contains(&from) {
            continue;
        }
        let text = std::fs::read_to_string(f).expect("readable source");
        let entry: &mut std::collections::BTreeSet<String> = graph.entry(from.clone()).or_default();
        for line in text.lines() {
            let code = code_of(line);
            for (k, _) in code.match_indices("crate::") {
                let name: String =
                    code[k + 7..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                if name != from && modules.contains(&name) {
                    entry.insert(name);
                }
            }
        }
    }
    graph
}

#[test]
fn the_top_level_modules_import_each_other_without_a_cycle() {
    let graph = module_graph(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    assert!(graph.contains_key("sim") && graph.contains_key("run"), "{graph:?}");
    // Depth-first search from each module for a path back to itself.
    for start in graph.keys() {
        let mut stack: Vec<(String, Vec<String>)> = vec![(start.clone(), vec![start.clone()])];
        let mut seen = std::collections::BTreeSet::new();
        while let Some((m, path)) = stack.pop() {
            for next in graph.get(&m).into_iter().flatten() {
                assert!(next != start, "a cycle: {} -> {next}", path.join(" -> "));
                if seen.insert(next.clone()) {
                    let mut p = path.clone();
                    p.push(next.clone());
                    stack.push((next.clone(), p));
                }
            }
        }
    }
    // The solver imports nothing of the crate but the numerics leaf.
    let sim: Vec<&String> = graph["sim"].iter().collect();
    assert_eq!(sim, vec!["numerics"], "sim imports {sim:?}");
}

#[test]
fn the_counter_finds_a_function_and_skips_braces_in_strings_and_comments() {
    let text = "fn a() {\n    let s = \"{\"; // }\n    let c = '{';\n}\nfn b(x: &'static str);\npub(crate) fn c() {}\n";
    let found = functions(text);
    assert_eq!(found, vec![("a".to_string(), 1, 4), ("c".to_string(), 6, 1)]);
}
