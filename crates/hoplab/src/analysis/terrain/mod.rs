//! Paper 2, Sect. 5: the terrain sweeps: open-loop robustness on the seven rough terrains
//! (Tables 4-6) and deadbeat control by the inverse flat-ground apex map (Table 7).

pub mod deadbeat;
pub mod rough_terrain;

use crate::models::{FallCode, ModelKind};
use crate::params::ParamError;
use std::collections::BTreeMap;

/// Where an apex height is measured from: the datum z = 0 of the terrain profile (hoplab's
/// default reading of Sect. 5), or the terrain directly below the apex. Used by Table 7's error
/// (eq. 44), the deadbeat controller's state and target, and the robust reading's rest-length
/// rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Height {
    #[default]
    Datum,
    Ground,
}

impl Height {
    /// The apex height at (y, z) above this reference on `terrain`.
    #[inline]
    pub fn above<T: crate::ground::Terrain + ?Sized>(self, terrain: &T, y: f64, z: f64) -> f64 {
        match self {
            Height::Datum => z,
            Height::Ground => z - terrain.height(y),
        }
    }
}

impl std::str::FromStr for Height {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, ParamError> {
        match s.trim() {
            "datum" => Ok(Height::Datum),
            "ground" => Ok(Height::Ground),
            other => Err(ParamError::choice(
                "height",
                format!("{other:?}: apex heights are measured from the `datum` (z = 0) or the `ground` below"),
            )),
        }
    }
}

/// Why a sweep's run did not finish: its cell has no flat-ground gait to run from, or a stride
/// fell. Written as `no_gait` or the fall's code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "String", into = "&'static str")]
pub enum Failure {
    NoGait,
    Fall(FallCode),
}

impl Failure {
    pub fn as_str(self) -> &'static str {
        match self {
            Failure::NoGait => "no_gait",
            Failure::Fall(c) => c.as_str(),
        }
    }
}

impl From<Failure> for &'static str {
    fn from(f: Failure) -> Self {
        f.as_str()
    }
}

impl From<FallCode> for Failure {
    fn from(c: FallCode) -> Self {
        Failure::Fall(c)
    }
}

impl TryFrom<String> for Failure {
    type Error = ParamError;
    fn try_from(s: String) -> Result<Self, ParamError> {
        if s == "no_gait" {
            return Ok(Failure::NoGait);
        }
        FallCode::ALL
            .into_iter()
            .find(|c| c.as_str() == s)
            .map(Failure::Fall)
            .ok_or_else(|| ParamError::choice("failure", format!("{s:?} is not a fall code (nor no_gait)")))
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A sweep's table: one entry per model and terrain. In JSON, an object by model name, then by
/// terrain number, both in text order (`{"md-slip": {"1": ...}, "slip": ...}`).
#[derive(Debug, Clone, PartialEq)]
pub struct Summary<T>(pub BTreeMap<(ModelKind, usize), T>);

impl<T> Default for Summary<T> {
    fn default() -> Self {
        Summary(BTreeMap::new())
    }
}

impl<T> Summary<T> {
    pub fn get(&self, kind: ModelKind, terrain: usize) -> Option<&T> {
        self.0.get(&(kind, terrain))
    }
    pub fn insert(&mut self, kind: ModelKind, terrain: usize, value: T) {
        self.0.insert((kind, terrain), value);
    }
}

impl<T> std::ops::Index<(ModelKind, usize)> for Summary<T> {
    type Output = T;
    fn index(&self, (kind, terrain): (ModelKind, usize)) -> &T {
        &self.0[&(kind, terrain)]
    }
}

impl<T: serde::Serialize> serde::Serialize for Summary<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut nested: BTreeMap<&str, BTreeMap<String, &T>> = BTreeMap::new();
        for ((kind, terrain), v) in &self.0 {
            nested.entry(kind.name()).or_default().insert(terrain.to_string(), v);
        }
        nested.serialize(s)
    }
}
