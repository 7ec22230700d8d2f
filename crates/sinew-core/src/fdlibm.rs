//! fdlibm's minimax coefficients for sin and cos on [−π/4, π/4] (`__kernel_sin`,
//! `__kernel_cos`, error below 1 ulp there), shared by sinew's own sin/cos kernels: the
//! routing's (`sinew-core`) and the simulator's two-lane one (`sinew-sim`).
//!
//! sin r = r + r³ (S1 + z S2 + … + z⁵ S6) and cos r = 1 − z/2 + z² (C1 + z C2 + … + z⁵ C6),
//! z = r². Each kernel groups the terms its own way (the groupings decide the bits).

// The coefficients as fdlibm publishes them (more digits than an f64 holds; the compiler
// rounds to the intended doubles).
#![allow(clippy::excessive_precision)]

/// `__kernel_sin` S1.
pub const S1: f64 = -1.666_666_666_666_663_243_48e-1;
/// `__kernel_sin` S2.
pub const S2: f64 = 8.333_333_333_322_489_461_24e-3;
/// `__kernel_sin` S3.
pub const S3: f64 = -1.984_126_982_985_794_931_34e-4;
/// `__kernel_sin` S4.
pub const S4: f64 = 2.755_731_370_707_006_767_89e-6;
/// `__kernel_sin` S5.
pub const S5: f64 = -2.505_076_025_340_686_341_95e-8;
/// `__kernel_sin` S6.
pub const S6: f64 = 1.589_690_995_211_550_102_21e-10;

/// `__kernel_cos` C1.
pub const C1: f64 = 4.166_666_666_666_660_190_37e-2;
/// `__kernel_cos` C2.
pub const C2: f64 = -1.388_888_888_887_410_957_49e-3;
/// `__kernel_cos` C3.
pub const C3: f64 = 2.480_158_728_947_672_941_78e-5;
/// `__kernel_cos` C4.
pub const C4: f64 = -2.755_731_435_139_066_330_35e-7;
/// `__kernel_cos` C5.
pub const C5: f64 = 2.087_572_321_298_174_827_90e-9;
/// `__kernel_cos` C6.
pub const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// 1.5 · 2⁵²: adding it to |y| < 2⁵¹ rounds y to an integer (to nearest, ties to even) that
/// sits in the low bits of the sum's mantissa, in two's complement (the quadrant of an angle
/// reduced by π/2 without a branch).
pub const ROUNDER: f64 = 6_755_399_441_055_744.0;
