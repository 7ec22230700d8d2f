//! Loads the reference hand file, builds one joint-space controller per finger and runs a few
//! ticks on fake measurements.
//!
//! `cargo run -p sinew --example reference_hand` (from the repository's top folder).

use sinew::control::{ControllerConfig, HandController, TensionLaw, table_i};
use sinew::core::units::degrees_to_radians;
use sinew::urdf::Hand;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "hands/robonaut2/hand.urdf".into());
    let hand = Hand::from_file(&path)?;
    println!(
        "hand `{}` from {path}: {} fingers",
        hand.name(),
        hand.fingers().len()
    );

    // One controller per finger: Table I's stiffness and joint-space gains (eq. 22), the
    // finger's own tension bounds from the hand file.
    let configs: Vec<(String, ControllerConfig)> = hand
        .fingers()
        .iter()
        .map(|f| {
            let config = ControllerConfig::new(
                table_i::stiffness_law(),
                TensionLaw::JointSpace(table_i::joint_space_gains()),
                f.bounds(),
            );
            (f.name().to_string(), config)
        })
        .collect();
    let mut controller = HandController::from_configs(
        hand.fingers()
            .iter()
            .zip(&configs)
            .map(|(f, (name, c))| (name.as_str(), f.map(), c)),
    )?;

    // Setpoints: flex every finger's second and third joints by 30° and 60°.
    let mut setpoints = controller.setpoint_buffer();
    for s in &mut setpoints {
        s.q_d[1] = degrees_to_radians(30.0);
        s.q_d[2] = degrees_to_radians(60.0);
    }
    // Fake measurements: every finger at rest at q = 0 with 12 N on each tendon.
    let mut measurements = controller.measurement_buffer();
    for m in &mut measurements {
        let tendons = m.joints + 1;
        m.f[..tendons].iter_mut().for_each(|f| *f = 12.0);
    }
    for tick in 0..3 {
        controller.tick(&measurements, &setpoints);
        println!("tick {tick}");
        for (name, cmd) in controller.names().zip(controller.commands()) {
            let mm: Vec<String> = cmd
                .x_d()
                .iter()
                .map(|x| format!("{:+.4}", x * 1e3))
                .collect();
            let tau: Vec<String> = cmd.tau_d().iter().map(|t| format!("{t:+.3}")).collect();
            println!(
                "  {name:<8} tau_d = [{}] N·m  x_d = [{}] mm  alpha = {:.3}",
                tau.join(", "),
                mm.join(", "),
                cmd.alpha()
            );
        }
    }
    Ok(())
}
