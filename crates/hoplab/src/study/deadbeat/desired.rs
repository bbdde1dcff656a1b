//! Which apex a deadbeat run tracks: its own start (Table 7) or one fixed apex (Fig. 14).

use super::*;

/// Which apex each run tracks: `initial` (every cell's apex is its run's start and desired
/// apex; hoplab's reading of Table 7) or `Z,VY` (every run starts at its cell and tracks this
/// one apex, e.g. Fig. 14's `1.5,3.2`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Desired {
    #[default]
    Initial,
    Fixed(Target),
}

impl Desired {
    pub fn fixed(self) -> Option<Target> {
        match self {
            Desired::Initial => None,
            Desired::Fixed(t) => Some(t),
        }
    }
}

impl std::str::FromStr for Desired {
    type Err = ParamError;
    /// `"initial"`, or `"Z,VY"` with both positive and finite.
    fn from_str(text: &str) -> Result<Self, ParamError> {
        if text == "initial" {
            return Ok(Desired::Initial);
        }
        let bad = || {
            ParamError::choice(
                "desired",
                format!(
                    "{text:?}: give \"initial\" or \"Z,VY\" with both positive and finite, for example \"1.5,3.2\""
                ),
            )
        };
        let (z, vy) = text.split_once(',').ok_or_else(bad)?;
        let (z, vy): (f64, f64) = (z.trim().parse().map_err(|_| bad())?, vy.trim().parse().map_err(|_| bad())?);
        if !(z > 0.0 && vy > 0.0 && z.is_finite() && vy.is_finite()) {
            return Err(bad());
        }
        Ok(Desired::Fixed(Target { z, vy }))
    }
}

impl TryFrom<String> for Desired {
    type Error = ParamError;
    fn try_from(s: String) -> Result<Self, ParamError> {
        s.parse()
    }
}

impl std::fmt::Display for Desired {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Desired::Initial => f.write_str("initial"),
            Desired::Fixed(t) => write!(f, "{},{}", t.z, t.vy),
        }
    }
}

impl From<Desired> for String {
    fn from(d: Desired) -> String {
        d.to_string()
    }
}
