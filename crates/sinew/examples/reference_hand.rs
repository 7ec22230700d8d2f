//! Loads a hand file (the reference hand by default), builds one joint-space controller per
//! finger with the defaults derived for it and runs a few ticks on fake measurements.
//!
//! `cargo run -p sinew --example reference_hand [-- HAND]` (from the repository's top folder).

use sinew::ForHand;
use sinew::control::{DriveStiffness, HandController, LawKind};
use sinew::core::units::degrees_to_radians;
use sinew::scenario::GainInputs;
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

    // One controller per finger: the stiffness law and the joint-space law (eq. 22) with gains
    // derived from the hand file alone (tendon map, bounds, tendon stiffness and conduits) for
    // a drive whose position loop integrates, at 1 kHz. No simulator model.
    let configs = hand
        .fingers()
        .iter()
        .map(|f| {
            GainInputs::of_finger(f, DriveStiffness::Integrating, 1e-3, true).controller_config(
                f.map(),
                f.bounds(),
                LawKind::JointSpace,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut controller = HandController::for_hand(&hand, &configs)?;

    // Setpoints: flex every joint of every finger by 20°.
    let mut setpoints = controller.setpoint_buffer();
    for s in &mut setpoints {
        let n = s.joints;
        s.q_d[..n].fill(degrees_to_radians(20.0));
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
