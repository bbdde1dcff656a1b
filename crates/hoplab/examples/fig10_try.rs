use hoplab::analysis::monopod_run::{GroundSegment, Monopod};
use hoplab::controllers::raibert::{Raibert, RaibertGains};
use hoplab::controllers::xmp2::{Variant, XMp2};
use hoplab::controllers::{Controller, SetPoint};
use hoplab::ground::compliant::GroundType;
use hoplab::hybrid::Settings;
use hoplab::models::detailed_monopod::DetailedMonopod;

fn main() {
    let which = std::env::args().nth(1).unwrap_or("xmp".into());
    let robot = DetailedMonopod::default();
    let segs = [
        GroundSegment { x_start: f64::NEG_INFINITY, ground: GroundType::preset("stiff").unwrap() },
        GroundSegment { x_start: 4.0, ground: GroundType::preset("moderate").unwrap() },
        GroundSegment { x_start: 8.0, ground: GroundType::preset("soft").unwrap() },
    ];
    let m = Monopod { robot, segments: &segs, kp: 150.0, kd: 2.4, footprint: 0.01 };
    let sched = |seg: usize, _s: u32| SetPoint { h_des: [0.32, 0.33, 0.34][seg.min(2)], xdot_des: 0.8 };
    let mut c: Box<dyn Controller> = if which == "raibert" {
        Box::new(Raibert::new(
            RaibertGains { stance_torque: -2.0, ..Default::default() },
            0.3,
            4.0,
            12000.0,
            1.0,
            sched(0, 0),
        ))
    } else {
        Box::new(XMp2::new(if which == "mp" { Variant::Mp } else { Variant::XMp2 }, robot, 1.0, sched(0, 0)))
    };
    let t0 = std::time::Instant::now();
    let run = m.run(c.as_mut(), &sched, 0.32, 1.0, 60, &Settings::with_tolerance(1e-8, 1e-10)).unwrap();
    println!("wall {:.3} s, fell {:?}, max torque {:.2}", t0.elapsed().as_secs_f64(), run.fell, run.max_torque);
    for s in &run.strides {
        println!("Wa={:.4} plan={:.4} flightWa={:.4} {:3} seg={} t={:.3} h={:.4} v={:.4} gcmd={:.4} gtd={:.4} tau={:.3} slip0={:.4} dts={:.4} inst={}", s.stance.actuator_work, s.stance.torque * (s.stance.gamma_lo - s.stance.gamma_td), s.stance.flight_actuator_work, s.stride, s.segment, s.t_apex, s.apex_height, s.forward_speed, s.stance.gamma_cmd, s.stance.gamma_td, s.stance.torque, s.stance.slip_start, s.stance.t_liftoff - s.stance.t_touchdown, s.stance.instances);
    }
}
