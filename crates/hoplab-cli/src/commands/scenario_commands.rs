//! Every scenarios/paper2-*.toml is the command line it states: `hoplab run FILE` and the
//! command give the same numbers.

use hoplab::scenario::{Paper2Scenario, Scenario};

/// A scenario's config without the file's own fields (kind, title, description).
fn bare(s: &Paper2Scenario) -> Paper2Scenario {
    let mut s = s.clone();
    match &mut s {
        Paper2Scenario::Apex(c) => (c.kind, c.title, c.description) = (None, None, None),
        Paper2Scenario::FixedPoint(c) => (c.kind, c.title, c.description) = (None, None, None),
        Paper2Scenario::StabilityMap(c) => (c.kind, c.title, c.description) = (None, None, None),
        Paper2Scenario::RoughSweep(c) => (c.kind, c.title, c.description) = (None, None, None),
        Paper2Scenario::Deadbeat(c) => (c.kind, c.title, c.description) = (None, None, None),
    }
    s
}

/// Every scenarios/paper2-*.toml states the command it stands for ("# Same as: hoplab ...");
/// that command line's flags build exactly the scenario's config (defaults included), so that
/// `hoplab run` on the file and the command give the same numbers.
#[test]
fn paper2_scenarios_are_their_documented_commands() {
    use crate::{Cli, Cmd};
    use clap::Parser;
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if !path.file_name().unwrap().to_string_lossy().starts_with("paper2-") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let Scenario::Paper2(s) = Scenario::parse(&text).unwrap() else { panic!("{}", path.display()) };
        let line = text.lines().find_map(|l| l.strip_prefix("# Same as: hoplab ")).expect("a 'Same as' line");
        let words = std::iter::once("hoplab").chain(line.split_whitespace());
        let cli = Cli::try_parse_from(words).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let documented = match cli.command {
            Cmd::Apex(a) => Paper2Scenario::Apex(a.model.config(a.strides)),
            Cmd::FixedPoint(a) => Paper2Scenario::FixedPoint(a.config()),
            Cmd::StabilityMap(a) => Paper2Scenario::StabilityMap(a.config().unwrap()),
            Cmd::RoughSweep(a) => Paper2Scenario::RoughSweep(a.config().unwrap()),
            Cmd::Deadbeat(a) => Paper2Scenario::Deadbeat(a.config().unwrap()),
            _ => panic!("{}: not a paper-2 command", path.display()),
        };
        assert_eq!(bare(&s), documented, "{}", path.display());
        n += 1;
    }
    assert!(n >= 10);
}
