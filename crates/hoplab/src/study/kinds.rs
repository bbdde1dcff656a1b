//! The kind table: every experiment a scenario file, the CLI or Python can name, with the one
//! spelling of its name (`kind = "..."` in a file, `hoplab.run`'s and the manifests' `kind`).
//! Everything else matches on [`Kind`], never on the text.

use crate::params::ParamError;

/// An experiment's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    Drops,
    Hopper,
    Slide,
    Monopod,
    SetpointMap,
    MonteCarlo,
    SimpleMonopod,
    Apex,
    FixedPoint,
    StabilityMap,
    RoughSweep,
    Deadbeat,
    Viability,
    Basins,
    Mfpt,
}

/// Every kind: its name and what it runs (docs/scenarios.md has each one's fields).
pub const KINDS: [(Kind, &str, &str); 15] = [
    (Kind::Drops, "drops", "bodies dropped on compliant ground (paper 1, Figs. 4-7)"),
    (Kind::Hopper, "hopper", "vertical hopping on compliant ground"),
    (Kind::Slide, "slide", "a block on a plane with stick-slip friction (paper 1, eq. 23)"),
    (Kind::Monopod, "monopod", "the Detailed Model over a course of grounds (paper 1, Figs. 10-13)"),
    (Kind::SetpointMap, "setpoint-map", "where each controller keeps the Detailed Model on target"),
    (Kind::MonteCarlo, "monte-carlo", "x-MP-II under sensor noise and model error"),
    (Kind::SimpleMonopod, "simple-monopod", "the Simple Model under Raibert's controller and MP (paper 1, Fig. 2)"),
    (Kind::Apex, "apex", "the apex map applied N times (paper 2, eqs. 28-32)"),
    (Kind::FixedPoint, "fixed-point", "the periodic gaits through an apex (paper 2, eq. 37)"),
    (Kind::StabilityMap, "stability-map", "gaits and stability over an apex grid (paper 2, Figs. 5-7)"),
    (Kind::RoughSweep, "rough-sweep", "open-loop runs on rough terrain (paper 2, Tables 4-6)"),
    (Kind::Deadbeat, "deadbeat", "deadbeat control on rough terrain (paper 2, Table 7)"),
    (Kind::Viability, "viability", "viability kernels over a state x action grid (vibly's definitions)"),
    (Kind::Basins, "basins", "basins of attraction of gaits under their fixed control"),
    (Kind::Mfpt, "mfpt", "the mean first-passage time to a fall on stochastic ground"),
];

impl Kind {
    /// The kind's name, as files, manifests and summaries spell it.
    pub fn name(self) -> &'static str {
        KINDS.iter().find(|k| k.0 == self).map(|k| k.1).unwrap_or("")
    }
    /// Every name, for messages ("give kind = one of ...").
    pub fn names() -> String {
        KINDS.iter().map(|k| k.1).collect::<Vec<_>>().join(", ")
    }
}

impl std::str::FromStr for Kind {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, ParamError> {
        KINDS.iter().find(|k| k.1 == s).map(|k| k.0).ok_or_else(|| {
            ParamError::choice("kind", format!("{s:?} is not a kind: give kind = one of {}", Kind::names()))
        })
    }
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for Kind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_one_name_that_parses_back() {
        let mut names: Vec<&str> = KINDS.iter().map(|k| k.1).collect();
        for (kind, name, what) in KINDS {
            assert_eq!(kind.name(), name);
            assert_eq!(name.parse::<Kind>().unwrap(), kind);
            assert!(!what.is_empty());
        }
        names.sort();
        names.dedup();
        assert_eq!(names.len(), KINDS.len(), "a name is used twice");
        let e = "sweep".parse::<Kind>().unwrap_err();
        assert_eq!(e.field, "kind");
        assert!(e.to_string().contains("rough-sweep"), "{e}");
    }
}
