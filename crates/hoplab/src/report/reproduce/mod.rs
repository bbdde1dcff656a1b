//! `hoplab reproduce`: a registry of reproductions of the papers' figures and tables, written to
//! DIR/report.md with the figures beside it. Each entry states the paper's item, the parameters,
//! our numbers, and the paper's numbers or claims where it states them.

use crate::analysis::gaits::trajectory::{simulate, Trajectory};
use crate::ground::Flat;
use crate::hybrid::Settings;
use crate::models::apex_map::Apex;
use crate::models::{Control, Model, ModelKind};
use crate::report::output::Output;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

mod paper1;
mod paper2;
mod robustness;

/// Context handed to every entry: the report's folder, the mode, and the front end's writer of
/// figures and tables.
pub struct Ctx<'a> {
    pub dir: PathBuf,
    pub full: bool,
    pub out: &'a dyn Output,
    /// The sweeps stop after this many chunks (the interruption tests' hook; None: run all).
    pub stop_after_chunks: Option<usize>,
}

/// A check of ours against the paper: what, our value, the paper's value or claim, verdict.
pub struct Check {
    pub what: String,
    pub ours: String,
    pub paper: String,
    pub pass: bool,
}

/// What an entry produced.
#[derive(Default)]
pub struct Outcome {
    pub parameters: String,
    pub body: String,
    pub figures: Vec<String>,
    pub checks: Vec<Check>,
}

pub struct Entry {
    pub id: &'static str,
    pub item: &'static str,
    pub title: &'static str,
    pub run: fn(&Ctx) -> Result<Outcome>,
}

/// All registered reproductions, in paper order.
pub fn registry() -> Vec<Entry> {
    vec![
        Entry {
            id: "paper1-fig2",
            item: "Paper 1, Fig. 2 (Sect. 2)",
            title: "The Simple Model on rigid ground: Raibert's controller and MP",
            run: paper1::paper1_fig2,
        },
        Entry {
            id: "paper1-fig4",
            item: "Paper 1, Fig. 4 and eqs. 18-22",
            title: "Viscoplastic impact of a 1 kg ball dropped from 0.5 m on k_g = 8e4 N/m, for several lambda",
            run: paper1::paper1_fig4,
        },
        Entry {
            id: "paper1-fig5-6",
            item: "Paper 1, Figs. 5-6 and eq. 20",
            title: "The falling two-body system on stiff viscoplastic ground: recompressions and remaining compression",
            run: paper1::paper1_fig5_6,
        },
        Entry {
            id: "paper1-fig7",
            item: "Paper 1, Fig. 7",
            title: "Stance instances with recompressions and rebounds (two-body system, two cases)",
            run: paper1::paper1_fig7,
        },
        Entry {
            id: "paper1-fig10",
            item: "Paper 1, Fig. 10 (Sect. 5)",
            title: "Raibert, MP and x-MP-II on stiff, moderate and soft ground with stepping apex commands",
            run: paper1::paper1_fig10,
        },
        Entry {
            id: "paper1-raibert-gains",
            item: "Paper 1, Fig. 10 (Raibert's gains)",
            title: "Where Raibert's controller falls on the Fig. 10 course, over k_x and the stance torque",
            run: paper1::paper1_raibert_gains,
        },
        Entry {
            id: "paper1-setpoint-map",
            item: "Paper 1, Figs. 10 and 12 (set points)",
            title: "Set-point feasibility: where each controller holds h_des / xdot_des on each ground",
            run: paper1::paper1_setpoint_map,
        },
        Entry {
            id: "paper1-noise",
            item: "Paper 1, Sect. 4 (Discussion: robustness)",
            title: "x-MP-II (both variants) under sensor noise, ground and mass error on the Fig. 10 course",
            run: paper1::paper1_noise,
        },
        Entry {
            id: "paper1-fig9-11-13",
            item: "Paper 1, Figs. 9, 11 and 13",
            title: "x-MP-II's stance prediction, MP's friction and leg angle over a gait, the motor torque",
            run: paper1::paper1_fig9_11_13,
        },
        Entry {
            id: "paper1-fig12",
            item: "Paper 1, Fig. 12",
            title: "x-MP-II on grounds with permanent deformation (eq. 20, a = max lambda - 1) and changing set points",
            run: paper1::paper1_fig12,
        },
        Entry {
            id: "paper2-fig2",
            item: "Paper 2, Fig. 2",
            title: "Phases of locomotion: one SLIP stride, apex to apex",
            run: paper2::fig2,
        },
        Entry {
            id: "paper2-fig3",
            item: "Paper 2, Fig. 3",
            title: "Symmetric and asymmetric SLIP gaits",
            run: paper2::fig3,
        },
        Entry {
            id: "paper2-mdslip-symmetric",
            item: "Paper 2, Sect. 3.4 (eqs. 19, 27, 33-36)",
            title: "A symmetric MD-SLIP stride (C0 = C1 = 0) at its periodic gait",
            run: paper2::md_symmetric,
        },
        Entry {
            id: "paper2-mdslip-asymmetric",
            item: "Paper 2, Sect. 3.2-3.3 (eqs. 13-27)",
            title: "An asymmetric MD-SLIP stride (C0, C1 != 0)",
            run: paper2::md_asymmetric,
        },
        Entry {
            id: "paper2-fig5",
            item: "Paper 2, Fig. 5",
            title: "Touchdown angle of the symmetric MD-SLIP periodic gait over the apex grid",
            run: paper2::fig5,
        },
        Entry {
            id: "paper2-fig6",
            item: "Paper 2, Fig. 6",
            title: "Stability regions: SLIP vs MD-SLIP (k = 36)",
            run: paper2::fig6,
        },
        Entry {
            id: "paper2-fig7",
            item: "Paper 2, Fig. 7",
            title: "Stability regions: TD-SLIP vs MD-SLIP (k = 36, c = 0.96)",
            run: paper2::fig7,
        },
        Entry {
            id: "paper2-fig8",
            item: "Paper 2, Fig. 8 and eq. 43",
            title: "Eigenvalue magnitudes against the touchdown angle (C0, C1 solved), z* = 1.02, ydot* = 2.3",
            run: paper2::fig8,
        },
        Entry {
            id: "paper2-fig9",
            item: "Paper 2, Fig. 9",
            title: "Largest touchdown angle with a stable MD-SLIP gait (C0, C1 optimized) over the apex grid",
            run: paper2::fig9,
        },
        Entry {
            id: "paper2-fig11-table3",
            item: "Paper 2, Fig. 11 and Table 3",
            title: "The seven terrains and their mean, variance and average power",
            run: paper2::fig11_table3,
        },
        Entry {
            id: "paper2-fig12",
            item: "Paper 2, Fig. 12",
            title: "Power spectral density of terrains 2-7 (Welch's method)",
            run: paper2::fig12,
        },
        Entry {
            id: "paper2-tables4-6",
            item: "Paper 2, Tables 4, 5 and 6",
            title: "Open-loop robustness on the seven terrains: failures, failures after flat ground, returns",
            run: paper2::tables4_6,
        },
        Entry {
            id: "paper2-fig14",
            item: "Paper 2, Figs. 13-14",
            title: "Deadbeat control, five strides on terrain 3 towards z_a = 1.5, ydot_a = 3.2",
            run: paper2::fig14,
        },
        Entry {
            id: "paper2-table7",
            item: "Paper 2, Table 7 (eqs. 44-46)",
            title: "Deadbeat tracking errors P_z, P_ydot, P_a on terrains 2-7",
            run: paper2::table7,
        },
        Entry {
            id: "paper2-ensemble",
            item: "Paper 2, Tables 3-7 (terrain shapes)",
            title: "Terrain ensembles: how far Tables 4-7 move with the terrain's shape at Table 3's statistics",
            run: paper2::ensemble,
        },
        Entry {
            id: "paper2-fig10",
            item: "Paper 2, Fig. 10",
            title: "Angle bisector of touchdown and liftoff angles at the largest stable touchdown angle",
            run: paper2::fig10,
        },
        Entry {
            id: "robustness-viability",
            item: "Beyond the papers: viability (Heim & Sproewitz 2019)",
            title: "The SLIP's viable set and kernel on vibly's regression set-up",
            run: robustness::viability,
        },
        Entry {
            id: "robustness-basins",
            item: "Beyond the papers: paper 2, Remark 3",
            title: "The basin of attraction of a stable TD-SLIP gait under its fixed control",
            run: robustness::basins,
        },
        Entry {
            id: "robustness-mfpt",
            item: "Beyond the papers: metastability (Byl & Tedrake 2009)",
            title: "Mean first-passage time to a fall on stochastic ground: Markov chain against Monte Carlo",
            run: robustness::mfpt,
        },
    ]
}

fn tight() -> Settings {
    Settings::with_tolerance(1e-12, 1e-13)
}

fn run_model(kind: ModelKind, c: f64, z: f64, vy: f64, control: Control, strides: usize) -> Result<Trajectory> {
    let model = Model::new(kind, 36.0, c)?;
    Ok(simulate(&model, &Flat, Apex::new(z, vy)?, &control, strides, 0.002, &tight()))
}

/// Writes an entry's animation page into DIR/animations/ID/ and returns the report line linking it.
fn animation(ctx: &Ctx, id: &str, page: &crate::report::animation::Page) -> Result<String> {
    let dir = ctx.dir.join("animations").join(id);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    crate::report::animation::write(&dir, page)?;
    Ok(format!(
        "\nAnimation: [animations/{id}/animation.html](animations/{id}/animation.html) (one self-contained page; open it in a browser, offline).\n"
    ))
}

pub fn check(what: &str, ours: String, paper: &str, pass: bool) -> Check {
    Check { what: what.into(), ours, paper: paper.into(), pass }
}

fn names(paths: &[PathBuf]) -> Vec<String> {
    paths.iter().filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned())).collect()
}

/// The report (report.md) of the entries that ran: a summary table, then each entry's parameters,
/// body, checks and figures.
pub fn report_markdown(full: bool, done: &[(Entry, Result<Outcome>, f64)]) -> Result<String> {
    let mut md = String::new();
    writeln!(md, "# hoplab reproduction report\n")?;
    writeln!(md, "hoplab {}, mode: {}. Paper 1: Vasilopoulos et al., *Monopod hopping on compliant terrains* (RAS 2018). Paper 2: Hamzacebi & Morgul, *On the periodic gait stability of a multi-actuated spring-mass hopper model via partial feedback linearization* (Nonlinear Dyn. 2017). Quantities of paper 2 are non-dimensional (Table 1).\n", env!("CARGO_PKG_VERSION"), if full { "full" } else { "quick" })?;
    let (mut failed, mut total) = (0, 0);
    for (_, r, _) in done {
        if let Ok(o) = r {
            total += o.checks.len();
            failed += o.checks.iter().filter(|c| !c.pass).count();
        }
    }
    let errors = done.iter().filter(|d| d.1.is_err()).count();
    writeln!(md, "**{} of {total} checks pass; {failed} FAIL; {errors} entries ended in an error.** Every FAIL is a deviation from the paper, explained in the hoplab repository's docs/paper-deviations.md.\n", total - failed)?;
    if !full {
        writeln!(md, "**Quick mode** runs coarse grids (10 x 10 and 20 x 20 instead of 100 x 100, 100 strides instead of 1000), so it cannot make the checks that need the paper's resolution: Table 4's value per terrain and model, the flat-ground comparison of Tables 4-6, the full-grid stability shares and Table 7's values. `hoplab reproduce --full` makes them; the last full results are in the hoplab repository's docs/results/ (README.md there, with the date and the time they took). The quick checks are orderings and shapes; passing them does not mean the full-grid numbers agree.\n")?;
    }
    writeln!(md, "| entry | paper item | checks | time [s] |\n|---|---|---|---|")?;
    for (e, r, secs) in done {
        let status = match r {
            Ok(o) => {
                let pass = o.checks.iter().filter(|c| c.pass).count();
                let fail = o.checks.len() - pass;
                if fail > 0 {
                    format!("**FAIL {fail}**, {pass}/{} pass", o.checks.len())
                } else {
                    format!("{pass}/{} pass", o.checks.len())
                }
            }
            Err(err) => format!("**ERROR**: {err}"),
        };
        writeln!(md, "| [{}](#{}) | {} | {} | {:.2} |", e.id, e.id, e.item, status, secs)?;
    }
    for (e, r, _) in done {
        writeln!(md, "\n## {}\n\n**{}**: {}\n", e.id, e.item, e.title)?;
        match r {
            Err(err) => writeln!(md, "Failed: {err:#}")?,
            Ok(o) => {
                writeln!(md, "Parameters: {}\n", o.parameters)?;
                writeln!(md, "{}", o.body)?;
                writeln!(md, "| check | ours | paper | verdict |\n|---|---|---|---|")?;
                let cell = |t: &str| t.replace('|', "\\|");
                for c in &o.checks {
                    let verdict = if c.pass { "pass" } else { "FAIL" };
                    writeln!(md, "| {} | {} | {} | {verdict} |", cell(&c.what), cell(&c.ours), cell(&c.paper))?;
                }
                for f in o.figures.iter().filter(|f| f.ends_with(".png")) {
                    writeln!(md, "\n![{}]({})", e.id, f)?;
                }
            }
        }
    }
    Ok(md)
}

/// Runs `entries` side by side on every core (they are independent: each writes its own files),
/// calling `done(entry, result, seconds)` as each finishes; returns them in registry order.
pub fn run_entries(
    ctx: &Ctx,
    entries: Vec<Entry>,
    done: &(dyn Fn(&Entry, &Result<Outcome>, f64) + Sync),
) -> Vec<(Entry, Result<Outcome>, f64)> {
    use crate::parallel::Parallel;
    let results = crate::study::Executor::default().map_units(entries.len(), |i| {
        let e = &entries[i];
        let t0 = Instant::now();
        let r = (e.run)(ctx);
        let secs = t0.elapsed().as_secs_f64();
        done(e, &r, secs);
        (r, secs)
    });
    entries.into_iter().zip(results).map(|(e, (r, secs))| (e, r, secs)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::output::testing::Recorder;
    use std::sync::Mutex;

    /// The report layer runs without the CLI: entries hand their figures to the front end's
    /// `Output`, pass their checks, and the report links the figures they named.
    #[test]
    fn entries_run_on_any_front_end_and_the_report_links_their_figures() {
        let dir = std::env::temp_dir().join(format!("hoplab-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rec = Recorder(Mutex::new(Vec::new()));
        let ctx = Ctx { dir: dir.clone(), full: false, out: &rec, stop_after_chunks: None };
        let entries: Vec<Entry> =
            registry().into_iter().filter(|e| ["paper2-fig3", "paper1-fig4"].contains(&e.id)).collect();
        assert_eq!(entries.len(), 2);
        let done = run_entries(&ctx, entries, &|_, _, _| {});
        for (e, r, _) in &done {
            let o = r.as_ref().unwrap_or_else(|err| panic!("{}: {err:#}", e.id));
            assert!(!o.checks.is_empty() && o.checks.iter().all(|c| c.pass), "{}", e.id);
        }
        assert!(rec.0.lock().unwrap().contains(&"figure paper2-fig3".to_string()), "{:?}", rec.0.lock().unwrap());
        let md = report_markdown(false, &done).unwrap();
        assert!(md.contains("![paper2-fig3](paper2-fig3.png)"), "the report links the figure");
        assert!(md.contains("## paper1-fig4") && md.contains("checks pass; 0 FAIL"), "{md}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
