//! `--units si|imperial`: conversion of the CLI's inputs and outputs.
//!
//! Internally everything is SI (N, m, N·m). Imperial is the paper's: lbf, in, in·lbf.

use clap::ValueEnum;
use sinew_core::units as conv;

/// The unit system of a command's inputs and outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum Units {
    /// N, m, N·m.
    #[default]
    Si,
    /// lbf, in, in·lbf (the paper's units).
    Imperial,
}

impl Units {
    /// `"si"` or `"imperial"`.
    pub fn name(self) -> &'static str {
        match self {
            Units::Si => "si",
            Units::Imperial => "imperial",
        }
    }

    /// A tension given in these units, in newtons.
    pub fn force_to_si(self, x: f64) -> f64 {
        match self {
            Units::Si => x,
            Units::Imperial => conv::lbf_to_newtons(x),
        }
    }

    /// A tension in newtons, in these units.
    pub fn force_from_si(self, x: f64) -> f64 {
        match self {
            Units::Si => x,
            Units::Imperial => conv::newtons_to_lbf(x),
        }
    }

    /// A torque given in these units, in newton-metres.
    pub fn torque_to_si(self, x: f64) -> f64 {
        match self {
            Units::Si => x,
            Units::Imperial => conv::inch_lbf_to_newton_metres(x),
        }
    }

    /// A torque in newton-metres, in these units.
    pub fn torque_from_si(self, x: f64) -> f64 {
        match self {
            Units::Si => x,
            Units::Imperial => conv::newton_metres_to_inch_lbf(x),
        }
    }

    /// A length (radius) in metres, in these units.
    pub fn length_from_si(self, x: f64) -> f64 {
        match self {
            Units::Si => x,
            Units::Imperial => conv::metres_to_inches(x),
        }
    }

    /// An inverse length (entries of A, tension per torque) in 1/m, in these units (1/in).
    pub fn inverse_length_from_si(self, x: f64) -> f64 {
        match self {
            Units::Si => x,
            Units::Imperial => conv::inches_to_metres(x),
        }
    }

    /// Unit of tension.
    pub fn force_unit(self) -> &'static str {
        match self {
            Units::Si => "N",
            Units::Imperial => "lbf",
        }
    }

    /// Unit of torque.
    pub fn torque_unit(self) -> &'static str {
        match self {
            Units::Si => "N·m",
            Units::Imperial => "in·lbf",
        }
    }

    /// Unit of length.
    pub fn length_unit(self) -> &'static str {
        match self {
            Units::Si => "m",
            Units::Imperial => "in",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn imperial_round_trips_and_matches_the_paper() {
        let u = Units::Imperial;
        assert!((u.force_to_si(40.0) - 177.928_864_6).abs() < 1e-6);
        assert!((u.torque_to_si(26.0) - 2.937_605_55).abs() < 1e-6);
        assert!((u.length_from_si(0.00381) - 0.15).abs() < 1e-12);
        // A has units of 1/length: 1 per inch is 1/0.0254 per metre.
        assert!((u.inverse_length_from_si(1.0 / 0.0254) - 1.0).abs() < 1e-12);
        for x in [-3.5, 0.0, 12.25] {
            assert!((u.force_from_si(u.force_to_si(x)) - x).abs() < 1e-12);
            assert!((u.torque_from_si(u.torque_to_si(x)) - x).abs() < 1e-12);
            assert_eq!(Units::Si.force_to_si(x), x);
        }
    }
}
