//! Ground types for the SI-unit models of paper 1: a normal contact model and friction, behind one
//! description that scenario files and models share. Table 3's soft, moderate and stiff grounds
//! are named presets.

use super::contact::{Lambda, Viscoplastic};
use super::friction::Friction;
use crate::params::ParamError;

/// The normal contact model (paper 1, Sect. 3).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum NormalContact {
    /// Rigid ground: the foot is a revolute joint while in stance (no penetration).
    Rigid {},
    /// F = k_g p + b_g pdot, clamped at F >= 0.
    KelvinVoigt { k_g: f64, b_g: f64 },
    /// Eqs. 16-17: F = (k_g + b_g pdot) p^n with b_g = 1.5 c_a k_g.
    HuntCrossley {
        k_g: f64,
        #[serde(default = "default_c_a")]
        c_a: f64,
        #[serde(default = "default_n")]
        n: f64,
    },
    /// Eqs. 18-22: Hunt-Crossley with lambda_c, lambda_r and a moving free level.
    Viscoplastic {
        k_g: f64,
        #[serde(default = "default_c_a")]
        c_a: f64,
        #[serde(default = "default_n")]
        n: f64,
        lambda: Lambda,
    },
}

fn default_c_a() -> f64 {
    DEFAULT_C_A
}
fn default_n() -> f64 {
    DEFAULT_N
}

/// Paper 1, after eq. 17: c_a = 0.2 s/m and the Hertzian n = 1.5.
pub const DEFAULT_C_A: f64 = 0.2;
pub const DEFAULT_N: f64 = 1.5;

impl NormalContact {
    /// The compliant law, or `None` for rigid ground. Validates the parameters.
    pub fn law(&self) -> Result<Option<Viscoplastic>, ParamError> {
        Ok(match *self {
            NormalContact::Rigid {} => None,
            NormalContact::KelvinVoigt { k_g, b_g } => Some(Viscoplastic::kelvin_voigt(k_g, b_g)?),
            NormalContact::HuntCrossley { k_g, c_a, n } => Some(Viscoplastic::hunt_crossley(k_g, c_a, n)?),
            NormalContact::Viscoplastic { k_g, c_a, n, lambda } => {
                let g = Viscoplastic { lambda, ..Viscoplastic::hunt_crossley(k_g, c_a, n)? };
                g.validate()?;
                Some(g)
            }
        })
    }
    /// The compliant law, or an error naming `what` for models that need a compliant ground.
    pub fn compliant(&self, what: &str) -> Result<Viscoplastic, ParamError> {
        self.law()?.ok_or_else(|| {
            ParamError::choice(
                "ground",
                format!("rigid: {what} needs compliant ground (kelvin-voigt, hunt-crossley or viscoplastic)"),
            )
        })
    }
}

/// A ground: normal contact and friction.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundType {
    pub normal: NormalContact,
    pub friction: Friction,
}

/// Paper 1, Table 3, with Hunt-Crossley contact at the default c_a and n.
pub const PRESETS: [(&str, f64, f64, f64); 3] =
    [("soft", 80_000.0, 0.5, 0.4), ("moderate", 200_000.0, 0.6, 0.5), ("stiff", 400_000.0, 0.7, 0.6)];

impl GroundType {
    /// Table 3's ground by name: soft, moderate or stiff.
    pub fn preset(name: &str) -> Result<Self, ParamError> {
        let (_, k_g, mu_s, mu_c) = PRESETS.iter().find(|p| p.0 == name).copied().ok_or_else(|| {
            ParamError::choice("ground", format!("unknown ground {name:?}: use soft, moderate or stiff (paper 1, Table 3) or give normal and friction"))
        })?;
        Ok(Self {
            normal: NormalContact::HuntCrossley { k_g, c_a: DEFAULT_C_A, n: DEFAULT_N },
            friction: Friction { mu_s, mu_c },
        })
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        self.normal.law()?;
        self.friction.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_3_presets() {
        let m = GroundType::preset("moderate").unwrap();
        assert_eq!(m.friction, Friction { mu_s: 0.6, mu_c: 0.5 });
        let law = m.normal.law().unwrap().unwrap();
        assert_eq!((law.k_g, law.b_g, law.n), (2e5, 1.5 * 0.2 * 2e5, 1.5));
        assert!(GroundType::preset("mud").unwrap_err().to_string().contains("soft, moderate or stiff"));
        assert_eq!(
            GroundType::preset("stiff").unwrap().normal,
            NormalContact::HuntCrossley { k_g: 4e5, c_a: 0.2, n: 1.5 }
        );
    }

    #[test]
    fn grounds_read_from_toml_and_unknown_fields_are_refused() {
        let g: GroundType = toml::from_str(
            "normal = { model = \"viscoplastic\", k_g = 1e6, lambda = { kind = \"growth\", a = 0.5, beta = 1.0 } }\nfriction = { mu_s = 0.7, mu_c = 0.6 }",
        )
        .unwrap();
        assert_eq!(g.normal.law().unwrap().unwrap().lambda_r(1), 1.0 + 0.5 * (1.0 - (-1.0f64).exp()));
        let bad = toml::from_str::<GroundType>(
            "normal = { model = \"rigid\", k_g = 3.0 }\nfriction = { mu_s = 0.7, mu_c = 0.6 }",
        );
        assert!(bad.unwrap_err().to_string().contains("k_g"));
        let neg: GroundType = toml::from_str(
            "normal = { model = \"kelvin-voigt\", k_g = -1.0, b_g = 10.0 }\nfriction = { mu_s = 0.7, mu_c = 0.6 }",
        )
        .unwrap();
        assert_eq!(neg.validate().unwrap_err().field, "kg");
        assert!(NormalContact::Rigid {}.compliant("the ball drop").unwrap_err().to_string().contains("rigid"));
    }
}
