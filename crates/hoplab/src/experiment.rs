//! The set-up both front ends share (the CLI's flags, the Python package's keyword arguments): a
//! SLIP-family model from its name and leg parameters with the per-model defaults, the
//! integration settings from a tolerance, and a stride's control checked against the model. One
//! place for every default and check, so that the CLI and Python accept and refuse the same input
//! with the same message (each names the parameter).

use crate::ground::compliant::NormalContact;
use crate::ground::contact::{Lambda, Viscoplastic};
use crate::hybrid::Settings;
use crate::models::{Control, Model, ModelKind};
use crate::params::ParamError;

/// Leg stiffness k of paper 2 (non-dimensional, Table 1).
pub const DEFAULT_K: f64 = 36.0;
/// Relative (and absolute) tolerance of the SLIP-family integrations.
pub const DEFAULT_RTOL: f64 = 1e-12;

/// The leg damping c a model gets when none is given: 0 for the conservative and the active
/// SLIP, paper 2's 0.96 for the others.
pub fn default_c(kind: ModelKind) -> f64 {
    match kind {
        ModelKind::Slip | ModelKind::ActiveSlip => 0.0,
        _ => 0.96,
    }
}

/// The model `kind` with stiffness `k` and damping `c` (its default when `None`); returns the
/// damping used beside it.
pub fn model(kind: ModelKind, k: f64, c: Option<f64>) -> Result<(Model, f64), ParamError> {
    let c = c.unwrap_or(default_c(kind));
    Ok((Model::new(kind, k, c)?, c))
}

/// A model of a terrain sweep (Tables 4-7): the sweep's damping `c` for every model but the
/// conservative SLIP, which has none.
pub fn sweep_model(kind: ModelKind, k: f64, c: f64) -> Result<Model, ParamError> {
    Model::new(kind, k, if kind == ModelKind::Slip { 0.0 } else { c })
}

/// The damping of the second model of a stability-map comparison (`--versus`): none for the
/// conservative and the active SLIP, else the first model's `c` when given, else paper 2's 0.96.
pub fn versus_c(kind: ModelKind, c: Option<f64>) -> f64 {
    match (kind, c) {
        (ModelKind::Slip | ModelKind::ActiveSlip, _) => 0.0,
        (_, Some(c)) => c,
        _ => 0.96,
    }
}

/// Paper 2's terrains from a spec like "1-7" or "2,3" (as `--terrains`): sorted, each once.
pub fn terrains(spec: &str) -> Result<Vec<usize>, ParamError> {
    let bad = |why: &str| ParamError::choice("terrains", format!("{spec:?}: {why}"));
    let mut out = Vec::new();
    for part in spec.split(',') {
        let part = part.trim();
        let num = |t: &str| t.trim().parse::<usize>().map_err(|_| bad(&format!("{t:?} is not a terrain number (1-7)")));
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (num(a)?, num(b)?),
            None => (num(part)?, num(part)?),
        };
        if !(1..=7).contains(&a) || !(1..=7).contains(&b) || a > b {
            return Err(bad("paper 2 has terrains 1 to 7; write a range like 1-7 or a list like 2,3"));
        }
        out.extend(a..=b);
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// The integration settings for tolerance `rtol` (rtol = atol).
pub fn settings(rtol: f64) -> Result<Settings, ParamError> {
    if !(rtol.is_finite() && rtol > 0.0 && rtol < 1e-2) {
        return Err(ParamError::new("rtol", rtol, "must be a tolerance between 0 and 1e-2 (for example 1e-10)"));
    }
    Ok(Settings::with_tolerance(rtol, rtol))
}

/// A stride's control for model `kind`, validated: theta strictly inside (-pi/2, pi/2), finite
/// parameters, and no parameter the model does not read (alpha is TD-SLIP's, c0 and c1 are
/// MD-SLIP's).
pub fn control(kind: ModelKind, theta: f64, alpha: f64, c0: f64, c1: f64) -> Result<Control, ParamError> {
    let control = Control { theta_td: theta, alpha, c0, c1 };
    control.validate()?;
    if kind != ModelKind::TdSlip && alpha != 0.0 {
        return Err(ParamError::new(
            "alpha",
            alpha,
            format!("alpha is the TD-SLIP torque parameter; it has no effect on model {}", kind.name()),
        ));
    }
    for (field, v) in [("c0", c0), ("c1", c1)] {
        if kind != ModelKind::MdSlip && v != 0.0 {
            return Err(ParamError::new(
                field,
                v,
                format!("c0 and c1 are MD-SLIP control parameters; they have no effect on model {}", kind.name()),
            ));
        }
    }
    Ok(control)
}

/// Paper 1's ground for a drop (SI units) by its name as the CLI spells it: "viscoplastic" (eq. 20
/// with lambda_c = 1 and lambda_r = `lambda` fixed, Fig. 4, or with the growth law of `a`, `beta`
/// when `a` is given, Figs. 5-6), "hunt-crossley" (lambda = 1), "kelvin-voigt" (stiffness `k_g`,
/// damping `b_g`); "rigid" is refused (a drop needs a compliant ground).
#[allow(clippy::too_many_arguments)]
pub fn drop_ground(
    name: &str,
    k_g: f64,
    c_a: f64,
    n: f64,
    lambda: f64,
    a: Option<f64>,
    beta: f64,
    b_g: f64,
) -> Result<Viscoplastic, ParamError> {
    let normal = match (name, a) {
        ("hunt-crossley", _) => NormalContact::HuntCrossley { k_g, c_a, n },
        ("viscoplastic", Some(a)) => NormalContact::Viscoplastic { k_g, c_a, n, lambda: Lambda::Growth { a, beta } },
        ("viscoplastic", None) => {
            NormalContact::Viscoplastic { k_g, c_a, n, lambda: Lambda::Fixed { compression: 1.0, restitution: lambda } }
        }
        ("kelvin-voigt", _) => NormalContact::KelvinVoigt { k_g, b_g },
        ("rigid", _) => NormalContact::Rigid {},
        (other, _) => {
            return Err(ParamError::choice(
                "ground",
                format!("{other:?}: use viscoplastic, hunt-crossley, kelvin-voigt or rigid"),
            ))
        }
    };
    normal.compliant("a drop")
}

/// The integration settings of paper 1's drops: rtol, and atol = 1e-2 rtol (m, m/s).
pub fn drop_settings(rtol: f64) -> Result<Settings, ParamError> {
    Ok(Settings::with_tolerance(settings(rtol)?.rtol, 1e-2 * rtol))
}

/// The most strides one apex-map request runs (about 3 s of the slowest model per apex).
pub const MAX_STRIDES: usize = 1_000_000;
/// The most strides, and samples, one sampled trajectory writes (about 100 MB of CSV).
pub const MAX_TRAJECTORY_STRIDES: usize = 10_000;
pub const MAX_SAMPLES: f64 = 1e6;

/// A stride count in 1..=max.
pub fn strides(n: usize, max: usize) -> Result<usize, ParamError> {
    if (1..=max).contains(&n) {
        Ok(n)
    } else {
        Err(ParamError::new("strides", n as f64, format!("give 1 to {max} strides")))
    }
}

/// A trajectory's sampling interval: positive, and at most `MAX_SAMPLES` samples over the
/// strides' `duration` (measured by an unsampled run of them).
pub fn sample_dt(dt: f64, duration: f64, strides: usize) -> Result<f64, ParamError> {
    crate::params::positive("dt", dt)?;
    let samples = duration / dt + 4.0 * strides as f64;
    if samples > MAX_SAMPLES {
        return Err(ParamError::new(
            "dt",
            dt,
            format!(
                "{strides} strides lasting about {duration:.3} would write about {samples:.3e} samples; give dt >= {:.3e} (at most {MAX_SAMPLES:e} samples)",
                duration / MAX_SAMPLES * 1.01
            ),
        ));
    }
    Ok(dt)
}

/// The duration of up to `n` strides from `start` (an unsampled run; a fall counts 10 time
/// units for its last stride), for `sample_dt`.
pub fn strides_duration<T: crate::ground::Terrain>(
    model: &Model,
    terrain: &T,
    start: crate::models::apex_map::Apex,
    control: &Control,
    n: usize,
    settings: &Settings,
) -> f64 {
    let plain = crate::models::apex_map::run_strides(model, terrain, start, control, n, settings);
    let end = plain.last().map(|l| l.next.as_ref().map(|a| a.t).unwrap_or(l.start.t + 10.0)).unwrap_or(start.t);
    end - start.t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::Stance;

    #[test]
    fn defaults_and_refusals_name_the_parameter() {
        let (m, c) = model(ModelKind::TdSlip, DEFAULT_K, None).unwrap();
        assert_eq!((m.leg().k, c), (36.0, 0.96));
        assert_eq!(model(ModelKind::Slip, 36.0, None).unwrap().1, 0.0);
        assert_eq!(model(ModelKind::Slip, -1.0, None).unwrap_err().field, "k");
        assert_eq!(settings(0.0).unwrap_err().field, "rtol");
        assert_eq!(control(ModelKind::Slip, 0.1, 0.3, 0.0, 0.0).unwrap_err().field, "alpha");
        assert_eq!(control(ModelKind::TdSlip, 0.1, 0.0, 0.0, 0.2).unwrap_err().field, "c1");
        assert_eq!(control(ModelKind::Slip, 2.0, 0.0, 0.0, 0.0).unwrap_err().field, "theta");
        assert_eq!("md-slip".parse::<ModelKind>().unwrap(), ModelKind::MdSlip);
        assert_eq!("unicycle".parse::<ModelKind>().unwrap_err().field, "model");
        assert_eq!(terrains("3, 1-2,2").unwrap(), [1, 2, 3]);
        assert_eq!(terrains("0-7").unwrap_err().field, "terrains");
        assert_eq!((versus_c(ModelKind::Slip, Some(0.96)), versus_c(ModelKind::MdSlip, None)), (0.0, 0.96));
    }
}
