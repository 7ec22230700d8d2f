//! The controller parameters of the paper's Table I (Robonaut-2 index finger) and their
//! conversion to SI.
//!
//! The paper prints the gains without units. **Assumption** (reasoned in
//! `docs/controllers.md`): they are in the units the paper uses everywhere else — inches,
//! pounds-force, inch-pounds, degrees — with actuator positions x in inches and joint angles
//! in degrees for the stiffness K:
//!
//! | gain | paper unit (assumed) | SI unit |
//! |---|---|---|
//! | K (eq. 13) | in·lbf / deg | N·m / rad |
//! | k_p (eq. 18) | in / lbf | m / N |
//! | K_p joint entries (eq. 22) | rad / (in·lbf) | rad / (N·m) |
//! | K_p internal entry (eq. 22) | in / lbf | m / N |
//! | k_d (eqs. 18, 22) | s | s |
//!
//! The joint entries are radians (not degrees) per in·lbf because Pᵀ maps (q, θ) to actuator
//! travel by arc length, x = Pᵀ (q, θ) (eq. 21), which needs q in radians. Checks that
//! support this reading: the tendon-space law's equivalent joint gain k_p / (P Pᵀ)_ii is
//! (0.11, 0.046, 0.13) rad/(in·lbf) for eq. 12, the same order as Table I's 0.05 (in degrees
//! per in·lbf the joint-space law would be 50–150× weaker, yet the paper finds it faster); and
//! K in in·lbf/deg turns the 45° and 90° steps of Sec. IV-B into 9–18 in·lbf, the finger's
//! torque range (26 in·lbf max, Sec. II-D), where in·lbf/rad would give 0.16–0.31 in·lbf.
//! k_p = 0.01 in/lbf is 1/k_s for a tendon stiffness of 100 lbf/in (17.5 kN/m), eq. 17.

use sinew_core::units::{
    METRES_PER_INCH, NEWTON_METRES_PER_INCH_LBF, NEWTONS_PER_LBF, RADIANS_PER_DEGREE,
};

use sinew_core::FixedVector;

use crate::{JointSpaceGains, TendonSpaceGains, TorqueLaw};

/// Table I: diag(K), in·lbf/deg (yaw, proximal, medial); the same for both controllers.
pub const STIFFNESS_INLB_PER_DEG: [f64; 3] = [0.3, 0.2, 0.2];
/// Table I: k_d, s, for both controllers.
pub const K_D_SECONDS: f64 = 0.01;
/// Table I: tendon-space k_p, in/lbf.
pub const TENDON_K_P_IN_PER_LB: f64 = 0.01;
/// Table I: joint-space diag(K_p) joint entries, rad/(in·lbf).
pub const JOINT_K_P_RAD_PER_INLB: [f64; 3] = [0.05, 0.05, 0.05];
/// Table I: joint-space diag(K_p) internal-tension entry, in/lbf.
pub const INTERNAL_K_P_IN_PER_LB: f64 = 0.003;

/// in·lbf/deg → N·m/rad (× 6.4736).
pub fn stiffness_to_si(inlb_per_deg: f64) -> f64 {
    inlb_per_deg * NEWTON_METRES_PER_INCH_LBF / RADIANS_PER_DEGREE
}

/// in/lbf → m/N (× 5.7101e-3).
pub fn compliance_to_si(in_per_lb: f64) -> f64 {
    in_per_lb * METRES_PER_INCH / NEWTONS_PER_LBF
}

/// rad/(in·lbf) → rad/(N·m) (× 8.8507).
pub fn joint_gain_to_si(rad_per_inlb: f64) -> f64 {
    rad_per_inlb / NEWTON_METRES_PER_INCH_LBF
}

/// Table I's stiffness law (eq. 13) in SI: K = diag(1.942, 1.295, 1.295) N·m/rad.
pub fn stiffness_law() -> TorqueLaw {
    TorqueLaw::Stiffness {
        stiffness: FixedVector::from_slice(&STIFFNESS_INLB_PER_DEG.map(stiffness_to_si)),
    }
}

/// Table I's tendon-space gains in SI: k_p = 5.71e-5 m/N, k_d = 0.01 s.
pub fn tendon_space_gains() -> TendonSpaceGains {
    TendonSpaceGains {
        k_p: compliance_to_si(TENDON_K_P_IN_PER_LB),
        k_d: K_D_SECONDS,
    }
}

/// Table I's joint-space gains in SI: K_p = diag(0.443, 0.443, 0.443 rad/(N·m); 1.71e-5 m/N),
/// k_d = 0.01 s, no integrator.
pub fn joint_space_gains() -> JointSpaceGains {
    JointSpaceGains {
        k_p: FixedVector::from_slice(&JOINT_K_P_RAD_PER_INLB.map(joint_gain_to_si)),
        k_p_internal: compliance_to_si(INTERNAL_K_P_IN_PER_LB),
        k_d: K_D_SECONDS,
        integrator: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_match_hand_computed_values() {
        // 0.3 in·lbf/deg = 0.3 · 0.1129848 N·m / 0.01745329 rad = 1.942066 N·m/rad
        assert!((stiffness_to_si(0.3) - 1.942_066).abs() < 1e-5);
        // 0.01 in/lbf = 0.000254 m / 4.448222 N = 5.71015e-5 m/N
        assert!((compliance_to_si(0.01) - 5.710_15e-5).abs() < 1e-9);
        // 0.05 rad/(in·lbf) = 0.05 / 0.1129848 = 0.442537 rad/(N·m)
        assert!((joint_gain_to_si(0.05) - 0.442_537).abs() < 1e-5);
    }

    #[test]
    fn gain_sets_carry_the_table() {
        let TorqueLaw::Stiffness { stiffness } = stiffness_law() else {
            panic!("stiffness_law must be a stiffness law");
        };
        assert_eq!(stiffness.len(), 3);
        assert!(stiffness[0] > stiffness[1] && stiffness[1] == stiffness[2]);
        let j = joint_space_gains();
        assert_eq!(j.k_p.len(), 3);
        assert!(j.k_p_internal < compliance_to_si(TENDON_K_P_IN_PER_LB));
        assert_eq!(tendon_space_gains().k_d, j.k_d);
    }
}
