//! Flags shared by every command that runs a SLIP-family model, in the papers' words.

use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use hoplab::analysis::Apex;
use hoplab::experiment;
use hoplab::models::{Control, Model, ModelKind};

/// The spring-mass templates of paper 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelName {
    /// Conservative SLIP: point mass on a massless spring leg, no damping (c = 0).
    Slip,
    /// Dissipative SLIP (eqs. 5-6): leg spring with parallel damping c.
    DissipativeSlip,
    /// Active SLIP (Sect. 2.2): series leg actuator enforcing thetadot = A cos(theta) + c1 (eq. 9).
    ActiveSlip,
    /// TD-SLIP (Sect. 2.3): dissipative SLIP with hip torque tau0 (1 - t/t_f), tau0 = alpha/thetadot_td.
    TdSlip,
    /// MD-SLIP (Sect. 3): leg actuator (eq. 13) and hip torque (eq. 21), closed-form stance.
    MdSlip,
}

impl From<ModelName> for ModelKind {
    fn from(m: ModelName) -> Self {
        match m {
            ModelName::Slip => ModelKind::Slip,
            ModelName::DissipativeSlip => ModelKind::DissipativeSlip,
            ModelName::ActiveSlip => ModelKind::ActiveSlip,
            ModelName::TdSlip => ModelKind::TdSlip,
            ModelName::MdSlip => ModelKind::MdSlip,
        }
    }
}

/// The model and its leg: all quantities non-dimensional (paper 2, Table 1): lengths in leg rest
/// lengths r0, time in sqrt(r0/g), speeds in sqrt(g r0).
#[derive(Debug, Clone, Args)]
pub struct LegArgs {
    /// Spring-mass template.
    #[arg(long, value_enum)]
    pub model: ModelName,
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
        let kind: ModelKind = self.model.into();
        let flag = |e| anyhow::anyhow!("--{e}");
        let (model, c) = experiment::model(kind, self.k, self.c).map_err(flag)?;
        Ok((kind, model, c, experiment::settings(self.rtol).map_err(flag)?))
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

/// The ground named by `--terrain`.
pub fn parse_terrain(spec: &str) -> Result<hoplab::ground::Profile> {
    use hoplab::ground::profiles::{Profile, Table};
    let spec = spec.trim();
    if spec == "flat" {
        return Ok(Profile::Flat);
    }
    if let Ok(i) = spec.parse::<usize>() {
        return Profile::paper(i).map_err(|e| anyhow::anyhow!("--terrain {i}: {}", e.why));
    }
    let path = std::path::Path::new(spec);
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("--terrain {spec}: not flat, 1-7 or a readable file ({e})"))?;
    let profile = match path.extension().and_then(|e| e.to_str()) {
        Some("json") => serde_json::from_str::<Profile>(&text)
            .map_err(|e| anyhow::anyhow!("--terrain {spec}: not a terrain profile: {e}"))?,
        Some("csv") => {
            let mut r = csv::Reader::from_reader(text.as_bytes());
            let (mut y, mut height) = (Vec::new(), Vec::new());
            for (i, rec) in r.deserialize::<(f64, f64)>().enumerate() {
                let (a, b) = rec.map_err(|e| {
                    anyhow::anyhow!("--terrain {spec}: row {}: {e} (expected a header, then y,height numbers)", i + 2)
                })?;
                y.push(a);
                height.push(b);
            }
            Profile::Table(Table { y, height, periodic: false })
        }
        _ => bail!("--terrain {spec}: give a .json profile or a .csv table of y,height"),
    };
    profile.validate().map_err(|e| anyhow::anyhow!("--terrain {spec}: {e}"))?;
    Ok(profile)
}

/// A validated run set-up.
pub struct Setup {
    pub kind: ModelKind,
    pub model: Model,
    pub control: Control,
    pub apex: Apex,
    pub k: f64,
    pub c: f64,
    pub settings: hoplab::hybrid::Settings,
    pub terrain: hoplab::ground::Profile,
}

impl ModelArgs {
    pub fn setup(&self) -> Result<Setup> {
        let (kind, model, c, settings) = self.leg.build()?;
        let control = experiment::control(kind, self.theta, self.alpha, self.c0, self.c1)
            .map_err(|e| anyhow::anyhow!("--{e}"))?;
        let apex = Apex::new(self.z, self.vy).map_err(|e| anyhow::anyhow!("--{e}"))?;
        let reach = self.theta.cos();
        if self.z <= reach {
            bail!(
                "--z = {}: the apex is below the leg's reach (the foot touches the ground at z = cos(theta) = {reach:.6}); raise --z above {reach:.6} or lean the leg more (--theta)",
                self.z
            );
        }
        let terrain = parse_terrain(&self.terrain)?;
        Ok(Setup { kind, model, control, apex, k: self.leg.k, c, settings, terrain })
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
}

/// Parses "1-7", "2,3,5" or "4" into terrain numbers of paper 2.
pub fn parse_terrains(s: &str) -> Result<Vec<usize>> {
    experiment::terrains(s).map_err(|e| anyhow::anyhow!("--terrains {}", e.why))
}

/// Parses "slip,td-slip,md-slip".
pub fn parse_models(s: &str) -> Result<Vec<ModelKind>> {
    let mut out = Vec::new();
    for name in s.split(',').map(str::trim) {
        let kind = match name {
            "slip" => ModelKind::Slip,
            "td-slip" => ModelKind::TdSlip,
            "md-slip" => ModelKind::MdSlip,
            _ => bail!("--models: {name:?} is not one of slip, td-slip, md-slip (the models of paper 2, Sect. 5)"),
        };
        if !out.contains(&kind) {
            out.push(kind);
        }
    }
    Ok(out)
}

/// A validated sweep set-up.
pub struct SweepSetup {
    pub models: Vec<(ModelKind, Model)>,
    pub terrains: Vec<usize>,
    pub grid: hoplab::analysis::stability_map::Grid,
    pub settings: hoplab::hybrid::Settings,
    pub shard: Option<crate::sweep_store::Shard>,
}

impl SweepSetup {
    /// The paper terrains of the sweep, by number.
    pub fn profiles(&self) -> Result<Vec<(usize, hoplab::ground::Profile)>> {
        self.terrains
            .iter()
            .map(|&i| hoplab::ground::Profile::paper(i).map(|p| (i, p)).map_err(|e| anyhow::anyhow!("--terrains: {e}")))
            .collect()
    }

    /// Unit `u` of the sweep (models outer, grid cells inner): the model, the cell's indices and
    /// its apex.
    pub fn unit(&self, u: usize) -> (&(ModelKind, Model), usize, usize, hoplab::analysis::fixed_point::Target) {
        let cells = self.grid.cells();
        let cell = u % cells;
        let (iz, ivy) = (cell / self.grid.nvy, cell % self.grid.nvy);
        (
            &self.models[u / cells],
            iz,
            ivy,
            hoplab::analysis::fixed_point::Target { z: self.grid.z(iz), vy: self.grid.vy(ivy) },
        )
    }

    /// The sweep's store: its manifest holds every parameter that defines the result, plus `extra`.
    pub fn spec(&self, a: &SweepArgs, name: &'static str, extra: serde_json::Value) -> crate::sweep_store::Spec {
        let mut manifest = serde_json::json!({
            "command": name,
            "hoplab": env!("CARGO_PKG_VERSION"),
            "models": self.models.iter().map(|m| m.0.name()).collect::<Vec<_>>(),
            "terrains": self.terrains,
            "grid": self.grid,
            "steps": a.steps,
            "k": a.k,
            "c": a.c,
            "rtol": a.rtol,
            "chunk": a.chunk,
        });
        if let (Some(m), Some(e)) = (manifest.as_object_mut(), extra.as_object()) {
            m.extend(e.clone());
        }
        crate::sweep_store::Spec {
            name,
            out: a.out.clone(),
            manifest,
            units: self.models.len() * self.grid.cells(),
            chunk: a.chunk,
            resume: a.resume,
            shard: self.shard,
        }
    }
}

impl SweepArgs {
    pub fn setup(&self, default_terrains: &str) -> Result<SweepSetup> {
        let models = parse_models(&self.models)?
            .into_iter()
            .map(|kind| {
                experiment::sweep_model(kind, self.k, self.c).map(|m| (kind, m)).map_err(|e| anyhow::anyhow!("--{e}"))
            })
            .collect::<Result<Vec<_>>>()?;
        let (nz, nvy) = crate::commands::stability_map::parse_grid(&self.grid)?;
        let settings = experiment::settings(self.rtol).map_err(|e| anyhow::anyhow!("--{e}"))?;
        if self.steps == 0 {
            bail!("--steps 0: give at least one stride (paper: 1000)");
        }
        if self.chunk == 0 {
            bail!("--chunk 0: give at least one initial condition per chunk");
        }
        if let Some(t) = self.threads {
            if t == 0 {
                bail!("--threads 0: give at least one thread");
            }
        }
        Ok(SweepSetup {
            models,
            terrains: parse_terrains(self.terrains.as_deref().unwrap_or(default_terrains))?,
            grid: hoplab::analysis::rough_terrain::paper_grid(nz, nvy),
            settings,
            shard: self.shard.as_deref().map(crate::sweep_store::parse_shard).transpose()?,
        })
    }
}
