use hoplab::analysis::{stride, Apex};
use hoplab::ground::Flat;
use hoplab::hybrid::Settings;
use hoplab::models::{Control, Model, ModelKind};
fn main() {
    let m = Model::new(ModelKind::TdSlip, 36.0, 0.96).unwrap();
    let s = Settings::with_tolerance(1e-12, 1e-13);
    let r = stride(
        &m,
        &Flat,
        Apex::new(1.3, 1.5).unwrap(),
        &Control { theta_td: 0.35, alpha: 0.3, ..Control::default() },
        &s,
        None,
    );
    println!("{:?}", r.next);
}
