//! `kind = "setpoint-map"`: where each controller of paper 1 keeps the Detailed Model hopping.
//! A monopod scenario with a `[map]` table: two axes, each over a set point (h_des, xdot_des) or a
//! Raibert gain (k_x, stance torque), and optionally a list of grounds (one map each, the course
//! replaced by that ground alone). Every cell runs the scenario's strides and records whether the
//! robot fell and the steady apex and speed errors (paper 1, Figs. 10 and 12, over a whole
//! region of set points instead of one).

use super::{at, ControllerName, GroundSpec, MonopodScenario, RegionSpec, ScenarioError};
use crate::analysis::monopod::monopod_run::MonopodFall;
use crate::params::ParamError;
use crate::study::executor::{ChunkStore, Executor, Outcome};
use crate::study::kinds::Kind;

/// What an axis varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MapParam {
    /// Commanded apex height [m] (every region).
    HDes,
    /// Commanded forward speed [m/s] (every region).
    XdotDes,
    /// Raibert's foot-placement gain [s] (eq. 7).
    KX,
    /// Raibert's constant stance torque [N m].
    StanceTorque,
}

impl MapParam {
    pub fn label(&self) -> &'static str {
        match self {
            MapParam::HDes => "h_des [m]",
            MapParam::XdotDes => "xdot_des [m/s]",
            MapParam::KX => "Raibert k_x [s]",
            MapParam::StanceTorque => "Raibert stance torque [N m]",
        }
    }
}

/// `n` values evenly spaced from `from` to `to` (both included).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct MapAxis {
    pub param: MapParam,
    pub from: f64,
    pub to: f64,
    pub n: usize,
}

impl MapAxis {
    pub fn value(&self, i: usize) -> f64 {
        if self.n < 2 {
            self.from
        } else {
            self.from + (self.to - self.from) * i as f64 / (self.n - 1) as f64
        }
    }
    /// Half the spacing (cell half-width in a plot).
    pub fn half_step(&self) -> f64 {
        if self.n < 2 {
            0.5 * self.from.abs().max(1e-3)
        } else {
            0.5 * (self.to - self.from).abs() / (self.n - 1) as f64
        }
    }
    fn validate(&self, name: &str) -> Result<(), ScenarioError> {
        crate::params::finite("from", self.from).map_err(|e| at(&format!("map.{name}"), e))?;
        crate::params::finite("to", self.to).map_err(|e| at(&format!("map.{name}"), e))?;
        if !(1..=200).contains(&self.n) {
            return Err(ScenarioError::Invalid {
                at: format!("map.{name}"),
                err: ParamError::new("n", self.n as f64, "must be 1 to 200 values"),
            });
        }
        Ok(())
    }
}

/// The `[map]` table.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonopodMap {
    pub x: MapAxis,
    pub y: MapAxis,
    /// One map per ground, each on that ground alone (empty: the scenario's course).
    #[serde(default)]
    pub grounds: Vec<GroundSpec>,
    /// Start each cell at its own set point (apex h_des, speed xdot_des of the first region)
    /// instead of `initial`: whether the gait can be held, not whether it can be reached.
    #[serde(default)]
    pub from_set_point: bool,
}

fn fall_message<S: serde::Serializer>(f: &Option<MonopodFall>, s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&f.map(|f| f.to_string()), s)
}

/// A cell's verdict.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MapCell {
    pub controller: &'static str,
    /// The ground's label, or "course" for the scenario's own course.
    pub ground: String,
    pub x: f64,
    pub y: f64,
    /// The set point of the last region and the Raibert gains used.
    pub h_des: f64,
    pub xdot_des: f64,
    pub k_x: f64,
    pub stance_torque: f64,
    pub fell: bool,
    /// The region where it fell, and why.
    pub fell_region: Option<usize>,
    /// Written as its message (the CSV's and JSON's `fall` column).
    #[serde(serialize_with = "fall_message")]
    pub fall: Option<MonopodFall>,
    pub strides: usize,
    /// Mean apex height and speed over the last five strides, against the set point there [%]
    /// (null after a fall).
    pub h_err_pct: f64,
    pub xdot_err_pct: f64,
    /// Largest |hip torque| [N m], mean slip time per stance [s].
    pub max_torque: f64,
    pub slip_time: f64,
}

impl MapCell {
    /// Reached the set point: standing, within 1 % in height and 2 % in speed (Fig. 10's check).
    pub fn on_target(&self) -> bool {
        !self.fell && on_target(self.h_err_pct, self.xdot_err_pct)
    }
}

/// Steady errors [%] within Fig. 10's check: 1 % in apex height, 2 % in forward speed.
pub(super) fn on_target(h_err_pct: f64, xdot_err_pct: f64) -> bool {
    h_err_pct.abs() < 1.0 && xdot_err_pct.abs() < 2.0
}

/// The steady apex height and speed errors of a run [%]: the mean of its last five strides
/// against the set point of the last one (NaN after a fall).
pub(super) fn steady_errors(run: &crate::analysis::monopod::monopod_run::MonopodRun) -> (f64, f64) {
    let last = &run.strides[run.strides.len().saturating_sub(5)..];
    let n = last.len().max(1) as f64;
    match (run.fell, last.last()) {
        (None, Some(l)) => (
            100.0 * (last.iter().map(|r| r.apex_height).sum::<f64>() / n / l.h_des - 1.0),
            100.0 * (last.iter().map(|r| r.forward_speed).sum::<f64>() / n / l.xdot_des - 1.0),
        ),
        _ => (f64::NAN, f64::NAN),
    }
}

impl MonopodScenario {
    pub(super) fn validate_map(&self) -> Result<(), ScenarioError> {
        let Some(m) = &self.map else {
            return Err(ScenarioError::Structure {
                at: "map".into(),
                why: "a setpoint-map needs a [map] table with x and y axes".into(),
            });
        };
        m.x.validate("x")?;
        m.y.validate("y")?;
        if m.x.param == m.y.param {
            return Err(ScenarioError::Structure {
                at: "map.y".into(),
                why: "the two axes must vary different parameters".into(),
            });
        }
        for (g, _) in self.map_grounds() {
            // Every cell's scenario must be valid: check the corners.
            for (i, j) in [(0, 0), (m.x.n - 1, 0), (0, m.y.n - 1), (m.x.n - 1, m.y.n - 1)] {
                self.cell_scenario(g, m.x.value(i), m.y.value(j)).validate()?;
            }
        }
        Ok(())
    }

    /// The maps: `None` for the course as given, or the index of one of `map.grounds`, with labels.
    fn map_grounds(&self) -> Vec<(Option<usize>, String)> {
        match &self.map {
            Some(m) if !m.grounds.is_empty() => {
                m.grounds.iter().enumerate().map(|(i, g)| (Some(i), g.label())).collect()
            }
            _ => vec![(None, "course".into())],
        }
    }

    /// The monopod scenario of one cell: the ground (or course) and the axes' values applied.
    fn cell_scenario(&self, ground: Option<usize>, x: f64, y: f64) -> MonopodScenario {
        let mut s = self.clone();
        (s.map, s.monte_carlo, s.kind) = (None, None, Kind::Monopod.name().into());
        if let (Some(i), Some(m)) = (ground, &self.map) {
            let first = &self.region[0];
            s.region = vec![RegionSpec {
                x_start: 0.0,
                ground: m.grounds[i].clone(),
                h_des: first.h_des,
                xdot_des: first.xdot_des,
            }];
        }
        if let Some(m) = &self.map {
            for (axis, v) in [(m.x, x), (m.y, y)] {
                match axis.param {
                    MapParam::HDes => s.region.iter_mut().for_each(|r| r.h_des = v),
                    MapParam::XdotDes => s.region.iter_mut().for_each(|r| r.xdot_des = v),
                    MapParam::KX => s.raibert.k_x = v,
                    MapParam::StanceTorque => s.raibert.stance_torque = v,
                }
            }
        }
        if self.map.as_ref().is_some_and(|m| m.from_set_point) {
            s.initial = super::Initial { h0: s.region[0].h_des, xdot0: s.region[0].xdot_des };
        }
        s.solver.sample_dt = None;
        s
    }

    /// The map's cells as jobs: (controller, ground, its label, x, y), controllers x grounds x
    /// y x x in that order.
    fn map_jobs(&self) -> Result<Vec<MapJob>, ScenarioError> {
        self.validate_map()?;
        let m = self.map.as_ref().expect("validated");
        let (grounds, mut jobs) = (self.map_grounds(), Vec::new());
        for &c in &self.controllers {
            for (g, label) in &grounds {
                for j in 0..m.y.n {
                    for i in 0..m.x.n {
                        jobs.push((c, *g, label.clone(), m.x.value(i), m.y.value(j)));
                    }
                }
            }
        }
        Ok(jobs)
    }

    /// One cell's run and verdict.
    fn map_cell(&self, job: &MapJob) -> Result<MapCell, ScenarioError> {
        let (c, g, ref label, x, y) = *job;
        let s = self.cell_scenario(g, x, y);
        let run = s.run(c)?;
        let (h_err, v_err) = steady_errors(&run);
        let stances = run.strides.iter().filter(|r| r.stance.t_liftoff > r.stance.t_touchdown).count();
        Ok(MapCell {
            controller: c.as_str(),
            ground: label.clone(),
            x,
            y,
            h_des: s.region.last().map_or(f64::NAN, |r| r.h_des),
            xdot_des: s.region.last().map_or(f64::NAN, |r| r.xdot_des),
            k_x: s.raibert.k_x,
            stance_torque: s.raibert.stance_torque,
            fell: run.fell.is_some(),
            fell_region: run.fell_segment(),
            fall: run.fell,
            strides: run.strides.len(),
            h_err_pct: h_err,
            xdot_err_pct: v_err,
            max_torque: run.max_torque,
            slip_time: run.strides.iter().map(|r| r.stance.slip_time).sum::<f64>() / stances.max(1) as f64,
        })
    }

    /// Runs every cell (controllers x grounds x y x x, in that order) in parallel; the result is
    /// in that order whatever the number of threads. `tick` is called per finished cell.
    pub fn run_map(&self, tick: &(dyn Fn() + Sync)) -> Result<Vec<MapCell>, ScenarioError> {
        let jobs = self.map_jobs()?;
        let exec = crate::study::Executor { progress: Some(&|_| tick()), ..Default::default() };
        Ok(exec.map(jobs.len(), |k| self.map_cell(&jobs[k]))?.unwrap_or_default())
    }

    /// The cells as a chunked batch in `store` on `exec` (resumable, shardable): the same cells
    /// as [`MonopodScenario::run_map`]. A cell's failed run (a numerical failure) is reported
    /// after the merge, the first in cell order.
    pub fn run_map_in(&self, exec: &Executor, store: &dyn ChunkStore) -> Result<Outcome<Vec<MapCell>>, ScenarioError> {
        let jobs = self.map_jobs()?;
        // The scenario as read (every field, defaults applied) identifies the batch.
        let manifest = serde_json::json!({ "command": Kind::SetpointMap.name(), "hoplab": env!("CARGO_PKG_VERSION"), "scenario": format!("{self:?}"), "chunk": exec.chunk });
        let rows =
            match exec.run(store, &manifest, jobs.len(), |k| vec![CellRow::new(jobs[k].0, self.map_cell(&jobs[k]))])? {
                Outcome::Complete(rows) => rows,
                Outcome::Partial { present, total, stop } => return Ok(Outcome::Partial { present, total, stop }),
            };
        rows.into_iter().map(CellRow::into_cell).collect::<Result<Vec<_>, _>>().map(Outcome::Complete)
    }
}

type MapJob = (ControllerName, Option<usize>, String, f64, f64);

/// A cell as a chunk row (CSV: flat): the fall as its code and fields, a failed run's message.
#[derive(serde::Serialize, serde::Deserialize)]
struct CellRow {
    controller: ControllerName,
    ground: String,
    x: f64,
    y: f64,
    h_des: f64,
    xdot_des: f64,
    k_x: f64,
    stance_torque: f64,
    fell_region: Option<usize>,
    fall_code: Option<String>,
    fall_t: Option<f64>,
    fall_switches: Option<u32>,
    strides: usize,
    h_err_pct: f64,
    xdot_err_pct: f64,
    max_torque: f64,
    slip_time: f64,
    error: Option<String>,
}

impl CellRow {
    fn new(controller: ControllerName, cell: Result<MapCell, ScenarioError>) -> Self {
        let c = cell.as_ref().ok();
        let f = |g: fn(&MapCell) -> f64| c.map_or(f64::NAN, g);
        let (fall_code, fall_t, fall_switches) = match c.and_then(|c| c.fall) {
            None => (None, None, None),
            Some(MonopodFall::GroundInFlight { t }) => (Some("ground_in_flight"), Some(t), None),
            Some(MonopodFall::GroundInStance { t }) => (Some("ground_in_stance"), Some(t), None),
            Some(MonopodFall::StanceChattering { t, switches }) => (Some("stance_chattering"), Some(t), Some(switches)),
        };
        CellRow {
            controller,
            ground: c.map(|c| c.ground.clone()).unwrap_or_default(),
            x: f(|c| c.x),
            y: f(|c| c.y),
            h_des: f(|c| c.h_des),
            xdot_des: f(|c| c.xdot_des),
            k_x: f(|c| c.k_x),
            stance_torque: f(|c| c.stance_torque),
            fell_region: c.and_then(|c| c.fell_region),
            fall_code: fall_code.map(String::from),
            fall_t,
            fall_switches,
            strides: c.map_or(0, |c| c.strides),
            h_err_pct: f(|c| c.h_err_pct),
            xdot_err_pct: f(|c| c.xdot_err_pct),
            max_torque: f(|c| c.max_torque),
            slip_time: f(|c| c.slip_time),
            error: cell.err().map(|e| e.to_string()),
        }
    }

    /// The cell back, or the failed run's error (a scenario error at `map`).
    fn into_cell(self) -> Result<MapCell, ScenarioError> {
        let at = |why: String| ScenarioError::Structure { at: "map".into(), why };
        if let Some(e) = self.error {
            return Err(at(e));
        }
        let t = self.fall_t.unwrap_or(f64::NAN);
        let fall = match self.fall_code.as_deref() {
            None => None,
            Some("ground_in_flight") => Some(MonopodFall::GroundInFlight { t }),
            Some("ground_in_stance") => Some(MonopodFall::GroundInStance { t }),
            Some("stance_chattering") => {
                Some(MonopodFall::StanceChattering { t, switches: self.fall_switches.unwrap_or(0) })
            }
            Some(other) => {
                return Err(at(format!("chunk row: unknown fall {other:?}: remove the folder and run again")))
            }
        };
        Ok(MapCell {
            controller: self.controller.as_str(),
            ground: self.ground,
            x: self.x,
            y: self.y,
            h_des: self.h_des,
            xdot_des: self.xdot_des,
            k_x: self.k_x,
            stance_torque: self.stance_torque,
            fell: fall.is_some(),
            fell_region: self.fell_region,
            fall,
            strides: self.strides,
            h_err_pct: self.h_err_pct,
            xdot_err_pct: self.xdot_err_pct,
            max_torque: self.max_torque,
            slip_time: self.slip_time,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::{ControllerName, Scenario};

    fn gain_map(x: &str, y: &str) -> super::MonopodScenario {
        let text = include_str!("../../../../scenarios/paper1-raibert-gains.toml")
            .replace(r#"x = { param = "k_x", from = 0.0, to = 0.25, n = 11 }"#, x)
            .replace(r#"y = { param = "stance_torque", from = -3.0, to = 0.0, n = 7 }"#, y);
        let Scenario::Monopod(s) = Scenario::parse(&text).unwrap() else { panic!("monopod") };
        s
    }

    /// A map's cell is the run of its own scenario (Raibert at Fig. 10's gains falls on the
    /// moderate ground, region 1), cells come in grid order, and the map is the same on 1 and on
    /// 2 threads, bit for bit.
    #[test]
    fn map_cells_are_their_runs_in_grid_order_for_any_thread_count() {
        let s = gain_map(
            r#"x = { param = "k_x", from = 0.075, to = 0.125, n = 2 }"#,
            r#"y = { param = "stance_torque", from = -1.0, to = -2.0, n = 2 }"#,
        );
        let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
        let one = pool(1).install(|| s.run_map(&|| {}).unwrap());
        let two = pool(2).install(|| s.run_map(&|| {}).unwrap());
        assert_eq!(format!("{one:?}"), format!("{two:?}"));
        let order: Vec<(f64, f64)> = one.iter().map(|c| (c.x, c.y)).collect();
        assert_eq!(order, [(0.075, -1.0), (0.125, -1.0), (0.075, -2.0), (0.125, -2.0)]);
        let mut direct = s.clone();
        (direct.map, direct.kind, direct.raibert.k_x, direct.raibert.stance_torque) =
            (None, "monopod".into(), 0.125, -1.0);
        let run = direct.run(ControllerName::Raibert).unwrap();
        assert!(run.fell.is_some() && run.strides.last().unwrap().segment == 1);
        assert_eq!((one[1].fell, one[1].fell_region, one[1].strides), (true, Some(1), run.strides.len()));
        // Standing cells carry their steady errors; fallen ones none.
        for c in &one {
            assert_eq!(c.fell, c.h_err_pct.is_nan(), "{c:?}");
        }
    }

    /// Invalid maps are refused with the field named: equal axes, too many values, a set point
    /// below the leg.
    #[test]
    fn invalid_maps_are_refused() {
        let same = r#"y = { param = "k_x", from = 0.0, to = 0.1, n = 2 }"#;
        let text = include_str!("../../../../scenarios/paper1-raibert-gains.toml");
        let e =
            Scenario::parse(&text.replace(r#"y = { param = "stance_torque", from = -3.0, to = 0.0, n = 7 }"#, same));
        assert!(e.unwrap_err().to_string().contains("map.y"));
        let e = Scenario::parse(&text.replace("n = 11", "n = 1000")).unwrap_err().to_string();
        assert!(e.contains("map.x") && e.contains("1 to 200"), "{e}");
        let low = r#"x = { param = "h_des", from = 0.2, to = 0.3, n = 2 }"#;
        let e = Scenario::parse(&text.replace(r#"x = { param = "k_x", from = 0.0, to = 0.25, n = 11 }"#, low));
        assert!(e.unwrap_err().to_string().contains("h_des"));
        let e = Scenario::parse(&text.replace(r#"kind = "setpoint-map""#, r#"kind = "monopod""#)).unwrap_err();
        assert!(e.to_string().contains("setpoint-map"), "{e}");
    }

    /// A map stopped after one chunk and resumed holds the cells of one uninterrupted run (as
    /// written: a fallen cell's errors are NaN), and so do two shards merged.
    #[test]
    fn a_chunked_map_resumes_and_merges_to_one_run() {
        use crate::study::{Executor, MemoryStore, Outcome, Shard};
        let s = gain_map(
            r#"x = { param = "k_x", from = 0.0, to = 0.25, n = 3 }"#,
            r#"y = { param = "stance_torque", from = -3.0, to = 0.0, n = 2 }"#,
        );
        let json = |c: &[super::MapCell]| serde_json::to_string(c).unwrap();
        let whole = json(&s.run_map(&|| {}).unwrap());
        let store = MemoryStore::new();
        let first = Executor { chunk: 2, stop_after_chunks: Some(1), ..Default::default() };
        assert!(matches!(s.run_map_in(&first, &store).unwrap(), Outcome::Partial { present: 1, total: 3, .. }));
        let rest = Executor { chunk: 2, resume: true, ..Default::default() };
        let Outcome::Complete(cells) = s.run_map_in(&rest, &store).unwrap() else { panic!("complete") };
        assert_eq!(json(&cells), whole);
        // Both kinds of cell cross the chunk rows: fallen (the fall's code and time) and standing.
        assert!(cells.iter().any(|c| c.fall.is_some()) && cells.iter().any(|c| !c.fell), "{whole}");
        let shards = MemoryStore::new();
        for index in 0..2 {
            let shard = Some(Shard { index, count: 2 });
            let _ = s.run_map_in(&Executor { chunk: 2, shard, resume: true, ..Default::default() }, &shards).unwrap();
        }
        let merge = Executor { chunk: 2, resume: true, ..Default::default() };
        let Outcome::Complete(merged) = s.run_map_in(&merge, &shards).unwrap() else { panic!("merged") };
        assert_eq!(json(&merged), whole);
    }
}
