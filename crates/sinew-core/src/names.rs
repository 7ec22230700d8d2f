//! Names in files, on command lines and in Python: [`UnknownName`], the one error for a name
//! that is not one of a type's, and [`Method`]'s `FromStr` / `Display`. Each named type owns
//! its names (`Method` here, `LawKind` and `TorqueMode` in sinew-control, `TensionGauge` in
//! sinew-urdf); every front end parses with `str::parse` and prints with `Display`.

use core::fmt;
use core::str::FromStr;

use crate::Method;

/// A name that is not one of a type's: which kind of name, and the accepted ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct UnknownName {
    /// What was being named (`"distribution method"`, `"tension law"`, …).
    pub what: &'static str,
    /// The accepted names.
    pub accepted: &'static [&'static str],
}

impl UnknownName {
    /// The error for `what`, accepting `accepted`.
    pub const fn new(what: &'static str, accepted: &'static [&'static str]) -> Self {
        Self { what, accepted }
    }
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown {}: use one of ", self.what)?;
        for (i, name) in self.accepted.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(name)?;
        }
        Ok(())
    }
}

impl core::error::Error for UnknownName {}

impl Method {
    /// Every method's name ([`Method::name`]), as accepted by `str::parse`.
    pub const NAMES: [&'static str; 2] = ["exact", "paper"];
}

/// `"exact"` → [`Method::Exact`], `"paper"` → [`Method::PAPER`] (the paper's cap of one
/// iteration; set `iterations` after parsing for another).
impl FromStr for Method {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "exact" => Ok(Method::Exact),
            "paper" => Ok(Method::PAPER),
            _ => Err(UnknownName::new("distribution method", &Method::NAMES)),
        }
    }
}

/// [`Method::name`].
impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_names_round_trip_and_unknown_ones_list_the_accepted() {
        for m in [Method::Exact, Method::PAPER] {
            assert_eq!(m.to_string().parse::<Method>(), Ok(m));
            assert!(Method::NAMES.contains(&m.name()));
        }
        let e = "simplex".parse::<Method>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown distribution method: use one of exact, paper"
        );
    }
}
