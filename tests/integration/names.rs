//! One name per concept: scenario files and the CLI parse law, mode, method and gauge side
//! with the owning types' `FromStr`, and an unknown name is refused listing the accepted
//! ones. `mode = "impedance"` is the stiffness mode with damping.

use sinew_control::{TorqueLaw, TorqueMode};
use sinew_scenario::scenario::Scenario;

use crate::support::sinew;
use crate::urdf_hands::hands_dir;

fn scenario(finger: &str, run: &str) -> Result<Scenario, String> {
    let text = format!(
        "hand = \"examples/planar_2dof.urdf\"\nduration_s = 0.1\n[[fingers]]\nname = \"finger\"\n{finger}\n[[runs]]\n{run}\n"
    );
    Scenario::from_str(&text, "names.toml", &hands_dir(), "names").map_err(|e| e.to_string())
}

#[test]
fn scenario_names_are_the_types_names() {
    let ok = scenario(
        "mode = \"stiffness\"\nmethod = \"paper\"",
        "controller = \"joint_space_pi\"\ntension_gauge = \"finger\"",
    )
    .unwrap();
    assert_eq!(ok.runs()[0].controller.to_string(), "joint_space_pi");
    assert_eq!(ok.controller_config(0, 0).method.to_string(), "paper");
    let cases = [
        (
            "mode = \"wiggle\"",
            "controller = \"joint_space\"",
            "fingers[0].mode",
            "unknown torque mode: use one of stiffness, impedance, torque",
        ),
        (
            "mode = \"stiffness\"\nmethod = \"simplex\"",
            "controller = \"joint_space\"",
            "fingers[0].method",
            "unknown distribution method: use one of exact, paper",
        ),
        (
            "mode = \"stiffness\"",
            "controller = \"pid\"",
            "runs[0].controller",
            "unknown tension law: use one of tendon_space, joint_space, tendon_space_pi, joint_space_pi",
        ),
        (
            "mode = \"stiffness\"",
            "controller = \"joint_space\"\ntension_gauge = \"palm\"",
            "runs[0].tension_gauge",
            "unknown tension gauge side: use one of actuator, finger",
        ),
        (
            "mode = \"impedance\"",
            "controller = \"joint_space\"",
            "fingers[0].damping_nms_per_rad",
            "needs damping_nms_per_rad",
        ),
    ];
    for (finger, run, key, message) in cases {
        let e = scenario(finger, run).unwrap_err();
        assert!(e.contains(key) && e.contains(message), "{e}");
    }
}

#[test]
fn impedance_mode_is_stiffness_with_damping() {
    let damping = "damping_nms_per_rad = [0.01, 0.01]";
    let a = scenario(
        &format!("mode = \"impedance\"\n{damping}"),
        "controller = \"joint_space\"",
    )
    .unwrap();
    let b = scenario(
        &format!("mode = \"stiffness\"\n{damping}"),
        "controller = \"joint_space\"",
    )
    .unwrap();
    let ca = a.controller_config(0, 0);
    assert_eq!(ca, b.controller_config(0, 0));
    assert_eq!(ca.torque.mode(), TorqueMode::Impedance);
    assert!(matches!(ca.torque, TorqueLaw::Impedance { .. }));
}

#[test]
fn the_cli_parses_the_method_by_its_name() {
    let hand = hands_dir().join("examples/planar_2dof.urdf");
    let hand = hand.to_str().unwrap();
    let ok = sinew(&[
        "distribute",
        hand,
        "--finger",
        "finger",
        "--torque",
        "0.1,0",
        "--method",
        "paper",
        "--json",
    ]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    assert!(ok.stdout.contains("\"method\": \"paper\""), "{}", ok.stdout);
    let bad = sinew(&[
        "distribute",
        hand,
        "--finger",
        "finger",
        "--torque",
        "0.1,0",
        "--method",
        "simplex",
    ]);
    assert_ne!(bad.code, 0);
    assert!(
        bad.stderr.contains("exact") && bad.stderr.contains("paper"),
        "{}",
        bad.stderr
    );
}

#[test]
fn an_unknown_gain_source_lists_the_accepted_ones() {
    let e = scenario(
        "mode = \"stiffness\"",
        "controller = \"joint_space\"\ngain_defaults = \"guessed\"",
    )
    .unwrap_err();
    assert!(
        e.contains("gain_defaults")
            && e.contains("unknown gain source: use one of derived, table_i"),
        "{e}"
    );
    let ok = scenario(
        "mode = \"stiffness\"",
        "controller = \"joint_space\"\ngain_defaults = \"table_i\"",
    );
    assert!(ok.is_ok());
}
