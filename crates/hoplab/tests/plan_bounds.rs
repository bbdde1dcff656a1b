//! A plan bounds its run (issue 33): every committed scenario of the kinds that write time
//! series or run strides one at a time is run, and what it wrote is counted against what its
//! plan said it would write at most.

use hoplab::scenario::{ControllerName, Scenario};

fn committed() -> Vec<(String, Scenario)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    let mut v: Vec<(String, Scenario)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let s = Scenario::parse(&std::fs::read_to_string(&p).unwrap()).unwrap();
            (p.file_name().unwrap().to_string_lossy().into_owned(), s)
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

#[test]
fn every_run_writes_no_more_than_its_plan_bounds() {
    let mut checked = 0;
    for (name, s) in committed() {
        let plan = s.plan().unwrap();
        let (samples, strides) = match &s {
            Scenario::Drops(d) => {
                let (rows, _) = hoplab::report::paper1::drops(d).unwrap();
                (rows.iter().map(|r| r.samples.len()).sum::<usize>(), 0)
            }
            Scenario::Hopper(h) => {
                let runs: Vec<_> = (0..h.hopper.len()).map(|i| hoplab::report::paper1::hopper(h, i).unwrap()).collect();
                let settings = h.solver.settings();
                let motion: usize = h
                    .hopper
                    .iter()
                    .enumerate()
                    .map(|(i, spec)| {
                        spec.build(i).unwrap().run(&settings, h.solver.impact_sample_dt()).unwrap().motion.len()
                    })
                    .sum();
                (runs.iter().map(|r| r.1.len()).sum::<usize>() + motion, 0)
            }
            Scenario::Slide(b) => {
                let (_, samples) =
                    b.block().unwrap().run_sampled(b.duration, &b.solver.settings(), b.sample_dt()).unwrap();
                (samples.len(), 0)
            }
            Scenario::Monopod(m) if m.map.is_none() && m.monte_carlo.is_none() => {
                let runs: Vec<_> = m.controllers.iter().map(|&c| m.run(c).unwrap()).collect();
                (runs.iter().map(|r| r.samples.len()).sum(), runs.iter().map(|r| r.strides.len()).sum())
            }
            Scenario::SimpleMonopod(m) => {
                let runs: Vec<_> =
                    m.controllers.iter().filter(|c| **c != ControllerName::XMpIi).map(|&c| m.run(c).unwrap()).collect();
                (0, runs.iter().map(|r| r.strides.len()).sum())
            }
            _ => continue,
        };
        assert!(samples as f64 <= plan.samples, "{name}: wrote {samples} samples, planned at most {}", plan.samples);
        assert!(strides as f64 <= plan.work, "{name}: ran {strides} strides, planned at most {}", plan.work);
        checked += 1;
    }
    assert!(checked >= 10, "{checked} scenarios checked");
}
