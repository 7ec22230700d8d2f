//! The capability figures of the R2 index finger (sinew-core's `capability`): the torque
//! polytope's facets, each joint's torque alone and the capacity margin of a box.

use std::hint::black_box;

use serde_json::{Value, json};
use sinew_core::{TendonMap, TensionBounds, TorquePolytope, max_joint_torques};

use crate::interleaved_medians;

/// Adds `torque_polytope`, `max_joint_torques` and `capacity_margin` (median ns per call) for
/// `map` with `bounds` to `results`.
pub fn capability_cases(
    results: &mut serde_json::Map<String, Value>,
    map: &TendonMap,
    bounds: TensionBounds,
) {
    const CALLS: usize = 20_000;
    let mut polytope = TorquePolytope::new();
    let mut ranges = [[0.0; 2]; 3];
    let reference = TorquePolytope::of(map, &bounds);
    let (lo, hi) = ([-0.3, -0.2, -0.2], [0.3, 0.6, 0.2]);
    let medians = interleaved_medians(
        9,
        CALLS,
        &mut [
            &mut || {
                for _ in 0..CALLS {
                    polytope.compute(black_box(map), black_box(&bounds));
                    black_box(&polytope);
                }
            },
            &mut || {
                for _ in 0..CALLS {
                    black_box(max_joint_torques(black_box(map), &bounds, &mut ranges)).ok();
                }
            },
            &mut || {
                for _ in 0..CALLS {
                    black_box(reference.capacity_margin(black_box(&lo), black_box(&hi))).ok();
                }
            },
        ],
    );
    results.insert(
        "torque_polytope".into(),
        json!({ "ns_per_call": medians[0], "facets": reference.len() }),
    );
    results.insert(
        "max_joint_torques".into(),
        json!({ "ns_per_call": medians[1] }),
    );
    results.insert(
        "capacity_margin".into(),
        json!({ "ns_per_call": medians[2], "what": "a 3-joint box: 8 corners × the facets" }),
    );
}
