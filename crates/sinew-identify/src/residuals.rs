//! The residual series of the excursion equation, x_k − (c_k + Σ_i R_ik q_i + (f_k − o_k)
//! e^{−β_k w_k} / k_k), along a log: with the identified parameters, or with the hand file's
//! (the "before" of `docs/identification.md`'s plots).

use sinew_urdf::Hand;

use crate::fit::{
    Data, Identification, IdentifyError, IdentifyOptions, check_shape, friction_states,
};
use crate::log::Log;

/// The residual of every tendon's excursion equation at every row of `log`, m
/// (`out[tendon][row]`). With `id`, its radii, stiffness, conduit friction, gauge offsets and
/// constants c_k; with `None`, the hand file's radii, stiffness and conduit friction (the
/// wrap angle and μ as `options.conduit_friction` says), zero offsets, and c_k the mean that
/// makes each residual's mean zero (c_k is never in the file). The friction state w_k is
/// rebuilt from the log as [`crate::identify`] does.
///
/// # Errors
/// [`IdentifyError::NoFinger`], [`IdentifyError::Shape`] for a log of another finger,
/// [`IdentifyError::GuidedResiduals`] for a finger with guide sites.
pub fn excursion_residuals(
    hand: &Hand,
    finger: &str,
    log: &Log,
    options: &IdentifyOptions,
    id: Option<&Identification>,
) -> Result<Vec<Vec<f64>>, IdentifyError> {
    let f = hand.finger(finger).ok_or_else(|| IdentifyError::NoFinger {
        name: finger.to_string(),
    })?;
    if f.posture_dependent() {
        return Err(IdentifyError::GuidedResiduals {
            finger: finger.to_string(),
        });
    }
    let (n, m) = (f.joints().len(), f.tendons().len());
    check_shape(f, log)?;
    if let Some(id) = id
        && (id.tendons.len() != m || id.joints.len() != n)
    {
        return Err(IdentifyError::Shape {
            finger: finger.to_string(),
            what: "tendons of the identification",
            found: id.tendons.len(),
            expected: m,
        });
    }
    let gauge = options
        .tension_gauge
        .or(f.tension_gauge())
        .unwrap_or_default();
    let map = f.map();
    let (radii, compliance, beta, offsets) = match id {
        Some(id) => (
            id.radii(),
            id.stiffness().iter().map(|k| 1.0 / k).collect::<Vec<_>>(),
            (id.tendons.iter())
                .map(|t| t.friction.value * t.wrap_angle)
                .collect::<Vec<_>>(),
            // The log's tensions already have the file's offsets taken out.
            (id.offsets().iter().zip(f.tendons()))
                .map(|(o, t)| o - t.gauge_offset_or_default())
                .collect(),
        ),
        None => (
            (0..n).map(|i| map.radii(i).to_vec()).collect(),
            (f.tendons().iter())
                .map(|t| 1.0 / t.stiffness_or_default())
                .collect(),
            (f.tendons().iter())
                .map(|t| {
                    if !options.conduit_friction || gauge == sinew_urdf::TensionGauge::Finger {
                        0.0
                    } else {
                        sinew_sim::ConduitParams::of_tendon(t).coulomb * t.wrap_angle_or_default()
                    }
                })
                .collect(),
            vec![0.0; m],
        ),
    };
    let data = Data { log, n, m };
    let states = friction_states(&data, &radii, options.presliding);
    let rows = log.len();
    let mut out = Vec::with_capacity(m);
    for k in 0..m {
        let mut r: Vec<f64> = (0..rows)
            .map(|row| {
                let e: f64 = (0..n).map(|i| radii[i][k] * log.q[row][i]).sum();
                let stretch = (log.f[row][k] - offsets[k])
                    * (-beta[k] * states[k][row]).exp()
                    * compliance[k];
                log.x[row][k] - e - stretch
            })
            .collect();
        let c = match id {
            Some(id) => id.tendons[k].excursion_offset.value,
            None => r.iter().sum::<f64>() / rows.max(1) as f64,
        };
        for v in &mut r {
            *v -= c;
        }
        out.push(r);
    }
    Ok(out)
}
