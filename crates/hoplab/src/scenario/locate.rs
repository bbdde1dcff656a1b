//! The line of a scenario file that a checked field comes from, so that a value refused after
//! parsing (`drop[1].ground.k_g = -1: ...`) is reported with its line like a TOML syntax error.
//!
//! Paths are the ones the checks name: dotted keys, `name[i]` for the i-th `[[name]]` table, and a
//! leading `scenario.` for top-level keys. A field not written in the file (a default) is reported
//! at the line of its table; a path that matches nothing gives `None`.

/// One component of a field path: a key, and for arrays of tables the element index.
#[derive(Debug, Clone, PartialEq)]
struct Part {
    key: String,
    index: Option<usize>,
}

fn parts(path: &str) -> Vec<Part> {
    // Top-level keys are named `scenario.x` (and `slide.x` in a slide scenario).
    let path = ["scenario.", "slide."].iter().find_map(|p| path.strip_prefix(p)).unwrap_or(path);
    path.split('.')
        .filter(|s| !s.is_empty())
        .map(|s| match s.split_once('[') {
            Some((k, rest)) => Part { key: k.to_string(), index: rest.trim_end_matches(']').parse().ok() },
            None => Part { key: s.to_string(), index: None },
        })
        .collect()
}

/// The bare key before `=` on a line (quotes and spaces removed), if the line is a key line.
fn key_of(line: &str) -> Option<&str> {
    let (k, _) = line.split_once('=')?;
    let k = k.trim().trim_matches('"').trim_matches('\'');
    (!k.is_empty() && !k.starts_with('[') && !k.starts_with('#')).then_some(k)
}

/// How many leading components of `want` a line matches: its table path, then its (dotted)
/// key, then a key of its inline table. Zero unless the whole table path matches.
fn matched(want: &[Part], table: &[Part], key: Option<&str>, inline: &str) -> usize {
    let same = |w: &Part, p: &Part| w.key == p.key && (w.index.is_none() || w.index == p.index);
    if table.len() > want.len() || !want.iter().zip(table).all(|(w, p)| same(w, p)) {
        return 0;
    }
    let n = table.len();
    let Some(key) = key else { return n };
    let in_inline = |w: &Part| inline.contains(&format!("{} ", w.key)) || inline.contains(&format!("{}=", w.key));
    let mut m = n;
    for k in key.split('.') {
        match want.get(m) {
            Some(w) if w.key == k.trim() => m += 1,
            // A field the checks name without its inline table (`drop[0].mass` for
            // `ball = { mass = ... }`).
            Some(w) if m == n && in_inline(w) => return n + 1,
            _ => return n,
        }
    }
    m + usize::from(want.get(m).is_some_and(in_inline))
}

/// The 1-based line of `path` in `text`: the key's own line, else its table's header.
pub fn line_of(text: &str, path: &str) -> Option<usize> {
    let want = parts(path);
    if want.is_empty() {
        return None;
    }
    let mut table: Vec<Part> = Vec::new();
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    let mut best: Option<(usize, usize)> = None; // (components matched, line)
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        let header = if let Some(h) = line.strip_prefix("[[").and_then(|h| h.split_once("]]")) {
            let name = h.0.trim().to_string();
            let c = counts.entry(name.clone()).or_insert(0);
            let index = *c;
            *c += 1;
            Some(
                name.split('.')
                    .enumerate()
                    .map(|(j, k)| Part {
                        key: k.trim().to_string(),
                        index: (j + 1 == name.split('.').count()).then_some(index),
                    })
                    .collect::<Vec<_>>(),
            )
        } else {
            line.strip_prefix('[')
                .and_then(|h| h.split_once(']'))
                .map(|h| h.0.split('.').map(|k| Part { key: k.trim().to_string(), index: None }).collect())
        };
        let n = match header {
            Some(h) => {
                table = h;
                matched(&want, &table, None, "")
            }
            None => match key_of(line) {
                Some(k) => matched(&want, &table, Some(k), line.split_once('=').map(|x| x.1).unwrap_or("")),
                None => continue,
            },
        };
        if n > 0 && best.is_none_or(|(m, _)| n > m) {
            best = Some((n, i + 1));
        }
    }
    best.map(|(_, l)| l)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "kind = \"drops\"\ntitle = \"t\"\n\n[[drop]]\nheight = 0.5\nball = { mass = 1.0 }\n\
                        ground = { model = \"viscoplastic\", k_g = 8e4 }\n\n[[drop]]\nheight = 0.2\n\n\
                        [solver]\nrtol = 1e-12\n";

    #[test]
    fn fields_are_found_on_their_lines() {
        assert_eq!(line_of(TEXT, "scenario.title"), Some(2));
        assert_eq!(line_of(TEXT, "drop[0].height"), Some(5));
        assert_eq!(line_of(TEXT, "drop[1].height"), Some(10));
        assert_eq!(line_of(TEXT, "drop[0].ground.k_g"), Some(7));
        assert_eq!(line_of(TEXT, "drop[0].mass"), Some(6), "named without its inline table");
        assert_eq!(line_of(TEXT, "solver.rtol"), Some(13));
        // Not written (a default, or a derived name): its table's header.
        assert_eq!(line_of(TEXT, "drop[1].mass"), Some(9));
        assert_eq!(line_of(TEXT, "solver.atol"), Some(12));
        assert_eq!(line_of(TEXT, "nowhere.x"), None);
    }
}
