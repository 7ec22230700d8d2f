//! Builds a hand controller and runs a few ticks on fake measurements.
//!
//! The hand here is the Robonaut-2 index finger of eq. 12 from the built-in fixture, once
//! under the joint-space law (eq. 22) and once under the tendon-space law (eq. 18), both with
//! Table I's stiffness and gains in SI. (The reference hand file `hands/robonaut2/hand.urdf`
//! carries the same finger; loading it belongs to `sinew-urdf`, which this crate does not
//! depend on; `crates/sinew/examples/reference_hand.rs` loads it and builds the same
//! controllers for every finger of the hand.)
//!
//! Run with `cargo run -p sinew-control --example hand_ticks`.

use sinew_control::{ControllerConfig, HandController, TensionLaw, table_i};
use sinew_core::TensionBounds;
use sinew_core::fixtures::{R2_STUDY_BOUNDS_LBF, r2_index};
use sinew_core::units::{degrees_to_radians, lbf_to_newtons};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let map = r2_index();
    let (lo, hi) = R2_STUDY_BOUNDS_LBF; // 2 lb and 40 lb (Sec. II-D)
    let bounds = TensionBounds::new(lbf_to_newtons(lo), lbf_to_newtons(hi))?;
    let joint = ControllerConfig::new(
        table_i::stiffness_law(),
        TensionLaw::JointSpace(table_i::joint_space_gains()),
        bounds,
    );
    let tendon = ControllerConfig::new(
        table_i::stiffness_law(),
        TensionLaw::TendonSpace(table_i::tendon_space_gains()),
        bounds,
    );
    let mut hand = HandController::from_configs([
        ("index (joint-space)", &map, &joint),
        ("index (tendon-space)", &map, &tendon),
    ])?;

    // The step of Sec. IV-B: q_d = (0, 45, 90) degrees.
    let mut setpoints = hand.setpoint_buffer();
    for s in &mut setpoints {
        for (j, deg) in [0.0, 45.0, 90.0].into_iter().enumerate() {
            s.q_d[j] = degrees_to_radians(deg);
        }
    }
    // Fake measurements: the finger moving towards the target, tensions near 10 N,
    // and on tick 3 a broken tension sensor (NaN) on one finger.
    let mut measurements = hand.measurement_buffer();
    for tick in 0..5 {
        for (i, m) in measurements.iter_mut().enumerate() {
            let progress = 0.2 * tick as f64;
            for j in 0..3 {
                m.q[j] = progress * setpoints[i].q_d[j];
            }
            m.x[..4].copy_from_slice(&[0.0020, 0.0021, 0.0019, 0.0022]);
            m.x_dot[..4].copy_from_slice(&[1e-4, -1e-4, 2e-4, 0.0]);
            m.f[..4].copy_from_slice(&[10.0, 12.0, 9.0, 11.0]);
            if tick == 3 && i == 1 {
                m.f[2] = f64::NAN;
            }
        }
        hand.tick(&measurements, &setpoints);
        println!("tick {tick}");
        for (name, cmd) in hand.names().zip(hand.commands()) {
            let mm: Vec<String> = cmd
                .x_d()
                .iter()
                .map(|x| format!("{:.4}", x * 1e3))
                .collect();
            let f_d: Vec<String> = cmd.f_d().iter().map(|f| format!("{f:.2}")).collect();
            match cmd.fault() {
                None => println!(
                    "  {name:<22} x_d = [{}] mm  f_d = [{}] N  alpha = {:.3}",
                    mm.join(", "),
                    f_d.join(", "),
                    cmd.alpha()
                ),
                Some(fault) => println!(
                    "  {name:<22} FAULT ({fault}); holding x_d = [{}] mm",
                    mm.join(", ")
                ),
            }
        }
    }
    Ok(())
}
