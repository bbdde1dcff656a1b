//! The conservative SLIP's viability against vibly's own regression fixture
//! (tests/data/vibly/slip_map.json, converted from vibly's tests/integration/data/slip_map.npz):
//! vibly's set-up made non-dimensional (k = 8200 / (80 * 9.81), E = 0.85 + 5.5^2 / (2 * 9.81)),
//! compared cell for cell, as vibly's `test_slip_viability_matches_reference` asserts.

use hoplab::analysis::robustness::return_maps::SlipAtEnergy;
use hoplab::analysis::robustness::viability::{viable_sets, Axis, Grids, TransitionMap};
use hoplab::experiment::{settings, DEFAULT_RTOL};

fn fixture() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/vibly/slip_map.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("fixture")).expect("json")
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn bits(v: &serde_json::Value) -> Vec<bool> {
    v.as_array()
        .unwrap()
        .iter()
        .flat_map(|row| row.as_str().unwrap().chars().map(|c| c == '1').collect::<Vec<_>>())
        .collect()
}

#[test]
fn slip_viability_equals_vibly_fixture_cell_for_cell() {
    let f = fixture();
    let grids = Grids::new(
        vec![Axis::new("s_grid", floats(&f["s_grid"])).unwrap()],
        vec![Axis::new("theta_grid", floats(&f["a_grid"])).unwrap()],
    )
    .unwrap();
    let k = 8200.0 / (80.0 * 9.81);
    let energy = 0.85 + 5.5 * 5.5 / (2.0 * 9.81);
    let sys = SlipAtEnergy::new(k, energy, settings(DEFAULT_RTOL).unwrap()).unwrap();
    let map = TransitionMap::compute(&sys, &grids, &|| {}, &hoplab::study::Executor::default());
    let v = viable_sets(&grids, &map);

    let q_map: Vec<u32> = f["Q_map"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as u32))
        .collect();
    let (q_f, q_v) = (bits(&f["Q_F"]), bits(&f["Q_V"]));
    let na = grids.n_actions();
    // Every disagreeing cell, with how far its next state lies from the nearest bin edge.
    let mut differ = Vec::new();
    for q in 0..grids.n_pairs() {
        if map.fail[q] != q_f[q] || map.next_bin[q] != q_map[q] || v.q_viable[q] != q_v[q] {
            let x = map.next_state_of(q);
            differ.push(format!(
                "(s {}, theta {}): fail {} / {}, bin {} / {}, viable {} / {}, edge distance {:.3e}",
                q / na,
                q % na,
                map.fail[q],
                q_f[q],
                map.next_bin[q],
                q_map[q],
                v.q_viable[q],
                q_v[q],
                grids.edge_distance(x)
            ));
        }
    }
    assert!(differ.is_empty(), "{} cells differ from vibly's fixture:\n{}", differ.len(), differ.join("\n"));
    let s_v: Vec<bool> = q_v.chunks(na).map(|r| r.iter().any(|&b| b)).collect();
    assert_eq!(v.s_viable, s_v);
    for (ours, theirs) in v.s_measure.iter().zip(floats(&f["S_M"])) {
        assert!((ours - theirs).abs() < 1e-12, "{ours} {theirs}");
    }
    let mut q_m = vec![0.0; grids.n_pairs()];
    for e in f["Q_M"]["nonzero"].as_array().unwrap() {
        q_m[e[0].as_u64().unwrap() as usize] = e[1].as_f64().unwrap();
    }
    for (ours, theirs) in v.q_measure.iter().zip(q_m) {
        assert!((ours - theirs).abs() < 1e-12, "{ours} {theirs}");
    }
}
