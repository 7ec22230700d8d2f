//! Unit conversions between the paper's imperial units and SI.
//!
//! sinew works in SI throughout (m, N, N·m, rad). The paper (eq. 12, Sec. II-D, Sec. IV)
//! states radii in inches, tensions in pounds-force and torques in inch-pounds.

/// Metres per inch (exact by definition).
pub const METRES_PER_INCH: f64 = 0.0254;
/// Newtons per pound-force (exact by definition: 0.45359237 kg × 9.80665 m/s²).
pub const NEWTONS_PER_LBF: f64 = 4.448_221_615_260_5;
/// Newton-metres per inch-pound-force.
pub const NEWTON_METRES_PER_INCH_LBF: f64 = METRES_PER_INCH * NEWTONS_PER_LBF;
/// Radians per degree.
pub const RADIANS_PER_DEGREE: f64 = core::f64::consts::PI / 180.0;

/// Inches to metres.
pub fn inches_to_metres(x: f64) -> f64 {
    x * METRES_PER_INCH
}
/// Metres to inches.
pub fn metres_to_inches(x: f64) -> f64 {
    x / METRES_PER_INCH
}
/// Pounds-force to newtons.
pub fn lbf_to_newtons(x: f64) -> f64 {
    x * NEWTONS_PER_LBF
}
/// Newtons to pounds-force.
pub fn newtons_to_lbf(x: f64) -> f64 {
    x / NEWTONS_PER_LBF
}
/// Inch-pounds-force to newton-metres.
pub fn inch_lbf_to_newton_metres(x: f64) -> f64 {
    x * NEWTON_METRES_PER_INCH_LBF
}
/// Newton-metres to inch-pounds-force.
pub fn newton_metres_to_inch_lbf(x: f64) -> f64 {
    x / NEWTON_METRES_PER_INCH_LBF
}
/// Degrees to radians.
pub fn degrees_to_radians(x: f64) -> f64 {
    x * RADIANS_PER_DEGREE
}
/// Radians to degrees.
pub fn radians_to_degrees(x: f64) -> f64 {
    x / RADIANS_PER_DEGREE
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_known_values() {
        assert!((lbf_to_newtons(40.0) - 177.928_864_610_42).abs() < 1e-9);
        assert!((inches_to_metres(0.15) - 0.00381).abs() < 1e-15);
        assert!((inch_lbf_to_newton_metres(1.0) - 0.112_984_829_027_616_7).abs() < 1e-12);
        for x in [-3.0, 0.0, 1.5, 1e6] {
            assert!((newtons_to_lbf(lbf_to_newtons(x)) - x).abs() <= 1e-12 * x.abs().max(1.0));
            assert!((metres_to_inches(inches_to_metres(x)) - x).abs() <= 1e-12 * x.abs().max(1.0));
            assert!(
                (radians_to_degrees(degrees_to_radians(x)) - x).abs() <= 1e-12 * x.abs().max(1.0)
            );
            assert!(
                (newton_metres_to_inch_lbf(inch_lbf_to_newton_metres(x)) - x).abs()
                    <= 1e-12 * x.abs().max(1.0)
            );
        }
    }
}
