//! Property tests of the scene loader (issue 13): mutated shipped cases (a value replaced by
//! another type or an extreme number, a line deleted or duplicated, the text cut short) and
//! random TOML-like text never make the loader, the validation or the budget check panic, and
//! every error they give carries its line and column (or is about the file as a whole: a
//! missing table, or no fluid at all, which have no line of their own).

use proptest::prelude::*;
use vrsph::scene::{SceneError, SceneSource};

fn cases() -> Vec<String> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut texts = Vec::new();
    for dir in ["cases", "studies/cases"] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") && p.file_name().is_some_and(|n| n != "README.md") {
                texts.push(std::fs::read_to_string(&p).unwrap());
            }
        }
    }
    texts
}

/// What `vrsph check` does, up to building particles: parse, validate, budget, fluid left.
fn open(text: &str) -> Result<(), SceneError> {
    let src = SceneSource::parse(text, "fuzz.toml")?;
    src.validate()?;
    src.check_budget(2_000_000)?;
    src.check_fluid_left()
}

fn located(e: &SceneError) -> bool {
    e.position.is_some() || e.message.contains("missing field") || e.message.contains("the scene has no fluid")
}

const VALUES: &[&str] = &[
    "0",
    "-1",
    "0.0",
    "-0.0",
    "1e300",
    "-1e300",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "\"x\"",
    "\"\"",
    "true",
    "[]",
    "[1.0]",
    "[[1.0]]",
    "{}",
    "{ a = 1 }",
    "[1.0, 2.0, 3.0]",
    "9999999999999999999",
    "[nan, 0.0]",
    "\"hex_centre\"",
    "2.5",
];

fn mutate(text: &str, line_pick: usize, kind: u8, value: usize, cut: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let k = line_pick % lines.len().max(1);
    match kind % 4 {
        0 => lines
            .iter()
            .enumerate()
            .map(|(i, l)| match (i == k, l.split_once(" = ")) {
                (true, Some((key, _))) => format!("{key} = {}", VALUES[value % VALUES.len()]),
                _ => l.to_string(),
            })
            .collect::<Vec<_>>()
            .join("\n"),
        1 => lines.iter().enumerate().filter(|(i, _)| *i != k).map(|(_, l)| *l).collect::<Vec<_>>().join("\n"),
        2 => lines
            .iter()
            .enumerate()
            .flat_map(|(i, l)| if i == k { vec![*l, *l] } else { vec![*l] })
            .collect::<Vec<_>>()
            .join("\n"),
        _ => {
            let mut end = cut % (text.len() + 1);
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            text[..end].to_string()
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn mutated_cases_never_panic_and_errors_are_located(
        case in 0usize..64, line in 0usize..400, kind in 0u8..4, value in 0usize..64, cut in 0usize..8000,
        again in proptest::option::of((0usize..400, 0u8..4, 0usize..64)),
    ) {
        let texts = cases();
        let mut text = mutate(&texts[case % texts.len()], line, kind, value, cut);
        if let Some((l, k, v)) = again {
            text = mutate(&text, l, k, v, cut);
        }
        if let Err(e) = open(&text) {
            prop_assert!(located(&e), "unlocated error `{e}` for\n{text}");
        }
    }

    #[test]
    fn random_toml_like_text_never_panics(text in "[a-z_.\\[\\]={}\",0-9 \n-]{0,300}") {
        if let Err(e) = open(&text) {
            prop_assert!(located(&e), "unlocated error `{e}` for {text:?}");
        }
    }
}
