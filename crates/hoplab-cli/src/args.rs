//! Flags shared by every command that runs a SLIP-family model, in the papers' words.

use anyhow::Result;
use clap::Args;
use hoplab::models::{Model, ModelKind};
use hoplab::study::gaits::ApexConfig;
use hoplab::study::grid::GridSize;
use hoplab::study::sweep::TerrainSet;

/// `--model`: a model name of paper 2 (`ModelKind`'s own spelling, listed in `--help`).
pub fn model_parser() -> impl clap::builder::TypedValueParser<Value = ModelKind> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(ModelKind::ALL.map(|k| k.name())).try_map(|s| s.parse::<ModelKind>())
}

/// The model and its leg: all quantities non-dimensional (paper 2, Table 1): lengths in leg rest
/// lengths r0, time in sqrt(r0/g), speeds in sqrt(g r0).
#[derive(Debug, Clone, Args)]
pub struct LegArgs {
    /// Spring-mass template: slip (conservative), dissipative-slip (eqs. 5-6), active-slip
    /// (Sect. 2.2), td-slip (Sect. 2.3, hip torque), md-slip (Sect. 3, closed-form stance).
    #[arg(long, value_parser = model_parser())]
    pub model: ModelKind,
    /// Leg stiffness k = k_phys r0 / (m g) (paper 2 uses 36).
    #[arg(long, default_value_t = 36.0, allow_negative_numbers = true)]
    pub k: f64,
    /// Leg damping c = c_phys sqrt(r0/g) / m. Default: 0 for slip and active-slip, 0.96 (damping
    /// ratio 0.08, as in paper 2 Sect. 4.1) for dissipative-slip, td-slip and md-slip.
    #[arg(long, allow_negative_numbers = true)]
    pub c: Option<f64>,
    /// Relative and absolute tolerance of the stance integrator.
    #[arg(long, default_value_t = 1e-12)]
    pub rtol: f64,
}

impl LegArgs {
    /// The model, its damping and the integrator settings, validated.
    pub fn build(&self) -> Result<(ModelKind, Model, f64, hoplab::hybrid::Settings)> {
        let (model, c, settings) =
            hoplab::study::gaits::leg(self.model, self.k, self.c, self.rtol).map_err(flag_error)?;
        Ok((self.model, model, c, settings))
    }
}

/// Model, initial apex and control flags.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    #[command(flatten)]
    pub leg: LegArgs,
    /// Initial apex height z_a above the ground (leg rest length is 1).
    #[arg(long, allow_negative_numbers = true)]
    pub z: f64,
    /// Initial apex horizontal speed ydot_a (positive = forward).
    #[arg(long, allow_negative_numbers = true)]
    pub vy: f64,
    /// Touchdown angle theta_td [rad] from the vertical, positive when the foot lands ahead of the
    /// hip (by sin(theta_td)); must lie in (-pi/2, pi/2).
    #[arg(long, allow_negative_numbers = true)]
    pub theta: f64,
    /// TD-SLIP constant touchdown parameter alpha (eq. 10: tau0 = alpha / thetadot_td).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub alpha: f64,
    /// MD-SLIP radial control parameter C0 (eq. 13); 0 with C1 = 0 gives a symmetric gait.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub c0: f64,
    /// MD-SLIP angular control parameter C1 (eq. 20).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub c1: f64,
    /// Ground under the foot: "flat", a terrain of paper 2 (1-7), or a file: FILE.json holding a
    /// profile ({"kind": "harmonics", "mean": .., "period": .., "terms": [[n, amplitude, phase], ..]}
    /// or {"kind": "table", "y": [..], "height": [..], "periodic": true}), or FILE.csv with columns
    /// y,height (linear interpolation, constant beyond its ends). Heights in leg rest lengths.
    #[arg(long, default_value = "flat")]
    pub terrain: String,
}

impl ModelArgs {
    /// The apex study the flags describe, for `strides` strides.
    pub fn config(&self, strides: usize) -> ApexConfig {
        ApexConfig {
            kind: None,
            title: None,
            description: None,
            model: self.leg.model,
            k: self.leg.k,
            c: self.leg.c,
            rtol: self.leg.rtol,
            z: self.z,
            vy: self.vy,
            theta: self.theta,
            alpha: self.alpha,
            c0: self.c0,
            c1: self.c1,
            strides,
            terrain: self.terrain.parse().unwrap_or_default(),
        }
    }
}

/// Flags of the rough-terrain sweeps (`rough-sweep`, `deadbeat`): paper 2, Sect. 5.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// Models, comma-separated: slip (c = 0), td-slip and md-slip (damping --c).
    #[arg(long, default_value = "slip,td-slip,md-slip")]
    pub models: String,
    /// Terrains of paper 2 (Fig. 11, Table 3): a range "1-7", a list "2,3,5" or one number
    /// (default: 1-7 for rough-sweep, 2-7 for deadbeat, as in Tables 4-7).
    #[arg(long)]
    pub terrains: Option<String>,
    /// Initial conditions as NZxNVY: z_a in [1.01, 2] by ydot_a in [0.032, 3.2] (paper: 100x100).
    #[arg(long, default_value = "100x100")]
    pub grid: String,
    /// Strides on each terrain (paper: 1000).
    #[arg(long, default_value_t = 1000)]
    pub steps: usize,
    /// Leg stiffness k (paper 2, Sect. 5.1: 36).
    #[arg(long, default_value_t = 36.0, allow_negative_numbers = true)]
    pub k: f64,
    /// Leg damping c of td-slip and md-slip (paper 2, Sect. 5.1: 0.96); slip is conservative.
    #[arg(long, default_value_t = 0.96, allow_negative_numbers = true)]
    pub c: f64,
    /// Integrator tolerance (relative and absolute), used for the gaits and the runs alike.
    #[arg(long, default_value_t = 1e-10)]
    pub rtol: f64,
    /// Output folder (chunks/, sweep.json, tables, plots).
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// Continue an interrupted sweep in --out (or merge the chunks of finished shards).
    #[arg(long)]
    pub resume: bool,
    /// Compute only shard i of N (0 <= i < N), e.g. a Slurm array task: --shard $SLURM_ARRAY_TASK_ID/N.
    #[arg(long)]
    pub shard: Option<String>,
    /// Initial conditions per chunk file.
    #[arg(long, default_value_t = 50)]
    pub chunk: usize,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// The MD-SLIP gait each cell holds: `symmetric` (C0 = C1 = 0) or `optimal` (eq. 43's
    /// minimum of max |lambda|, as `hoplab optimize-gait`; the symmetric gait where no member of
    /// the family is stable).
    #[arg(long, default_value = "symmetric", value_name = "symmetric|optimal")]
    pub md_gait: hoplab::analysis::gaits::fixed_point::MdGait,
    /// The control precision of the TD-SLIP gaits: each cell's (theta_td, alpha) rounded to the
    /// nearest multiple of this [rad] (0: as solved, to ~1e-12).
    #[arg(long, default_value_t = 0.0)]
    pub td_precision: f64,
    /// A terrain profile to run beside (or, without --terrains, instead of) the paper's, in the
    /// format `hoplab apex --terrain` reads (FILE.json: harmonics, table or spectral, e.g. from
    /// `hoplab terrain --id 2 --wavelength 2 --save FILE.json`; FILE.csv: y,height). Repeatable;
    /// the profiles are terrains 8, 9, ... of the tables, and their data go into the sweep's
    /// manifest.
    #[arg(long, value_name = "FILE")]
    pub terrain_file: Vec<std::path::PathBuf>,
}

impl SweepArgs {
    /// `--models slip,td-slip,md-slip`.
    pub fn models(&self) -> Result<Vec<ModelKind>> {
        self.models
            .split(',')
            .map(|name| {
                name.parse::<ModelKind>().map_err(|_| {
                    anyhow::anyhow!(
                        "--models: {:?} is not one of slip, td-slip, md-slip (the models of paper 2, Sect. 5)",
                        name.trim()
                    )
                })
            })
            .collect()
    }
    /// `--terrains`, when given (none with `--terrain-file` alone: the files only).
    pub fn terrains(&self) -> Result<Option<TerrainSet>> {
        if self.terrains.is_none() && !self.terrain_file.is_empty() {
            return Ok(Some(TerrainSet(Vec::new())));
        }
        self.terrains
            .as_deref()
            .map(|t| t.parse::<TerrainSet>().map_err(|e| anyhow::anyhow!("--terrains {}", e.why)))
            .transpose()
    }
    /// The profiles of `--terrain-file`, read and checked.
    pub fn terrain_profiles(&self) -> Result<Vec<hoplab::ground::Profile>> {
        self.terrain_file
            .iter()
            .map(|f| {
                hoplab::study::gaits::Terrain::Name(f.display().to_string())
                    .profile()
                    .map_err(|e| anyhow::anyhow!("--terrain-file {}", e.why))
            })
            .collect()
    }
    pub fn grid(&self) -> Result<GridSize> {
        parse_grid(&self.grid)
    }
    /// Where the sweep goes and how it runs.
    pub fn run(&self) -> Result<crate::sweep_store::Run<'_>> {
        crate::sweep_store::Run::flags(&self.out, self.resume, self.shard.as_deref(), self.threads)
    }
}

/// A config's check as a command-line error: `--field ...`, the flag spelled with dashes.
pub fn flag_error(e: hoplab::params::ParamError) -> anyhow::Error {
    let text = e.to_string();
    anyhow::anyhow!("--{}{}", e.field.replace('_', "-"), &text[e.field.len()..])
}

/// `--grid NZxNVY` (also `--cells`).
pub fn parse_grid(s: &str) -> Result<GridSize> {
    s.parse::<GridSize>().map_err(|e| anyhow::anyhow!("--{e}"))
}
