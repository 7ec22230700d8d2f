//! Times one physics step of one Robonaut-2-like index finger (3 actuated joints, a mimic
//! distal joint, 4 tendons of eq. 12 with conduit friction, joint limits, one hard stop).
//! Then the reference hand of `hands/robonaut2/hand.urdf` (all its fingers) as one
//! [`HandSim`]. A quick measurement for the report, not a benchmark: `cargo run --release -p
//! sinew-sim --example step_timing [STEPS]`.

use std::time::Instant;

use sinew_sim::{
    ConduitParams, FingerChain, FingerModel, FingerParams, FingerSim, HandSim, HardStop,
    StopParams, StopSide, TendonParams, TendonVector,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut bodies = sinew_sim::fixtures::r2_like_index_bodies(1.0);
    let limits = [(-0.35, 0.35), (-0.1, 1.6), (0.0, 1.6), (0.0, 1.6)];
    for (b, l) in bodies.iter_mut().zip(limits) {
        b.limits = Some(l);
        b.damping = 0.002;
        b.friction = 0.001;
    }
    let chain = FingerChain::new(bodies)?;
    let mut params = FingerParams::defaults(4);
    params.hard_stops = vec![HardStop {
        body: 1,
        position: 0.8,
        side: StopSide::Upper,
        params: StopParams::default(),
    }];
    let model = FingerModel::new(chain, sinew_core::fixtures::r2_index(), &params)?;
    let bound = *model.step_bound();
    let mut sim = FingerSim::new(model, &[0.0, 0.3, 0.5], 10.0)?;
    let x0 = sim.state().x;
    let dt = 1e-4;
    let steps: usize = match std::env::args().nth(1) {
        Some(a) => a.parse()?,
        None => 1_000_000,
    };
    let start = Instant::now();
    for s in 0..steps {
        // A slow triangle on tendon 1 so that the conduits slide and the stop engages.
        let phase = ((s % 20_000) as f64 / 10_000.0 - 1.0).abs();
        let cmd = [x0[0] + 0.004 * (1.0 - phase), x0[1], x0[2], x0[3]];
        sim.step(dt, &cmd)?;
    }
    let wall = start.elapsed().as_secs_f64();
    let per_step = wall / steps as f64;
    println!(
        "step bound: {:.3e} s (ω_max {:.0} rad/s, limited by the {})",
        bound.max_step, bound.omega_max, bound.limited_by
    );
    println!(
        "{steps} steps in {wall:.3} s: {:.3} µs per step",
        per_step * 1e6
    );
    println!(
        "one finger at 10 kHz: {:.0}× real time; five such fingers: {:.0}×",
        1.0 / (per_step * 1e4),
        1.0 / (5.0 * per_step * 1e4)
    );
    println!("final q = {:?}", &sim.state().q[..3]);
    reference_hand(steps)
}

/// Steps the reference hand file's fingers (eq. 12 map for each) together.
fn reference_hand(steps: usize) -> Result<(), Box<dyn std::error::Error>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../hands/robonaut2/hand.urdf"
    );
    let robot = sinew_sim::urdf_rs::read_file(path)?;
    let mut fingers = Vec::new();
    for prefix in ["index", "middle", "ring", "little", "thumb"] {
        let names = [
            format!("{prefix}_yaw"),
            format!("{prefix}_proximal"),
            format!("{prefix}_medial"),
        ];
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let Ok(chain) = FingerChain::from_urdf(&robot, &refs) else {
            continue;
        };
        let mut params = FingerParams::defaults(4);
        // The hand file's annotations for these fingers (k_s, c_s, μ, Θ).
        params.tendons = vec![TendonParams::from_optional(Some(20_000.0), Some(20.0)); 4];
        params.conduits =
            vec![ConduitParams::from_optional(Some(0.1), Some(std::f64::consts::PI)); 4];
        let model = FingerModel::new(chain, sinew_core::fixtures::r2_index(), &params)?;
        fingers.push(FingerSim::new(model, &[0.0, 0.3, 0.5], 10.0)?);
    }
    let count = fingers.len();
    let mut hand = HandSim::new(fingers, 1e-4)?;
    let x0: Vec<TendonVector> = hand.fingers().iter().map(|f| f.state().x).collect();
    let mut cmds = x0.clone();
    let start = Instant::now();
    for s in 0..steps {
        let phase = ((s % 20_000) as f64 / 10_000.0 - 1.0).abs();
        for (c, x) in cmds.iter_mut().zip(&x0) {
            c[0] = x[0] + 0.004 * (1.0 - phase);
        }
        hand.step(&cmds)?;
    }
    let wall = start.elapsed().as_secs_f64();
    let per_step = wall / steps as f64;
    println!(
        "reference hand ({count} fingers): {:.3} µs per hand step, {:.0}× real time at 10 kHz",
        per_step * 1e6,
        1.0 / (per_step * 1e4)
    );
    Ok(())
}
