//! `hoplab terrain`: one terrain of paper 2 (Sect. 5.1): its statistics beside Table 3, its
//! profile (Fig. 11) and its Welch PSD (Fig. 12), and its bounds (slope, curvature) that the
//! contact search and the body-clearance checks use. With `--wavelength`, a spectral terrain of
//! the same moments instead (`ground::spectral`); `--save` writes the profile for the sweeps'
//! `--terrain-file`.

use crate::plot::{self, Panel, Series};
use anyhow::{Context, Result};
use clap::Args;
use hoplab::ground::profiles::{Profile, PAPER_PERIOD, TABLE_3};
use hoplab::ground::spectral::{Spectral, SpectralSpec};
use hoplab::ground::spectrum::terrain_psd;
use hoplab::ground::Terrain;
use hoplab::report::slip_figures::psd_points;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct TerrainArgs {
    /// Terrain number of paper 2 (1 flat, 2-7 rough; Fig. 11).
    #[arg(long)]
    pub id: usize,
    /// Write the profile and PSD plots (PNG and SVG) and the profile as CSV into this folder.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// A spectral terrain with terrain --id's Table 3 mean and variance instead (2-7; 3, 5, 7
    /// are 2, 4, 6 of the same draw doubled): the centre wavelength of its Gaussian spectrum [r0].
    #[arg(long)]
    pub wavelength: Option<f64>,
    /// The spectrum's standard deviation in wavenumber over its centre.
    #[arg(long, default_value_t = 0.3, requires = "wavelength")]
    pub bandwidth: f64,
    /// Record length = period of the spectral terrain [r0] (paper terrains: 10).
    #[arg(long, default_value_t = PAPER_PERIOD, requires = "wavelength")]
    pub record: f64,
    /// Seed and member of the spectral terrain's random phases.
    #[arg(long, default_value_t = 1, requires = "wavelength")]
    pub seed: u64,
    #[arg(long, default_value_t = 0, requires = "wavelength")]
    pub member: u64,
    /// Write the profile as JSON to this file (what `rough-sweep --terrain-file`, `deadbeat
    /// --terrain-file` and `apex --terrain` read).
    #[arg(long, value_name = "FILE.json")]
    pub save: Option<PathBuf>,
}

pub fn run(args: &TerrainArgs) -> Result<()> {
    let mut p = Profile::paper(args.id).map_err(|e| anyhow::anyhow!("--id = {}: {}", args.id, e.why))?;
    let mut period = PAPER_PERIOD;
    if let Some(wavelength) = args.wavelength {
        let spec = SpectralSpec {
            terrain: args.id,
            wavelength,
            bandwidth: args.bandwidth,
            record: args.record,
            seed: args.seed,
            member: args.member,
        };
        // The spec's fields are the flags, but for its terrain (--id).
        let s = Spectral::new(spec).map_err(|e| match e.field {
            "terrain" => anyhow::anyhow!("--id = {}: {}", args.id, e.why),
            _ => anyhow::anyhow!("--{e}"),
        })?;
        period = s.period();
        p = Profile::Spectral(s);
    }
    let (mean, variance, power) = p.moments();
    let (pm, pv, pp) = TABLE_3[args.id - 1];
    let b = p.bounds();
    let summary = serde_json::json!({
        "id": args.id,
        "mean": mean,
        "variance": variance,
        "average_power": power,
        "period": if args.id == 1 { serde_json::Value::Null } else { period.into() },
        "paper_table_3": {"mean": pm, "variance": pv, "average_power": pp},
        "max_height": b.max_height,
        "max_slope": b.max_slope,
        "max_curvature": b.max_curvature,
        "profile": p,
    });
    if let Some(file) = &args.save {
        crate::sweep_store::write_atomic(file, serde_json::to_string_pretty(&p)?.as_bytes())
            .with_context(|| format!("--save {}", file.display()))?;
    }
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir)?;
        let shown = period.min(4.0 * PAPER_PERIOD);
        let pts: Vec<(f64, f64)> = (0..=2000)
            .map(|k| {
                let y = shown * k as f64 / 2000.0;
                (y, p.height(y))
            })
            .collect();
        let mut csv = String::from("y,height\n");
        for (y, h) in &pts {
            csv += &format!("{y},{h}\n");
        }
        crate::sweep_store::write_atomic(&dir.join(format!("terrain-{}.csv", args.id)), csv.as_bytes())?;
        let mut panels = vec![Panel {
            title: match args.wavelength {
                None => format!("Terrain {} of paper 2 (Fig. 11): one period", args.id),
                Some(w) => format!("Spectral terrain, terrain {}'s moments, wavelength {w}: {shown} r0", args.id),
            },
            x_label: "y [r0]".into(),
            y_label: "height [r0]".into(),
            series: vec![Series::line("height", plot::BLUE, pts)],
            equal_aspect: false,
        }];
        if args.id > 1 {
            let psd = terrain_psd(&p).map_err(|e| anyhow::anyhow!(e))?;
            let pts = psd_points(&psd);
            panels.push(Panel {
                title: "Welch PSD (Fig. 12)".into(),
                x_label: "spatial frequency [1/r0]".into(),
                y_label: "log10 PSD [r0^2 / (1/r0)]".into(),
                series: vec![Series::line("PSD", plot::ORANGE, pts)],
                equal_aspect: false,
            });
        }
        let files = plot::save(dir, &format!("terrain-{}", args.id), &panels, 1, (1000, 900))?;
        if !args.json {
            for f in files {
                outln!("wrote {}", f.display());
            }
        }
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        let what = if args.wavelength.is_some() { "spectral terrain of terrain" } else { "terrain" };
        outln!("{what} {}: mean {mean:.5} (Table 3: {pm:.5}), variance {variance:.5} ({pv:.5}), average power {power:.5} ({pp:.5}); period {period}; max slope {:.3}", args.id, b.max_slope);
        if let Some(f) = &args.save {
            outln!("wrote {}", f.display());
        }
    }
    Ok(())
}
