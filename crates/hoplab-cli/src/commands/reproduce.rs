//! `hoplab reproduce`: runs the library's registry of the papers' figures and tables
//! (`hoplab::report::reproduce`) side by side on every core, renders their figures, and writes
//! DIR/report.md and report.html.

use anyhow::{Context, Result};
use clap::Args;
use hoplab::report::reproduce::{registry, report_markdown, run_entries, Ctx};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Quick mode (the default): coarse grids, finishes in minutes on 2 cores.
    #[arg(long, conflicts_with = "full")]
    pub quick: bool,
    /// Full mode: the papers' resolutions (long).
    #[arg(long)]
    pub full: bool,
    /// Output folder for report.md and the figures.
    #[arg(long, default_value = "out/reproduce")]
    pub out: PathBuf,
    /// Run only the entries whose id contains this text.
    #[arg(long)]
    pub only: Option<String>,
    /// Exit with status 1 when any check fails (by default a failed check is reported in
    /// report.md and on stderr, and the command still succeeds once the report is written;
    /// an entry that errors always fails the command).
    #[arg(long)]
    pub strict: bool,
}

/// report.md as one HTML page: the figures inline (as files beside it), the animation pages of
/// the run folders found under `dir` linked at the top.
fn report_html(md: &str, dir: &Path) -> String {
    use pulldown_cmark::{html, Options, Parser};
    let mut body = String::new();
    html::push_html(&mut body, Parser::new_ext(md, Options::ENABLE_TABLES));
    let mut pages: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().join("animation.html").exists())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    // The entries' own pages (`animation`), then any run folder placed beside the report.
    let mut own: Vec<String> = std::fs::read_dir(dir.join("animations"))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().join("animation.html").exists())
        .map(|e| format!("animations/{}", e.file_name().to_string_lossy()))
        .collect();
    own.sort();
    pages.sort();
    own.extend(pages);
    let pages = own;
    let links: String = pages.iter().map(|p| format!("<li><a href=\"{p}/animation.html\">{p}</a></li>")).collect();
    let animations = if links.is_empty() { String::new() } else { format!("<h2>Animations</h2><ul>{links}</ul>") };
    format!(
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>hoplab reproduction report</title><style>body{{font:15px/1.45 'DejaVu Sans',Arial,sans-serif;max-width:1100px;margin:20px auto;padding:0 12px;color:#222}}table{{border-collapse:collapse;margin:8px 0;font-size:13px}}td,th{{border:1px solid #ccc;padding:3px 6px}}th{{background:#f3f3f3}}img{{max-width:100%;border:1px solid #ddd}}strong{{color:#000}}</style></head><body>{animations}{body}</body></html>\n"
    )
}

pub fn run(args: &ReproduceArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let stop_after_chunks = std::env::var("HOPLAB_STOP_AFTER_CHUNKS").ok().and_then(|v| v.parse().ok());
    let ctx = Ctx { dir: args.out.clone(), full: args.full, out: &crate::table::Files, stop_after_chunks };
    let entries: Vec<_> =
        registry().into_iter().filter(|e| args.only.as_ref().is_none_or(|o| e.id.contains(o.as_str()))).collect();
    if entries.is_empty() {
        anyhow::bail!(
            "--only {:?} matches no entry; entries: {}",
            args.only.as_deref().unwrap_or_default(),
            registry().iter().map(|e| e.id).collect::<Vec<_>>().join(", ")
        );
    }
    let started = Instant::now();
    let done = run_entries(&ctx, entries, &|e, r, secs| match r {
        Ok(o) => {
            let pass = o.checks.iter().filter(|c| c.pass).count();
            errln!("{:<28} {}/{} checks pass  ({secs:.2} s)", e.id, pass, o.checks.len());
        }
        Err(err) => errln!("{:<28} ERROR {err:#}", e.id),
    });
    errln!("{} entries in {:.1} s", done.len(), started.elapsed().as_secs_f64());
    let errors = done.iter().filter(|d| d.1.is_err()).count();
    let failed: usize =
        done.iter().filter_map(|d| d.1.as_ref().ok()).map(|o| o.checks.iter().filter(|c| !c.pass).count()).sum();
    let md = report_markdown(ctx.full, &done)?;
    let path = args.out.join("report.md");
    crate::sweep_store::write_atomic(&path, md.as_bytes())?;
    crate::sweep_store::write_atomic(&args.out.join("report.html"), report_html(&md, &args.out).as_bytes())?;
    outln!("wrote {}", path.display());
    if errors > 0 {
        anyhow::bail!("{errors} entr(ies) failed to run; see {}", path.display());
    }
    if failed > 0 {
        errln!(
            "{failed} check(s) do not match the papers (listed as FAIL in {}; docs/paper-deviations.md)",
            path.display()
        );
        if args.strict {
            anyhow::bail!("{failed} check(s) failed (--strict)");
        }
    }
    Ok(())
}
