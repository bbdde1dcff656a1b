//! The robustness studies as typed configs: viability (`hoplab viability`, `hoplab.viability`,
//! `kind = "viability"`), basins (`hoplab basins`, `hoplab.basins`, `kind = "basins"`) and the
//! mean first-passage time (`hoplab mfpt`, `hoplab.mfpt`, `kind = "mfpt"`). Each front end fills
//! the same struct, `validate()` names the field at fault, and `build()`/`run()` compute.

use super::executor::Executor;
use super::grid::AxisSpec;
use super::plan::{self, Plan};
use crate::analysis::gaits::fixed_point::{preferred_gait, FixedPoint, Options, Unknowns};
use crate::analysis::robustness::absorption::Iterations;
use crate::analysis::robustness::basins::{basin, linspace, Basin, BasinRule, BasinStates};
use crate::analysis::robustness::metastability::{
    monte_carlo, optimal_policy, Chain, Mesh, MfptError, MonteCarlo, Policy, StochasticSlip, TAIL_END,
};
use crate::analysis::robustness::return_maps::{ActionParam, ApexStates, SlipAtEnergy};
use crate::analysis::robustness::viability::{
    states_transitions, viable_sets, Grids, Transition, TransitionMap, Viability,
};
use crate::experiment;
use crate::hybrid::Settings;
use crate::models::apex_map::Target;
use crate::models::{Control, Model, ModelKind};
use crate::params::{positive, ParamError};
use serde::{Deserialize, Serialize};

fn k36() -> f64 {
    experiment::DEFAULT_K
}
fn rtol12() -> f64 {
    experiment::DEFAULT_RTOL
}

/// `kind = "viability"`: vibly's viability over a state x action grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViabilityConfig {
    /// A scenario file's `kind` and `title` (the study ignores them).
    #[serde(default, skip_serializing)]
    pub kind: Option<String>,
    #[serde(default, skip_serializing)]
    pub title: Option<String>,
    pub model: ModelKind,
    #[serde(default = "k36")]
    pub k: f64,
    /// Leg damping (the model's default when absent).
    #[serde(default)]
    pub c: Option<f64>,
    #[serde(default = "rtol12")]
    pub rtol: f64,
    /// The conservative SLIP on vibly's state: its energy E and the normalised heights s.
    #[serde(default)]
    pub energy: Option<f64>,
    #[serde(default)]
    pub s: Option<AxisSpec>,
    /// Apex states (z, ydot) for every other reading.
    #[serde(default)]
    pub z: Option<AxisSpec>,
    #[serde(default)]
    pub vy: Option<AxisSpec>,
    /// Action axes; the control parameters without one are 0.
    pub theta: AxisSpec,
    #[serde(default)]
    pub alpha: Option<AxisSpec>,
    #[serde(default)]
    pub c0: Option<AxisSpec>,
    #[serde(default)]
    pub c1: Option<AxisSpec>,
}

/// The system a viability study maps.
pub enum ViabilitySystem {
    Energy(SlipAtEnergy),
    Apex(ApexStates),
}

/// A validated viability study: its grids and its system.
pub struct ViabilityStudy {
    pub grids: Grids,
    pub system: ViabilitySystem,
}

/// The answer of a viability study.
pub struct ViabilityReport {
    pub grids: Grids,
    pub map: TransitionMap,
    pub viability: Viability,
    pub summary: ViabilitySummary,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViabilitySummary {
    pub model: ModelKind,
    pub states: usize,
    pub actions: usize,
    pub pairs: usize,
    /// Shares of the pairs in Q_F and in Q_V, and of the states in S_V.
    pub failed_share: f64,
    pub viable_share: f64,
    pub kernel_share: f64,
    /// Mean of S_M over the kernel's states.
    pub kernel_mean_measure: f64,
}

impl ViabilityConfig {
    /// The study on vibly's regression set-up for the conservative SLIP (non-dimensional).
    pub fn vibly_slip() -> Self {
        let k = 8200.0 / (80.0 * 9.81);
        let energy = 0.85 + 5.5 * 5.5 / (2.0 * 9.81);
        let s: Vec<f64> = linspace(0.1, 1.0, 181)[..180].to_vec();
        let theta: Vec<f64> = linspace(-10.0f64.to_radians(), 70.0f64.to_radians(), 161);
        Self {
            kind: None,
            title: None,
            model: ModelKind::Slip,
            k,
            c: None,
            rtol: rtol12(),
            energy: Some(energy),
            s: Some(AxisSpec::Values(s)),
            z: None,
            vy: None,
            theta: AxisSpec::Values(theta),
            alpha: None,
            c0: None,
            c1: None,
        }
    }

    pub fn build(&self) -> Result<ViabilityStudy, ParamError> {
        let settings = experiment::settings(self.rtol)?;
        let mut actions = vec![self.theta.axis("theta")?];
        let mut params = vec![ActionParam::Theta];
        for (p, name, spec) in [
            (ActionParam::Alpha, "alpha", &self.alpha),
            (ActionParam::C0, "c0", &self.c0),
            (ActionParam::C1, "c1", &self.c1),
        ] {
            if let Some(spec) = spec {
                actions.push(spec.axis(name)?);
                params.push(p);
            }
        }
        match (self.energy, &self.s, &self.z, &self.vy) {
            (Some(e), Some(s), None, None) => {
                if self.model != ModelKind::Slip || self.c.is_some_and(|c| c != 0.0) {
                    return Err(ParamError::choice(
                        "energy",
                        "the energy reading (state s) is the conservative SLIP's: use model slip, or give z and vy",
                    ));
                }
                if params.len() > 1 {
                    return Err(ParamError::choice("alpha", "the conservative SLIP has one action, theta"));
                }
                let axis = s.axis("s")?;
                if let Some(v) = axis.values.iter().find(|v| !(**v > 0.0 && **v <= 1.0)) {
                    return Err(ParamError::new("s", *v, "normalised heights s = z / E lie in (0, 1]"));
                }
                let system = SlipAtEnergy::new(self.k, e, settings)?;
                let grids = Grids::new(vec![axis], actions)?;
                pairs_plan(&grids)?;
                Ok(ViabilityStudy { grids, system: ViabilitySystem::Energy(system) })
            }
            (None, None, Some(z), Some(vy)) => {
                let (model, _) = experiment::model(self.model, self.k, self.c)?;
                let system = ApexStates::new(model, self.model, params, Control::default(), settings)?;
                let grids = Grids::new(vec![z.axis("z")?, vy.axis("vy")?], actions)?;
                pairs_plan(&grids)?;
                Ok(ViabilityStudy { grids, system: ViabilitySystem::Apex(system) })
            }
            _ => Err(ParamError::choice(
                "states",
                "give either energy and s (the conservative SLIP, vibly's normalised height) or z and vy (apex states)",
            )),
        }
    }
    pub fn validate(&self) -> Result<(), ParamError> {
        self.build().map(|_| ())
    }
}

/// Bytes held per state-action pair: its next bin, its flags in Q_F and Q_V, its chunk row.
const PAIR_BYTES: f64 = 24.0;

/// A viability grid's bound: one stride per state-action pair, the transition map in memory,
/// and flat bin indices that fit in 32 bits. The field named is the longest axis.
fn pairs_plan(grids: &Grids) -> Result<Plan, ParamError> {
    let axes = grids.states.iter().chain(&grids.actions);
    let longest = axes.clone().max_by_key(|a| a.len()).expect("a grid has axes");
    let (field, n) = (longest.name, longest.len() as f64);
    let states: f64 = grids.states.iter().map(|a| a.len() as f64).product();
    let pairs = states * grids.actions.iter().map(|a| a.len() as f64).product::<f64>();
    let bins: f64 = grids.states.iter().map(|a| a.len() as f64 + 1.0).product();
    if bins > u32::MAX as f64 {
        let state = grids.states.iter().max_by_key(|a| a.len()).expect("a grid has state axes");
        let (field, n) = (state.name, state.len() as f64);
        return Err(ParamError::new(
            field,
            n,
            format!(
                "the state grid has {} bins, more than a 32-bit index holds; give fewer states",
                plan::approx(bins)
            ),
        ));
    }
    Plan::units(states as usize).work(field, n, pairs, "the state-action pairs (one stride each)")?.memory(
        field,
        n,
        pairs * PAIR_BYTES,
        "the transition map",
    )
}

impl super::Study for ViabilityConfig {
    type Error = ParamError;
    fn plan(&self) -> Result<Plan, ParamError> {
        pairs_plan(&self.build()?.grids)
    }
}

impl ViabilityStudy {
    /// The transitions of every action of each state of `states` (a chunk of a chunked run: one
    /// lane batch), in state order.
    pub fn state_rows(&self, states: std::ops::Range<usize>) -> Vec<Vec<Transition>> {
        match &self.system {
            ViabilitySystem::Energy(m) => states_transitions(m, &self.grids, states),
            ViabilitySystem::Apex(m) => states_transitions(m, &self.grids, states),
        }
    }
    fn report(&self, model: ModelKind, map: TransitionMap) -> ViabilityReport {
        let viability = viable_sets(&self.grids, &map);
        let pairs = self.grids.n_pairs();
        let failed = map.fail.iter().filter(|&&f| f).count();
        let kernel: Vec<f64> =
            viability.s_measure.iter().zip(&viability.s_viable).filter(|(_, &v)| v).map(|(m, _)| *m).collect();
        let summary = ViabilitySummary {
            model,
            states: self.grids.n_states(),
            actions: self.grids.n_actions(),
            pairs,
            failed_share: failed as f64 / pairs as f64,
            viable_share: viability.viable_share(),
            kernel_share: viability.kernel_share(),
            kernel_mean_measure: if kernel.is_empty() { 0.0 } else { kernel.iter().sum::<f64>() / kernel.len() as f64 },
        };
        ViabilityReport { grids: self.grids.clone(), map, viability, summary }
    }
    /// The report from every pair's next bin (`None`: failed), in pair order (a chunked run).
    pub fn finish_bins(&self, model: ModelKind, bins: impl IntoIterator<Item = Option<u32>>) -> ViabilityReport {
        let map = TransitionMap::from_bins(&self.grids, bins);
        self.report(model, map)
    }
    /// The whole study in memory, in parallel over states (`tick` once per state).
    pub fn run(&self, model: ModelKind, tick: &(dyn Fn() + Sync)) -> ViabilityReport {
        let map = match &self.system {
            ViabilitySystem::Energy(m) => TransitionMap::compute(m, &self.grids, tick, &Executor::default()),
            ViabilitySystem::Apex(m) => TransitionMap::compute(m, &self.grids, tick, &Executor::default()),
        };
        self.report(model, map)
    }
}

/// `kind = "basins"`: the basin of one gait, or every cell's gait over the Fig. 6/7 grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BasinsConfig {
    /// A scenario file's `kind` and `title` (the study ignores them).
    #[serde(default, skip_serializing)]
    pub kind: Option<String>,
    #[serde(default, skip_serializing)]
    pub title: Option<String>,
    pub model: ModelKind,
    #[serde(default = "k36")]
    pub k: f64,
    #[serde(default)]
    pub c: Option<f64>,
    #[serde(default = "rtol10")]
    pub rtol: f64,
    /// The gait's apex (one gait); absent with `cells`.
    #[serde(default)]
    pub z: Option<f64>,
    #[serde(default)]
    pub vy: Option<f64>,
    /// The Fig. 6/7 grid of gaits (NZ, NVY over z in [1.01, 2], ydot in [0.032, 3.2]).
    #[serde(default)]
    pub cells: Option<(usize, usize)>,
    /// Initial states: (z, ydot) axes for TD-SLIP and MD-SLIP, s for the conservative SLIP.
    #[serde(default)]
    pub states_z: Option<AxisSpec>,
    #[serde(default)]
    pub states_vy: Option<AxisSpec>,
    #[serde(default)]
    pub states_s: Option<AxisSpec>,
    #[serde(default)]
    pub rule: BasinRule,
}

fn rtol10() -> f64 {
    1e-10
}

/// Default initial states of a basin: 10 x 10 over the paper's apex domain, or 40 s values.
pub fn default_basin_states(kind: ModelKind) -> BasinStates {
    match kind {
        ModelKind::Slip => BasinStates::Energy { s: linspace(0.1, 0.99, 40) },
        _ => BasinStates::Apex { z: linspace(1.01, 2.0, 10), vy: linspace(0.032, 3.2, 10) },
    }
}

/// One gait's basin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GaitBasin {
    pub iz: usize,
    pub ivy: usize,
    pub z: f64,
    pub vy: f64,
    /// The gait's control and its largest counting eigenvalue magnitude; `None` without a gait.
    pub control: Option<Control>,
    pub max_eigenvalue: Option<f64>,
    pub stable: Option<bool>,
    /// The basin's share of the initial states (0 without a gait), and the share that fell.
    pub share: f64,
    pub fell_share: f64,
    /// The share that ended on any periodic gait (the basin of the gait's family).
    pub settled_share: f64,
}

/// A validated basin study.
pub struct BasinsStudy {
    pub kind: ModelKind,
    pub model: Model,
    pub options: Options,
    pub states: BasinStates,
    pub rule: BasinRule,
    /// The gait apexes: one, or the cells of a grid (row-major over z, then ydot).
    pub gaits: Vec<(usize, usize, Target)>,
}

impl BasinsConfig {
    pub fn build(&self) -> Result<BasinsStudy, ParamError> {
        let settings = experiment::settings(self.rtol)?;
        let model = experiment::sweep_model(self.model, self.k, self.c.unwrap_or(experiment::default_c(self.model)))?;
        Unknowns::natural(&model).map_err(|e| ParamError::choice("model", e.to_string()))?;
        self.rule.validate()?;
        let states = match (self.model, &self.states_s, &self.states_z, &self.states_vy) {
            (_, None, None, None) => default_basin_states(self.model),
            (ModelKind::Slip, Some(s), None, None) => BasinStates::Energy { s: s.values("states_s")? },
            (ModelKind::Slip, _, _, _) => return Err(ParamError::choice("states_s", "the conservative SLIP keeps its energy: its initial states are normalised heights s at the gait's energy (states_s), not (z, vy)")),
            (_, None, Some(z), Some(vy)) => BasinStates::Apex { z: z.values("states_z")?, vy: vy.values("states_vy")? },
            _ => return Err(ParamError::choice("states_z", "give both states_z and states_vy (s is the conservative SLIP's)")),
        };
        if states.is_empty() {
            return Err(ParamError::choice("states", "the initial states are empty"));
        }
        let gaits = match (self.z, self.vy, self.cells) {
            (Some(z), Some(vy), None) => {
                vec![(0, 0, Target { z: positive("z", z)?, vy: crate::params::finite("vy", vy)? })]
            }
            (None, None, Some((nz, nvy))) => {
                if nz == 0 || nvy == 0 || nz.saturating_mul(nvy) > 1_000_000 {
                    return Err(ParamError::choice("cells", "give 1 to 1e6 cells, e.g. 100 x 100"));
                }
                let g = crate::analysis::terrain::rough_terrain::paper_grid(nz, nvy);
                (0..nz * nvy).map(|i| (i / nvy, i % nvy, Target { z: g.z(i / nvy), vy: g.vy(i % nvy) })).collect()
            }
            _ => {
                return Err(ParamError::choice(
                    "z",
                    "give the gait's apex (z and vy) or a grid of gaits (cells), not both",
                ))
            }
        };
        let study = BasinsStudy {
            kind: self.model,
            model,
            options: Options::with_settings(settings),
            states,
            rule: self.rule,
            gaits,
        };
        study.bound()?;
        Ok(study)
    }
    pub fn validate(&self) -> Result<(), ParamError> {
        self.build().map(|_| ())
    }
}

impl super::Study for BasinsConfig {
    type Error = ParamError;
    fn plan(&self) -> Result<Plan, ParamError> {
        self.build()?.bound()
    }
}

impl BasinsStudy {
    /// Every gait's search, then every initial state run for the rule's strides; each gait's
    /// basin (a row per state) in memory. The field named is the larger grid's.
    pub fn bound(&self) -> Result<Plan, ParamError> {
        let (gaits, states) = (self.gaits.len() as f64, self.states.len() as f64);
        let (field, value) = if gaits > states { ("cells", gaits) } else { ("states", states) };
        Plan::units(self.gaits.len())
            .work(field, value, gaits * plan::GAIT_SEARCH, "the gait searches")?
            .work(field, value, gaits * states * self.rule.strides as f64, "the basins' runs")?
            .memory(field, value, (gaits + states) * plan::ROW_BYTES, "the basins' rows")
    }
    /// The flat-ground gait of a cell, as the rough sweep holds it (`rough_terrain::gait_for`).
    pub fn gait(&self, target: Target) -> Option<FixedPoint> {
        let unknowns = Unknowns::natural(&self.model).ok()?;
        preferred_gait(&self.model, target, unknowns, &self.options).0.ok()
    }
    /// Gait `i`'s row where there is no gait (a rough sweep found none): no basin.
    pub fn no_gait(&self, i: usize) -> GaitBasin {
        let (iz, ivy, t) = self.gaits[i];
        GaitBasin {
            iz,
            ivy,
            z: t.z,
            vy: t.vy,
            control: None,
            max_eigenvalue: None,
            stable: None,
            share: 0.0,
            fell_share: 0.0,
            settled_share: 0.0,
        }
    }
    /// The basin of gait `i` (of `gaits`), with the gait given (from a rough sweep's rows) or
    /// solved.
    pub fn basin_of(&self, i: usize, given: Option<(Control, f64, bool)>) -> (GaitBasin, Option<Basin>) {
        let (_, _, target) = self.gaits[i];
        let gait = given.or_else(|| self.gait(target).map(|g| (g.control, g.stability.max_abs, g.stability.stable)));
        let mut row = self.no_gait(i);
        let Some((control, max_abs, stable)) = gait else { return (row, None) };
        let b = basin(&self.model, target, &control, max_abs, &self.states, &self.rule, &self.options.settings);
        (row.control, row.max_eigenvalue, row.stable, row.share, row.fell_share, row.settled_share) =
            (Some(control), Some(max_abs), Some(stable), b.share, b.fell_share, b.settled_share);
        (row, Some(b))
    }
}

/// Which policy an MFPT study evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PolicyKind {
    /// One touchdown angle (`theta`, else the flat-ground gait's).
    Fixed,
    /// Paper 2's deadbeat controller towards the start apex.
    Deadbeat,
    /// The MFPT-optimal table of touchdown angles (value iteration).
    Optimal,
    /// vibly's safest action: per node the angle of largest Q_M on the flat-ground map
    /// (`metastability::safest_policy`), from the optimal policy's angle grid.
    Safest,
}

impl PolicyKind {
    pub fn name(self) -> &'static str {
        match self {
            PolicyKind::Fixed => "fixed",
            PolicyKind::Deadbeat => "deadbeat",
            PolicyKind::Optimal => "optimal",
            PolicyKind::Safest => "safest",
        }
    }
    pub fn parse(s: &str) -> Result<Self, ParamError> {
        match s.trim() {
            "fixed" => Ok(PolicyKind::Fixed),
            "deadbeat" => Ok(PolicyKind::Deadbeat),
            "optimal" => Ok(PolicyKind::Optimal),
            "safest" => Ok(PolicyKind::Safest),
            o => Err(ParamError::choice(
                "policies",
                format!("{o:?} is not a policy: give fixed, deadbeat, optimal or safest"),
            )),
        }
    }
}

fn default_sigmas() -> Vec<f64> {
    vec![0.035, 0.04, 0.06]
}
fn default_policies() -> Vec<PolicyKind> {
    vec![PolicyKind::Fixed, PolicyKind::Deadbeat]
}
fn z102() -> f64 {
    1.02
}
fn vy23() -> f64 {
    2.3
}
fn nodes() -> usize {
    1000
}
fn cells() -> usize {
    200
}
fn span() -> f64 {
    crate::analysis::robustness::metastability::H_SPAN
}
fn episodes() -> usize {
    10_000
}
fn max_strides() -> usize {
    100_000
}
fn seed1() -> u64 {
    1
}
fn mc_max_mfpt() -> f64 {
    2000.0
}
fn action_count() -> usize {
    41
}

/// `kind = "mfpt"`: metastability of the conservative SLIP on stochastic ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MfptConfig {
    /// A scenario file's `kind` and `title` (the study ignores them).
    #[serde(default, skip_serializing)]
    pub kind: Option<String>,
    #[serde(default, skip_serializing)]
    pub title: Option<String>,
    #[serde(default = "k36")]
    pub k: f64,
    #[serde(default = "rtol10")]
    pub rtol: f64,
    /// The start apex (also the deadbeat's desired apex and the fixed angle's gait).
    #[serde(default = "z102")]
    pub z: f64,
    #[serde(default = "vy23")]
    pub vy: f64,
    /// The fixed policy's touchdown angle; the flat-ground gait's at (z, vy) when absent.
    #[serde(default)]
    pub theta: Option<f64>,
    /// Standard deviations of the ground height per stride (leg lengths).
    #[serde(default = "default_sigmas")]
    pub sigmas: Vec<f64>,
    /// The ground's mean height per sigma (leg lengths from the datum; empty: 0 for every sigma).
    #[serde(default)]
    pub ground_means: Vec<f64>,
    /// Paper 2's terrains (2-7) whose Table 3 mean and standard deviation make the grounds,
    /// replacing `sigmas` and `ground_means` when given.
    #[serde(default)]
    pub terrains: Vec<usize>,
    #[serde(default = "default_policies")]
    pub policies: Vec<PolicyKind>,
    /// The mesh: nodes over [z_min, z_max] (defaults 0.05 E and 0.995 E: the apex heights of the
    /// energy level, vibly's s from 0.05 to 0.995), ground cells per stride.
    #[serde(default = "nodes")]
    pub nodes: usize,
    #[serde(default = "cells")]
    pub cells: usize,
    /// The ground cells cover +-`span` sigma; the tails beyond are resolved to their first
    /// failing height (analysis::robustness::metastability::outcomes).
    #[serde(default = "span")]
    pub span: f64,
    #[serde(default)]
    pub z_min: Option<f64>,
    #[serde(default)]
    pub z_max: Option<f64>,
    /// Also solve on a mesh twice as fine in each direction and report the change in log10 MFPT.
    #[serde(default)]
    pub refine: bool,
    /// Monte Carlo episodes (0: none), their stride cap and seed.
    #[serde(default = "episodes")]
    pub episodes: usize,
    #[serde(default = "max_strides")]
    pub max_strides: usize,
    #[serde(default = "seed1")]
    pub seed: u64,
    /// Monte Carlo only where the chain's MFPT is at most this (longer runs cost MFPT strides
    /// per episode).
    #[serde(default = "mc_max_mfpt")]
    pub mc_max_mfpt: f64,
    /// The optimal policy's touchdown angles: this many, evenly over theta +- 0.15 rad.
    #[serde(default = "action_count")]
    pub actions: usize,
}

impl Default for MfptConfig {
    fn default() -> Self {
        toml::from_str("").expect("every field has a default")
    }
}

/// A resolved row's largest |log10 MFPT| change when the span doubles (docs/robustness.md, C7).
pub const SPAN_LOG10_TOLERANCE: f64 = 0.01;
/// A resolved row's largest relative difference of 1 / (1 - lambda_2) from the MFPT, where the
/// start apex's node carries at least `QSD_SUPPORT` of the distribution's largest mass.
pub const LAMBDA2_TOLERANCE: f64 = 0.05;
pub const QSD_SUPPORT: f64 = 1e-3;
/// The shortest MFPT that clause (c) judges (C10): below it the start's transient is a large
/// share of the MFPT, and the Monte Carlo is the check.
pub const LAMBDA2_MIN_MFPT: f64 = 100.0;

/// Why a row is not resolved (C7): the first clause it fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Unresolved {
    /// The MFPT is not a finite number.
    NotFinite,
    /// Its log10 moves by more than `SPAN_LOG10_TOLERANCE` when the span doubles.
    SpanSensitive,
    /// 1 / (1 - lambda_2) differs by more than `LAMBDA2_TOLERANCE` from the MFPT, the start apex
    /// on the quasi-stationary distribution's support and the MFPT at least `LAMBDA2_MIN_MFPT`.
    Lambda2Disagrees,
}

impl Unresolved {
    pub fn describe(self) -> &'static str {
        match self {
            Self::NotFinite => "the MFPT is not finite",
            Self::SpanSensitive => "its log10 moves by more than 0.01 when the span doubles",
            Self::Lambda2Disagrees => "1 / (1 - lambda_2) differs from it by more than 5 %",
        }
    }
}

/// C7's verdict on a row: `None` when resolved.
pub fn unresolved(mfpt: f64, mfpt_span2: f64, mfpt_from_lambda2: f64, start_on_qsd: bool) -> Option<Unresolved> {
    if !mfpt.is_finite() || mfpt <= 0.0 {
        return Some(Unresolved::NotFinite);
    }
    let within = |x: f64, tol: f64| x.abs() <= tol; // false for NaN
    if !within(mfpt_span2.log10() - mfpt.log10(), SPAN_LOG10_TOLERANCE) {
        return Some(Unresolved::SpanSensitive);
    }
    if start_on_qsd && mfpt >= LAMBDA2_MIN_MFPT && !within(mfpt_from_lambda2 / mfpt - 1.0, LAMBDA2_TOLERANCE) {
        return Some(Unresolved::Lambda2Disagrees);
    }
    None
}

/// A ground law of the chain: heights N(mean, sigma^2) per stride, from paper 2's Table 3 when
/// `terrain` is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ground {
    pub mean: f64,
    pub sigma: f64,
    pub terrain: Option<usize>,
}

/// One policy at one sigma.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MfptRow {
    pub sigma: f64,
    /// The ground's mean height (0 unless `ground_means` or `terrains` set it), and the paper
    /// terrain whose Table 3 statistics it is.
    #[serde(default)]
    pub ground_mean: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<usize>,
    pub policy: PolicyKind,
    /// The chain's MFPT from the start apex (strides, the falling one counted).
    pub mfpt: f64,
    /// Whether the MFPT is resolved (docs/robustness.md, C7 and C10): finite, its log10 stable to
    /// 0.01 when the span doubles, and, where it is at least 100 strides and the start apex lies
    /// on the quasi-stationary distribution's support, 1 / (1 - lambda_2) within 5 % of it; else
    /// `unresolved` says which failed.
    pub resolved: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unresolved: Option<Unresolved>,
    /// The MFPT from the start apex on a chain with the span doubled (the same cells and policy).
    pub mfpt_span2: f64,
    /// The mesh nodes with a tail beyond the span that never fails out to 37 sigma (its fall
    /// mass is below 1e-300: typically the lower tail, where the ground drops away): how many,
    /// and the lowest and highest of their apex heights.
    pub open_tail_nodes: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub open_tail_z: Option<(f64, f64)>,
    pub lambda2: f64,
    /// 1 / (1 - lambda_2).
    pub mfpt_from_lambda2: f64,
    pub power_iterations: usize,
    /// Policy iteration's sweeps (the optimal policy): each a greedy update and an exact
    /// evaluation; it stops when no node's action changes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweeps: Option<usize>,
    pub nodes: usize,
    pub cells: usize,
    /// Probability per stride of a next state beyond the mesh (absorbed as a fall), in the
    /// quasi-stationary regime (weighted by the QSD).
    pub outside_mesh: f64,
    /// On the mesh twice as fine: its MFPT and |log10 change|.
    pub mfpt_fine: Option<f64>,
    pub log10_change: Option<f64>,
    pub monte_carlo: Option<MonteCarlo>,
    /// |chain - MC| / MC, and whether the two agree (`mc_agrees`).
    pub mc_relative_error: Option<f64>,
    pub agrees: Option<bool>,
    /// The quasi-stationary distribution's mean apex height and the policy's angle at the start.
    pub qsd_mean_z: f64,
    pub theta_at_start: f64,
    /// P(T > 1000) from the start apex, read off the chain's survival curve (beside Tables 4-6's
    /// 1000-stride survival), and the median strides to the fall; absent where the curves did not
    /// settle (`absorption`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub survival_1000: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub median_strides: Option<f64>,
}

/// An MFPT study's answer: a row per sigma and policy, and the chains' node values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MfptReport {
    pub energy: f64,
    pub theta_fixed: f64,
    pub mesh: Mesh,
    pub rows: Vec<MfptRow>,
    /// Per row: mesh heights, MFPT per node, the quasi-stationary distribution, the policy.
    pub curves: Vec<MfptCurve>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MfptCurve {
    pub sigma: f64,
    pub policy: PolicyKind,
    pub z: Vec<f64>,
    pub mfpt: Vec<f64>,
    pub qsd: Vec<f64>,
    pub theta: Vec<f64>,
}

/// Whether a Monte Carlo agrees with the chain's MFPT: without censoring, the mean within 5 %
/// or the 95 % interval; with episodes still standing at `max_strides` (the mean is then only a
/// lower bound), the count of falls within 1.96 sqrt(expected) + 0.5 of the chain's expected
/// count episodes (1 - exp(-max_strides / MFPT)) (a fall time near-exponential, as it is once the
/// MFPT is many strides; where the MFPT is far beyond the episodes' strides that is 0 falls).
pub fn mc_agrees(mfpt: f64, mc: &crate::analysis::robustness::metastability::MonteCarlo) -> bool {
    if mc.censored == 0 {
        return (mfpt - mc.mean).abs() <= (0.05 * mc.mean).max(mc.high - mc.mean);
    }
    let expected = mc.episodes as f64 * -(-(mc.max_strides as f64) / mfpt).exp_m1();
    let falls = (mc.episodes - mc.censored) as f64;
    (falls - expected).abs() <= 1.96 * expected.sqrt() + 0.5
}

/// What every unit of an MFPT study shares (`MfptConfig::setup`).
#[derive(Debug, Clone, Copy)]
pub struct MfptSetup {
    pub model: Model,
    pub settings: Settings,
    /// The fixed touchdown angle (`MfptConfig::fixed_theta`).
    pub theta: f64,
    pub energy: f64,
    pub mesh: Mesh,
}

impl MfptSetup {
    /// The report of the units' rows and curves, in unit order.
    pub fn report(&self, rows: Vec<MfptRow>, curves: Vec<MfptCurve>) -> MfptReport {
        MfptReport { energy: self.energy, theta_fixed: self.theta, mesh: self.mesh, rows, curves }
    }
}

/// Why an MFPT study could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MfptStudyError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("sigma = {sigma}, policy {policy}: {why}")]
    Chain { sigma: f64, policy: &'static str, why: MfptError },
}

impl MfptConfig {
    pub fn energy(&self) -> f64 {
        self.z + 0.5 * self.vy * self.vy
    }
    pub fn mesh(&self) -> Mesh {
        let e = self.energy();
        Mesh {
            z_min: self.z_min.unwrap_or(0.05 * e),
            z_max: self.z_max.unwrap_or(0.995 * e),
            nodes: self.nodes,
            cells: self.cells,
            span: self.span,
        }
    }
    pub fn validate(&self) -> Result<(), ParamError> {
        crate::models::apex_map::Apex::new(self.z, self.vy)?;
        if self.vy <= 0.0 {
            return Err(ParamError::new("vy", self.vy, "the start apex must move forward"));
        }
        experiment::settings(self.rtol)?;
        Model::new(ModelKind::Slip, self.k, 0.0)?;
        if self.sigmas.is_empty() || self.policies.is_empty() {
            return Err(ParamError::choice("sigmas", "give at least one sigma and one policy"));
        }
        if !self.terrains.is_empty() && !self.ground_means.is_empty() {
            return Err(ParamError::choice("terrains", "give terrains (Table 3's grounds) or ground_means, not both"));
        }
        if !self.ground_means.is_empty() && self.ground_means.len() != self.sigmas.len() {
            return Err(ParamError::choice(
                "ground_means",
                format!("give one mean per sigma ({}), or none for 0", self.sigmas.len()),
            ));
        }
        for g in self.grounds()? {
            crate::params::finite("ground_means", g.mean)?;
            let s = g.sigma;
            positive("sigmas", s)?;
            if s > 0.5 {
                return Err(ParamError::new(
                    "sigmas",
                    s,
                    "a ground height spread over half a leg length leaves no gait to study",
                ));
            }
        }
        if let Some(t) = self.theta {
            Control::slip(t).validate()?;
        }
        self.mesh().validate(self.energy())?;
        if self.max_strides == 0 {
            return Err(ParamError::new("max_strides", 0.0, "must be at least 1"));
        }
        let tables = self.policies.contains(&PolicyKind::Optimal) || self.policies.contains(&PolicyKind::Safest);
        if tables && !(2..=1000).contains(&self.actions) {
            return Err(ParamError::new(
                "actions",
                self.actions as f64,
                "the optimal policy needs 2 to 1000 touchdown angles",
            ));
        }
        self.bound().map(|_| ())
    }

    /// The chain's bound: per sigma and policy, a stride per (node, ground cell) (per action for
    /// the optimal policy), on the mesh and on the refined one; the dense LU of the larger mesh
    /// (nodes^2 numbers, `Chain::mfpt`); the Monte Carlo's episodes of at most `max_strides`.
    fn bound(&self) -> Result<Plan, ParamError> {
        let mesh = self.mesh();
        let meshes: &[Mesh] = if self.refine { &[mesh, mesh.refined()] } else { &[mesh] };
        let runs = self.units() as f64;
        // Strides per (node, ground cell): one per touchdown angle of the optimal policy, up to
        // about 100 for the deadbeat controller's solve.
        let tables = self.policies.contains(&PolicyKind::Optimal) || self.policies.contains(&PolicyKind::Safest);
        let optimal = if tables { self.actions as f64 } else { 1.0 };
        let deadbeat = if self.policies.contains(&PolicyKind::Deadbeat) { 100.0 } else { 1.0 };
        let actions = optimal.max(deadbeat);
        let nodes = self.nodes as f64;
        let mut p = Plan::units(self.units());
        // Dense solves per sigma and policy: one for a fixed policy, up to 101 for the optimal
        // one (policy iteration); each an LU of n^3 / 3 multiply-adds, counted as a stride per
        // thousand.
        let solves = if self.policies.contains(&PolicyKind::Optimal) { 101.0 } else { 1.0 };
        for m in meshes {
            let (n, cells) = (m.nodes as f64, m.cells as f64);
            // The dense LU holds one nodes x nodes matrix at a time.
            let dense = n * n * 8.0;
            if !plan::within(dense, plan::MAX_MEMORY) {
                let most = (plan::MAX_MEMORY / 8.0).sqrt();
                let (most, how) =
                    if self.refine { ((most + 1.0) / 2.0, "with refine") } else { (most, "without refine") };
                return Err(ParamError::new(
                    "nodes",
                    nodes,
                    format!(
                        "the dense MFPT solve on {} nodes would hold about {} bytes, over the limit of {}; give at most {} nodes {how}",
                        m.nodes,
                        plan::approx(dense),
                        plan::approx(plan::MAX_MEMORY),
                        most.floor()
                    ),
                ));
            }
            p.memory = p.memory.max(dense);
            p = p.work("nodes", nodes, runs * actions * n * cells, "the transition tables")?;
            p = p.work("nodes", nodes, runs * solves * n * n * n / 3e3, "the dense solves")?;
        }
        let episodes = self.episodes as f64;
        p.work("episodes", episodes, runs * episodes * self.max_strides as f64, "the Monte Carlo")
    }
}

impl super::Study for MfptConfig {
    type Error = ParamError;
    fn plan(&self) -> Result<Plan, ParamError> {
        self.validate()?;
        self.bound()
    }
}

impl MfptConfig {
    /// The fixed touchdown angle: `theta`, or the stable flat-ground gait's through (z, vy).
    pub fn fixed_theta(&self, model: &Model, settings: Settings) -> Result<f64, ParamError> {
        if let Some(t) = self.theta {
            return Ok(t);
        }
        let (g, _) = preferred_gait(
            model,
            Target { z: self.z, vy: self.vy },
            Unknowns::Theta,
            &Options::with_settings(settings),
        );
        g.map(|g| g.control.theta_td).map_err(|e| {
            ParamError::choice(
                "theta",
                format!("no gait through the start apex to take the angle from ({e}); give theta"),
            )
        })
    }

    /// What every unit of the study shares: the model, its settings, the fixed angle, the
    /// energy and the mesh.
    pub fn setup(&self) -> Result<MfptSetup, MfptStudyError> {
        self.validate()?;
        let settings = experiment::settings(self.rtol)?;
        let model = Model::new(ModelKind::Slip, self.k, 0.0)?;
        let theta = self.fixed_theta(&model, settings)?;
        Ok(MfptSetup { model, settings, theta, energy: self.energy(), mesh: self.mesh() })
    }

    /// The study's units: every (ground, policy), ground-major.
    pub fn units(&self) -> usize {
        self.ground_count() * self.policies.len()
    }

    fn ground_count(&self) -> usize {
        if self.terrains.is_empty() {
            self.sigmas.len()
        } else {
            self.terrains.len()
        }
    }

    /// The grounds, in unit order: Table 3's for `terrains`, else each sigma with its mean.
    pub fn grounds(&self) -> Result<Vec<Ground>, ParamError> {
        if self.terrains.is_empty() {
            return Ok(self
                .sigmas
                .iter()
                .enumerate()
                .map(|(i, &sigma)| Ground {
                    mean: self.ground_means.get(i).copied().unwrap_or(0.0),
                    sigma,
                    terrain: None,
                })
                .collect());
        }
        self.terrains
            .iter()
            .map(|&t| {
                let (mean, var) = crate::ground::profiles::paper_statistics(t)?;
                Ok(Ground { mean, sigma: var.sqrt(), terrain: Some(t) })
            })
            .collect()
    }

    /// Every (sigma, policy): the chain, its MFPT, lambda_2 and QSD, the refined mesh and the
    /// Monte Carlo. `tick(label)` reports progress by stage.
    pub fn run(&self, tick: &(dyn Fn(&str) + Sync)) -> Result<MfptReport, MfptStudyError> {
        let setup = self.setup()?;
        let (rows, curves) = (0..self.units()).map(|u| self.unit(&setup, u, tick)).collect::<Result<_, _>>()?;
        Ok(setup.report(rows, curves))
    }

    /// Unit `u` (`units`): one sigma and policy's row and curves.
    pub fn unit(
        &self,
        setup: &MfptSetup,
        u: usize,
        tick: &(dyn Fn(&str) + Sync),
    ) -> Result<(MfptRow, MfptCurve), MfptStudyError> {
        let MfptSetup { model, settings, theta, energy, mesh } = *setup;
        let base = Control::slip(theta);
        let ground = self.grounds()?[u / self.policies.len()];
        let (sigma, kind) = (ground.sigma, self.policies[u % self.policies.len()]);
        let sys = StochasticSlip::new(model, energy, sigma, settings)?.with_mean(ground.mean)?;
        let err = |why| MfptStudyError::Chain { sigma, policy: kind.name(), why };
        tick(&format!("sigma {sigma}, {} policy: chain", kind.name()));
        let (policy, sweeps) = match kind {
            PolicyKind::Fixed => (Policy::Fixed { theta }, None),
            PolicyKind::Deadbeat => (Policy::Deadbeat { desired: Target { z: self.z, vy: self.vy } }, None),
            PolicyKind::Optimal => {
                let actions = linspace(theta - 0.15, theta + 0.15, self.actions);
                let start = vec![theta; mesh.nodes];
                let (table, _, sweeps) =
                    optimal_policy(&sys, &mesh, &actions, &start, &|| {}, &Executor::default()).map_err(err)?;
                (Policy::Table { theta: table }, Some(sweeps))
            }
            PolicyKind::Safest => {
                let actions = linspace(theta - 0.15, theta + 0.15, self.actions);
                let (table, _) = crate::analysis::robustness::metastability::safest_policy(
                    &sys,
                    &mesh,
                    &actions,
                    theta,
                    &Executor::default(),
                )?;
                (Policy::Table { theta: table }, None)
            }
        };
        let chain = Chain::build(&sys, &mesh, &policy, &base, &|| {}, &Executor::default());
        let m = chain.mfpt().map_err(err)?;
        let (gap, qsd, iterations) = chain.quasi_stationary().map_err(err)?;
        let theta_start = match &policy {
            Policy::Fixed { theta } => *theta,
            Policy::Table { theta } => theta[mesh.nearest(self.z)],
            Policy::Deadbeat { desired } => {
                let mut db = crate::analysis::terrain::deadbeat::Deadbeat::new(&model, *desired, settings)
                    .map_err(|e| ParamError::choice("z", e.to_string()))?;
                db.control(crate::models::apex_map::Apex { t: 0.0, y: 0.0, z: self.z, vy: self.vy }, &base).theta_td
            }
        };
        let start_row = chain.start_row(&sys, self.z, self.vy, theta_start);
        let mfpt = 1.0 + start_row.iter().map(|&(k, p)| p * m[k]).sum::<f64>();
        let survival = chain.q.absorption(&[start_row], &Iterations::default(), &Executor::default()).ok();
        tick(&format!("sigma {sigma}, {} policy: span doubled", kind.name()));
        let wide_mesh = Mesh { span: (2.0 * mesh.span).min(TAIL_END / 2.0), ..mesh };
        let wide = Chain::build(&sys, &wide_mesh, &policy, &base, &|| {}, &Executor::default());
        let mfpt_span2 = wide.mfpt_from(&sys, &wide.mfpt().map_err(err)?, self.z, self.vy, theta_start);
        let qsd_max = qsd.iter().copied().fold(0.0, f64::max);
        let start_on_qsd = qsd[mesh.nearest(self.z)] >= QSD_SUPPORT * qsd_max;
        let why = unresolved(mfpt, mfpt_span2, 1.0 / gap, start_on_qsd);
        let (mfpt_fine, log10_change) = if self.refine {
            tick(&format!("sigma {sigma}, {} policy: refined mesh", kind.name()));
            let fine_mesh = mesh.refined();
            let fine_policy = match &policy {
                // The table on the fine mesh: each fine node takes its coarse node's angle.
                Policy::Table { theta } => {
                    Policy::Table { theta: (0..fine_mesh.nodes).map(|i| theta[mesh.nearest(fine_mesh.z(i))]).collect() }
                }
                p => p.clone(),
            };
            let fine = Chain::build(&sys, &fine_mesh, &fine_policy, &base, &|| {}, &Executor::default());
            let mf = fine.mfpt().map_err(err)?;
            let v = fine.mfpt_from(&sys, &mf, self.z, self.vy, theta_start);
            (Some(v), Some((v.log10() - mfpt.log10()).abs()))
        } else {
            (None, None)
        };
        let mc = (self.episodes > 0 && mfpt <= self.mc_max_mfpt).then(|| {
            tick(&format!("sigma {sigma}, {} policy: Monte Carlo", kind.name()));
            monte_carlo(
                &sys,
                &policy,
                &mesh,
                &base,
                self.z,
                self.vy,
                self.episodes,
                self.max_strides,
                self.seed,
                &|| {},
                &Executor::default(),
            )
        });
        let mc_relative_error = mc.map(|mc| (mfpt - mc.mean).abs() / mc.mean);
        let agrees = mc.map(|mc| mc_agrees(mfpt, &mc));
        let open: Vec<f64> = (0..mesh.nodes).filter(|&i| chain.open_tail[i]).map(|i| mesh.z(i)).collect();
        let total: f64 = qsd.iter().sum();
        let qsd_mean_z = (0..mesh.nodes).map(|i| qsd[i] * mesh.z(i)).sum::<f64>() / total.max(f64::MIN_POSITIVE);
        let row = MfptRow {
            sigma,
            ground_mean: ground.mean,
            terrain: ground.terrain,
            policy: kind,
            mfpt,
            resolved: why.is_none(),
            unresolved: why,
            mfpt_span2,
            open_tail_nodes: open.len(),
            open_tail_z: open.first().zip(open.last()).map(|(a, b)| (*a, *b)),
            lambda2: 1.0 - gap,
            mfpt_from_lambda2: 1.0 / gap,
            power_iterations: iterations,
            sweeps,
            nodes: mesh.nodes,
            cells: mesh.cells,
            outside_mesh: qsd.iter().zip(&chain.outside).map(|(p, o)| p * o).sum::<f64>()
                / total.max(f64::MIN_POSITIVE),
            mfpt_fine,
            log10_change,
            monte_carlo: mc,
            mc_relative_error,
            agrees,
            qsd_mean_z,
            theta_at_start: theta_start,
            survival_1000: survival.as_ref().map(|a| a.survival_at(0, 1000)),
            median_strides: survival.as_ref().map(|a| a.quantile(0, 0.5)),
        };
        let curve = MfptCurve {
            sigma,
            policy: kind,
            z: (0..mesh.nodes).map(|i| mesh.z(i)).collect(),
            mfpt: m,
            qsd,
            theta: chain.theta.clone(),
        };
        Ok((row, curve))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::robustness::metastability::MonteCarlo;

    /// Table 3's ground for terrain 4 (mean 0.06568, variance 0.002277): the row says so, and the
    /// chain agrees with its Monte Carlo there; without the mean (sigma alone) the MFPT differs.
    #[test]
    fn a_paper_terrains_ground_law_runs_with_its_mean() {
        let base = MfptConfig {
            policies: vec![PolicyKind::Fixed],
            nodes: 300,
            cells: 100,
            episodes: 1000,
            ..Default::default()
        };
        let with = MfptConfig { terrains: vec![4], ..base.clone() };
        let r = with.run(&|_| {}).unwrap();
        let row = &r.rows[0];
        assert_eq!(row.terrain, Some(4));
        assert!((row.ground_mean - 0.06568).abs() < 1e-12 && (row.sigma - 0.002277f64.sqrt()).abs() < 1e-12);
        assert_eq!(row.agrees, Some(true), "{row:?}");
        let without = MfptConfig { sigmas: vec![row.sigma], episodes: 0, ..base.clone() }.run(&|_| {}).unwrap();
        // 37.2 strides without the mean, 53.5 with it (nodes 300 x cells 100).
        assert!((without.rows[0].mfpt / row.mfpt - 1.0).abs() > 0.2, "{} {}", without.rows[0].mfpt, row.mfpt);
        let both = MfptConfig { terrains: vec![4], ground_means: vec![0.0], ..base };
        assert!(both.validate().unwrap_err().to_string().contains("terrains"));
    }

    /// vibly's safest action as a policy of the study: it outlives the fixed angle by far at sigma
    /// 0.06 (about 3,000 strides against 16 on the default mesh) and its Monte Carlo agrees.
    #[test]
    fn the_safest_action_policy_runs_and_agrees_with_its_monte_carlo() {
        let c = MfptConfig {
            sigmas: vec![0.06],
            policies: vec![PolicyKind::Fixed, PolicyKind::Safest],
            nodes: 300,
            cells: 100,
            episodes: 300,
            mc_max_mfpt: 1e4,
            ..Default::default()
        };
        let r = c.run(&|_| {}).unwrap();
        let (fixed, safest) = (&r.rows[0], &r.rows[1]);
        assert_eq!(safest.policy, PolicyKind::Safest);
        assert!(safest.mfpt > 50.0 * fixed.mfpt, "{} vs {}", safest.mfpt, fixed.mfpt);
        assert_eq!(safest.agrees, Some(true), "{safest:?}");
        assert_eq!(PolicyKind::parse("safest").unwrap(), PolicyKind::Safest);
    }

    /// C7's clauses, each failing alone (NaN never passes).
    #[test]
    fn unresolved_names_the_first_failing_clause() {
        assert_eq!(unresolved(3.1239e39, 3.1194e39, 3.1269e39, true), None);
        assert_eq!(unresolved(f64::INFINITY, 1.0, 1.0, true), Some(Unresolved::NotFinite));
        assert_eq!(unresolved(100.0, 103.0, 100.0, true), Some(Unresolved::SpanSensitive));
        assert_eq!(unresolved(100.0, f64::NAN, 100.0, true), Some(Unresolved::SpanSensitive));
        assert_eq!(unresolved(100.0, 101.0, 94.0, true), Some(Unresolved::Lambda2Disagrees));
        // C10: a short MFPT is judged by its Monte Carlo, not by lambda_2.
        assert_eq!(unresolved(2.78, 2.78, 9.15, true), None);
        // Off the distribution's support, lambda_2 says nothing about the start.
        assert_eq!(unresolved(100.0, 101.0, 9.0, false), None);
    }

    /// A censored Monte Carlo agrees by its count of falls: 40 episodes of 1e5 strides with no
    /// fall agree with an MFPT of 3e39 (expected 1e-33 falls) and not with one of 1e5 (expected
    /// 25); an uncensored one by its mean.
    #[test]
    fn censored_monte_carlo_agrees_by_its_falls() {
        let standing = MonteCarlo { episodes: 40, mean: 1e5, low: 1e5, high: 1e5, censored: 40, max_strides: 100_000 };
        assert!(mc_agrees(3.1e39, &standing));
        assert!(mc_agrees(1e9, &standing));
        assert!(!mc_agrees(1e5, &standing));
        let fell = MonteCarlo { episodes: 1000, mean: 16.2, low: 15.5, high: 16.8, censored: 0, max_strides: 100_000 };
        assert!(mc_agrees(16.0, &fell) && !mc_agrees(20.0, &fell));
    }
}
