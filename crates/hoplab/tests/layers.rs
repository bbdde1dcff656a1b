//! The library's layers point one way (docs/architecture.md): hybrid <- ground <- models <-
//! controllers <- analysis <- study, scenario <- report. No non-test code of a layer names a
//! layer above it (issue 33: the deadbeat controller reached up into `analysis` for the apex
//! map; the map and its Jacobians are the models' now).

const LAYERS: [(&str, &[&str]); 6] = [
    ("hybrid", &["ground", "models", "controllers", "analysis", "study", "scenario", "report"]),
    ("ground", &["models", "controllers", "analysis", "study", "scenario", "report"]),
    ("models", &["controllers", "analysis", "study", "scenario", "report"]),
    ("controllers", &["analysis", "study", "scenario", "report"]),
    ("analysis", &["study", "scenario", "report"]),
    ("study", &["report"]),
];

fn sources(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// A file's code before its test module (files that are test modules have none).
fn non_test_code(path: &std::path::Path) -> String {
    if path.file_name().is_some_and(|n| n == "tests.rs") {
        return String::new();
    }
    let text = std::fs::read_to_string(path).unwrap();
    let end = text.find("#[cfg(test)]").unwrap_or(text.len());
    text[..end].lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

#[test]
fn no_layer_names_a_layer_above_it() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut found = Vec::new();
    let mut checked = 0;
    for (layer, above) in LAYERS {
        let mut files = Vec::new();
        sources(&src.join(layer), &mut files);
        let single = src.join(format!("{layer}.rs"));
        if single.exists() {
            files.push(single);
        }
        assert!(!files.is_empty(), "layer {layer} has no files");
        for f in files {
            let code = non_test_code(&f);
            checked += 1;
            for up in above {
                for pattern in [format!("crate::{up}::"), format!("crate::{up};"), format!("crate::{up}::{{")] {
                    if code.contains(&pattern) {
                        found.push(format!("{}: {pattern}", f.strip_prefix(&src).unwrap().display()));
                    }
                }
            }
        }
    }
    assert!(checked > 60, "{checked} files");
    assert!(found.is_empty(), "arrows up:\n{}", found.join("\n"));
}
