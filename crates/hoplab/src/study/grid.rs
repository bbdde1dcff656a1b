//! Grids and ranges, validated once for every study: an apex grid's size (`GridSize`,
//! `NZxNVY` over the paper's apex domain) and a grid axis given as data (`AxisSpec`, a range
//! `{ from, to, n }` or a list of values). Every study that takes a grid takes one of these, so
//! a NaN or infinite end, an empty axis or one past [`MAX_AXIS_POINTS`] points is refused the
//! same way everywhere, naming the field; what the grid then costs is the study's plan
//! (`study::plan`).

use crate::analysis::robustness::basins::linspace;
use crate::analysis::robustness::viability::Axis;
use crate::params::ParamError;
use serde::{Deserialize, Serialize};

/// The most points of one grid axis (a 100,000 x 100,000 grid is 1e10 cells: never an overflow).
pub const MAX_AXIS_POINTS: usize = 100_000;

/// An apex grid's size, `NZxNVY` (a scenario's `grid = "100x100"`, Python's `grid=(100, 100)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "GridText", into = "String")]
pub struct GridSize {
    pub nz: usize,
    pub nvy: usize,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum GridText {
    Text(String),
    Pair([usize; 2]),
}

impl TryFrom<GridText> for GridSize {
    type Error = ParamError;
    fn try_from(g: GridText) -> Result<Self, ParamError> {
        match g {
            GridText::Text(t) => t.parse(),
            GridText::Pair([nz, nvy]) => GridSize::new(nz, nvy),
        }
    }
}

impl GridSize {
    pub fn new(nz: usize, nvy: usize) -> Result<Self, ParamError> {
        if nz == 0 || nvy == 0 {
            return Err(ParamError::choice(
                "grid",
                format!("{nz}x{nvy}: the grid has no cells; give at least 1x1 (for example 100x100)"),
            ));
        }
        if nz.max(nvy) > MAX_AXIS_POINTS {
            return Err(ParamError::choice(
                "grid",
                format!("{nz}x{nvy}: give at most {MAX_AXIS_POINTS} points per axis (the paper's grid is 100x100)"),
            ));
        }
        Ok(Self { nz, nvy })
    }
    /// The number of cells (at most 1e10, so never an overflow).
    pub fn cells(&self) -> usize {
        self.nz * self.nvy
    }
}

impl std::str::FromStr for GridSize {
    type Err = ParamError;
    /// "NZxNVY" with whole numbers >= 1.
    fn from_str(text: &str) -> Result<Self, ParamError> {
        let bad = || {
            ParamError::choice(
                "grid",
                format!("{text:?}: write it as NZxNVY with whole numbers >= 1, for example 100x100"),
            )
        };
        let (a, b) = text.split_once(['x', 'X']).ok_or_else(bad)?;
        let (nz, nvy) = (a.trim().parse::<usize>().map_err(|_| bad())?, b.trim().parse::<usize>().map_err(|_| bad())?);
        GridSize::new(nz, nvy)
    }
}

impl std::fmt::Display for GridSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.nz, self.nvy)
    }
}

impl From<GridSize> for String {
    fn from(g: GridSize) -> String {
        g.to_string()
    }
}

/// A grid axis as data: `{ from, to, n }` (evenly spaced, both ends included) or a list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AxisSpec {
    Range { from: f64, to: f64, n: usize },
    Values(Vec<f64>),
}

impl AxisSpec {
    pub fn values(&self, name: &'static str) -> Result<Vec<f64>, ParamError> {
        match self {
            AxisSpec::Range { from, to, n } => {
                if *n == 0 || *n > MAX_AXIS_POINTS {
                    return Err(ParamError::new(name, *n as f64, "an axis needs 1 to 100000 points"));
                }
                for (end, v) in [("from", from), ("to", to)] {
                    if !v.is_finite() {
                        return Err(ParamError::new(name, *v, format!("the axis's `{end}` must be a finite number")));
                    }
                }
                Ok(linspace(*from, *to, *n))
            }
            AxisSpec::Values(v) => {
                if v.is_empty() || v.len() > MAX_AXIS_POINTS {
                    return Err(ParamError::new(name, v.len() as f64, "an axis needs 1 to 100000 values"));
                }
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return Err(ParamError::new(name, *x, "every value of an axis must be a finite number"));
                }
                Ok(v.clone())
            }
        }
    }
    /// The number of points (unchecked: `values` checks it).
    pub fn len(&self) -> usize {
        match self {
            AxisSpec::Range { n, .. } => *n,
            AxisSpec::Values(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn axis(&self, name: &'static str) -> Result<Axis, ParamError> {
        Axis::new(name, self.values(name)?)
    }
    /// "FROM:TO:N" or "V1,V2,...", as the CLI writes an axis.
    pub fn parse(name: &'static str, text: &str) -> Result<Self, ParamError> {
        let num = |t: &str| {
            t.trim().parse::<f64>().map_err(|_| {
                ParamError::choice(name, format!("{t:?} is not a number (write FROM:TO:N or a list V1,V2,...)"))
            })
        };
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() == 3 {
            let n = parts[2]
                .trim()
                .parse::<usize>()
                .map_err(|_| ParamError::choice(name, format!("{:?} is not a point count", parts[2])))?;
            return Ok(AxisSpec::Range { from: num(parts[0])?, to: num(parts[1])?, n });
        }
        Ok(AxisSpec::Values(text.split(',').map(num).collect::<Result<_, _>>()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_refuse_non_finite_ends_empty_and_oversized_axes_naming_the_field() {
        let r = |from, to, n| AxisSpec::Range { from, to, n };
        assert_eq!(r(0.0, 1.0, 3).values("z").unwrap(), vec![0.0, 0.5, 1.0]);
        for bad in [r(f64::NAN, 1.0, 3), r(0.0, f64::INFINITY, 3), r(0.0, 1.0, 0), r(0.0, 1.0, 100_001)] {
            let e = bad.values("states_z").unwrap_err();
            assert_eq!(e.field, "states_z", "{e}");
        }
        assert!(AxisSpec::Values(vec![]).values("theta").is_err());
        assert!(AxisSpec::Values(vec![0.1, f64::NEG_INFINITY])
            .values("theta")
            .unwrap_err()
            .to_string()
            .contains("finite"));
        assert!(AxisSpec::parse("s", "nan:1:3").unwrap().values("s").is_err());
        assert_eq!(AxisSpec::parse("s", "0:1:5").unwrap().len(), 5);
    }

    #[test]
    fn grid_sizes_are_bounded_per_axis() {
        assert_eq!("20x30".parse::<GridSize>().unwrap().cells(), 600);
        assert!("0x3".parse::<GridSize>().is_err());
        let e = "100001x2".parse::<GridSize>().unwrap_err();
        assert!(e.to_string().contains("at most 100000"), "{e}");
        assert!(GridSize::new(100_000, 100_000).is_ok());
    }
}
