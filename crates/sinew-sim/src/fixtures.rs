//! A hand-built test chain shared by the examples and the tests.

use crate::chain::{BodySpec, Coupling};

/// The moving bodies of an R2-like index finger, base to tip: yaw (about z at
/// (0.09, 0.02, 0) m from the base), proximal and medial pitch (about y), and a distal pitch
/// joint that mimics the medial joint with `mimic_ratio` (1 for Robonaut 2). Joint offsets and
/// masses are those of the index finger in `hands/robonaut2/hand.urdf`, the diagonal inertias
/// rounded from it — assumptions of a human-scale finger, as there (the paper gives none). No
/// damping, friction or limits: callers add what they test.
pub fn r2_like_index_bodies(mimic_ratio: f64) -> Vec<BodySpec> {
    vec![
        BodySpec::simple(
            "yaw",
            Coupling::Actuated(0),
            [0.09, 0.02, 0.0],
            [0.0, 0.0, 1.0],
            0.005,
            [0.0; 3],
            [1.6e-7, 1.2e-7, 1.2e-7],
        ),
        BodySpec::simple(
            "proximal",
            Coupling::Actuated(1),
            [0.0; 3],
            [0.0, 1.0, 0.0],
            0.020,
            [0.0225, 0.0, 0.0],
            [8.1e-7, 3.78e-6, 3.78e-6],
        ),
        BodySpec::simple(
            "medial",
            Coupling::Actuated(2),
            [0.045, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            0.010,
            [0.0125, 0.0, 0.0],
            [3.2e-7, 6.8e-7, 6.8e-7],
        ),
        BodySpec::simple(
            "distal",
            Coupling::Mimic {
                master: 2,
                multiplier: mimic_ratio,
                offset: 0.0,
            },
            [0.025, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            0.006,
            [0.010, 0.0, 0.0],
            [1.47e-7, 2.7e-7, 2.7e-7],
        ),
    ]
}
