//! Paper 2's experiments as scenario files: each SLIP-family kind deserializes straight into the
//! study config its command runs (`crate::study`), so a scenario and its command give the same
//! numbers. Unknown fields are refused.

use crate::params::ParamError;
use crate::study::deadbeat::DeadbeatConfig;
use crate::study::gaits::{ApexConfig, FixedPointConfig, StabilityMapConfig};
use crate::study::rough_sweep::RoughSweepConfig;

/// The SLIP-family scenario kinds.
#[derive(Debug, Clone, PartialEq)]
pub enum Paper2Scenario {
    Apex(ApexConfig),
    FixedPoint(FixedPointConfig),
    StabilityMap(StabilityMapConfig),
    RoughSweep(RoughSweepConfig),
    Deadbeat(DeadbeatConfig),
}

impl Paper2Scenario {
    pub fn title(&self) -> &str {
        match self {
            Paper2Scenario::Apex(s) => s.title.as_deref(),
            Paper2Scenario::FixedPoint(s) => s.title.as_deref(),
            Paper2Scenario::StabilityMap(s) => s.title.as_deref(),
            Paper2Scenario::RoughSweep(s) => s.title.as_deref(),
            Paper2Scenario::Deadbeat(s) => s.title.as_deref(),
        }
        .unwrap_or("")
    }

    /// The same checks as the commands, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        match self {
            Paper2Scenario::Apex(s) => s.validate(),
            Paper2Scenario::FixedPoint(s) => s.validate(),
            Paper2Scenario::StabilityMap(s) => s.validate(),
            Paper2Scenario::RoughSweep(s) => s.validate().map(|_| ()),
            Paper2Scenario::Deadbeat(s) => s.validate().map(|_| ()),
        }
    }
}
