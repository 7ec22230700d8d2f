//! An [`Identification`] as JSON: the one form `sinew identify --json` prints and Python's
//! `sinew.identify` returns (SI units; the key names carry them).

use serde_json::{Value, json};

use crate::fit::{Estimate, Identification};
use crate::sites::{SiteFit, UnobservableKind};

/// `{value, std_error, file, determined}` of an estimate.
fn estimate(e: &Estimate) -> Value {
    json!({
        "value": e.value,
        "std_error": e.std_error,
        "file": e.file,
        "determined": e.determined,
    })
}

/// The guide-site fit: every site (file and fitted coordinates in its link frame, standard
/// errors, `null` where held), the guided tendons' residuals, the held coordinates by name.
fn sites(s: &SiteFit, tendons: &[String]) -> Value {
    let name = |k: usize| tendons.get(k).cloned().unwrap_or_default();
    json!({
        "sites": s.sites.iter().map(|p| json!({
            "tendon": name(p.tendon_index),
            "site": p.site,
            "link": p.link,
            "file_xyz_m": p.file,
            "fitted_xyz_m": p.fitted,
            "std_error_m": p.std_error,
        })).collect::<Vec<_>>(),
        "tendons": s.tendons.iter().map(|t| json!({
            "name": t.tendon,
            "residual_rms_m": t.residual_rms,
        })).collect::<Vec<_>>(),
        "unobservable": s.unobservable.iter().map(|u| json!({
            "coordinate": u.coordinate.to_string(),
            "why": match u.kind {
                UnobservableKind::NoEffect => "no effect on any length",
                UnobservableKind::Dependent => "a combination of the fitted coordinates",
            },
        })).collect::<Vec<_>>(),
        "condition": s.condition,
        "reduced_chi_square": s.reduced_chi_square,
        "iterations": s.iterations,
        "samples": s.samples,
    })
}

/// `id` as JSON: finger, joints, what was fitted, the gauge side, rows; per tendon its radii
/// (per joint the tendon crosses), stiffness, conduit friction, wrap angle, excursion offset
/// (each `{value, std_error, file, determined}`), residual RMS and condition; the gauge
/// offsets with the unobservable combinations; the guide sites; the overall condition, the
/// undetermined parameters and the warnings.
pub fn to_json(id: &Identification) -> Value {
    let tendons: Vec<Value> = id
        .tendons
        .iter()
        .map(|t| {
            json!({
                "name": t.name,
                "radii_m": t.radii.iter().zip(&id.joints)
                    .filter_map(|(e, j)| e.map(|e| json!({"joint": j, "estimate": estimate(&e)})))
                    .collect::<Vec<_>>(),
                "stiffness_n_per_m": estimate(&t.stiffness),
                "conduit_friction": estimate(&t.friction),
                "wrap_angle_rad": t.wrap_angle,
                "excursion_offset_m": estimate(&t.excursion_offset),
                "residual_rms_m": t.residual_rms,
                "condition": t.condition,
            })
        })
        .collect();
    let offsets = id.offsets.as_ref().map(|o| {
        json!({
            "offsets_n": o.value.iter().map(estimate).collect::<Vec<_>>(),
            "unobservable": o.unobservable,
            "joint_friction_nm": o.joint_friction.iter().map(estimate).collect::<Vec<_>>(),
            "rows": o.rows,
            "residual_rms_nm": o.residual_rms,
        })
    });
    let names: Vec<String> = id.tendons.iter().map(|t| t.name.clone()).collect();
    json!({
        "finger": id.finger,
        "joints": id.joints,
        "fit": id.fit.to_string(),
        "tension_gauge": id.tension_gauge.to_string(),
        "rows": id.rows,
        "tendons": tendons,
        "offsets": offsets,
        "sites": id.sites.as_ref().map(|s| sites(s, &names)),
        "condition": id.condition,
        "undetermined": id.undetermined,
        "warnings": id.warnings,
    })
}
