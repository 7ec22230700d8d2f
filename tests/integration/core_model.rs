//! Tendon-map construction, validation errors and the R2 index finger (eqs. 1–3, 9, 11, 12).

use faer::Mat;
use sinew_core::fixtures::{R2_INDEX_INTERNAL, r2_index, r2_index_radii};
use sinew_core::units::{lbf_to_newtons, newtons_to_lbf};
use sinew_core::{BoundsError, ModelError, TendonMap, TensionBounds};

/// R⁺ = Rᵀ (R Rᵀ)⁻¹ by Gauss-Jordan elimination: independent of the SVD used in the crate.
fn pinv_normal_equations(r: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = r.len();
    let m = r[0].len();
    let mut g = vec![vec![0.0; 2 * n]; n];
    for i in 0..n {
        for j in 0..n {
            g[i][j] = (0..m).map(|k| r[i][k] * r[j][k]).sum();
        }
        g[i][n + i] = 1.0;
    }
    for c in 0..n {
        let p = (c..n)
            .max_by(|&a, &b| g[a][c].abs().total_cmp(&g[b][c].abs()))
            .unwrap();
        g.swap(c, p);
        let d = g[c][c];
        g[c].iter_mut().for_each(|x| *x /= d);
        for i in 0..n {
            if i != c {
                let f = g[i][c];
                let row_c = g[c].clone();
                g[i].iter_mut().zip(&row_c).for_each(|(x, y)| *x -= f * y);
            }
        }
    }
    (0..m)
        .map(|k| {
            (0..n)
                .map(|j| (0..n).map(|i| r[i][k] * g[i][n + j]).sum())
                .collect()
        })
        .collect()
}

fn rows(map: &TendonMap) -> Vec<Vec<f64>> {
    (0..map.joints()).map(|i| map.radii(i).to_vec()).collect()
}

#[test]
fn r2_index_existence_bound_and_balance() {
    let map = r2_index();
    assert_eq!((map.joints(), map.tendons()), (3, 4));
    // Eq. 9 with f_min = 2 lb: the paper rounds to 4 lb; the exact figure is 3.75–3.77 lb.
    let required_lb = newtons_to_lbf(map.required_f_max(lbf_to_newtons(2.0)));
    assert!(
        (3.75..=3.77).contains(&((required_lb * 1e6).round() / 1e6)),
        "required f_max = {required_lb} lb"
    );
    assert!(!map.is_balanced(), "eq. 12's columns do not sum to zero");
    assert!(map.imbalance() > 1.8);
    let report = map.report();
    assert!(!report.balanced);
    assert!(report.column_sums.iter().any(|s| s.abs() > 1e-3));
    assert!(report.condition_number > 1.0 && report.condition_number.is_finite());
    // The printed W is orthogonal to R to the paper's three digits only.
    assert!(report.orthogonality_residual > 1e-5 && report.orthogonality_residual < 1e-2);
    assert!(report.inverse_residual < 1e-12);
    // The study's bounds satisfy eq. 9; bounds under the required f_max do not.
    assert!(
        map.check_bounds(&TensionBounds::new(lbf_to_newtons(2.0), lbf_to_newtons(40.0)).unwrap())
            .is_ok()
    );
    let err =
        map.check_bounds(&TensionBounds::new(lbf_to_newtons(2.0), lbf_to_newtons(3.7)).unwrap());
    match err {
        Err(BoundsError::BelowExistenceBound { required, .. }) => {
            assert!((newtons_to_lbf(required) - required_lb).abs() < 1e-12)
        }
        other => panic!("expected BelowExistenceBound, got {other:?}"),
    }
}

#[test]
fn p_inverse_inverts_p_for_a_non_orthogonal_w() {
    let map = r2_index();
    let r = rows(&map);
    let mut p = Mat::<f64>::zeros(4, 4);
    for k in 0..4 {
        for i in 0..3 {
            p[(i, k)] = r[i][k];
        }
        p[(3, k)] = R2_INDEX_INTERNAL[k];
    }
    for i in 0..4 {
        for j in 0..4 {
            let v: f64 = (0..4)
                .map(|k| p[(i, k)] * if j < 3 { map.a_row(k)[j] } else { map.a()[k] })
                .sum();
            assert!(
                (v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12,
                "P·P⁻¹[{i}][{j}] = {v}"
            );
        }
    }
    // With this W (not exactly orthogonal), A differs from R⁺.
    let pinv = pinv_normal_equations(&r);
    let diff = (0..4)
        .flat_map(|k| (0..3).map(move |j| (k, j)))
        .map(|(k, j)| (map.a_row(k)[j] - pinv[k][j]).abs())
        .fold(0.0, f64::max);
    assert!(diff > 1e-6, "A should not equal R⁺ for a non-orthogonal W");
}

#[test]
fn orthogonal_w_gives_pseudoinverses() {
    // Default W is the unit null vector: eq. 3, A = R⁺ and a = W⁺ = Wᵀ / |W|².
    let map = TendonMap::new(&r2_index_radii(), None).unwrap();
    assert!(map.orthogonality_residual() < 1e-12);
    let pinv = pinv_normal_equations(&rows(&map));
    for k in 0..4 {
        for j in 0..3 {
            assert!((map.a_row(k)[j] - pinv[k][j]).abs() < 1e-9 * pinv[k][j].abs().max(1.0));
        }
    }
    let w = map.internal_row();
    let ww: f64 = w.iter().map(|x| x * x).sum();
    for k in 0..4 {
        assert!((map.a()[k] - w[k] / ww).abs() < 1e-12);
    }
    // An explicitly orthogonal W scaled by 3: a = W⁺ still.
    let w3: Vec<f64> = w.iter().map(|x| 3.0 * x).collect();
    let map3 = TendonMap::new(&r2_index_radii(), Some(&w3)).unwrap();
    let ww3: f64 = w3.iter().map(|x| x * x).sum();
    for k in 0..4 {
        assert!((map3.a()[k] - w3[k] / ww3).abs() < 1e-12);
        for j in 0..3 {
            assert!((map3.a_row(k)[j] - pinv[k][j]).abs() < 1e-9 * pinv[k][j].abs().max(1.0));
        }
    }
}

#[test]
fn balanced_finger_is_recognised() {
    // Columns sum to zero (eq. 11).
    let map = TendonMap::new(
        &[
            [0.01, -0.01, 0.01, -0.01],
            [0.01, 0.01, -0.01, -0.01],
            [0.0, 0.01, 0.0, -0.01],
        ],
        None,
    )
    .unwrap();
    assert!(map.is_balanced());
    assert!((map.imbalance() - 1.0).abs() < 1e-12);
    assert_eq!(map.required_f_max(5.0), 5.0 * map.imbalance());
    assert!(map.report().column_sums.iter().all(|s| s.abs() < 1e-15));
}

#[test]
fn validation_errors_name_the_problem() {
    let e = TendonMap::new::<[f64; 2]>(&[], None).unwrap_err();
    assert_eq!(e, ModelError::NoJoints);

    let e = TendonMap::new(&[vec![0.01, -0.01, 0.0]], None).unwrap_err();
    assert!(
        matches!(
            e,
            ModelError::WrongTendonCount {
                row: 0,
                len: 3,
                joints: 1,
                expected: 2
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("exactly 2 tendons"));

    let rows9 = vec![vec![0.0; 10]; 9];
    assert!(matches!(
        TendonMap::new(&rows9, None),
        Err(ModelError::TooManyJoints { joints: 9, max: 8 })
    ));

    let e = TendonMap::new(&[[0.01, f64::NAN]], None).unwrap_err();
    assert!(
        matches!(e, ModelError::NonFiniteRadius { row: 0, col: 1, .. }),
        "{e}"
    );

    // Second row is twice the first: rank 1.
    let e = TendonMap::new(&[[0.01, -0.01, 0.005], [0.02, -0.02, 0.01]], None).unwrap_err();
    match &e {
        ModelError::RankDeficient {
            singular_values, ..
        } => {
            assert_eq!(singular_values.len(), 2);
            assert!(singular_values[1] < 1e-12);
        }
        other => panic!("expected RankDeficient, got {other}"),
    }
    assert!(e.to_string().contains("rank-deficient"));

    // Both tendons pull the same way: null vector (1, -1), not positive.
    let e = TendonMap::new(&[[0.01, 0.01]], None).unwrap_err();
    match &e {
        ModelError::NotTendonControllable {
            null_vector,
            tendon,
        } => {
            assert_eq!(null_vector.len(), 2);
            assert!(null_vector[*tendon] <= 0.0);
        }
        other => panic!("expected NotTendonControllable, got {other}"),
    }
    assert!(e.to_string().contains("not tendon-controllable"));

    // A null vector with a zero entry is not strictly positive either.
    let e = TendonMap::new(&[[0.01, -0.01, 0.0], [0.0, 0.0, 0.01]], None).unwrap_err();
    assert!(
        matches!(e, ModelError::NotTendonControllable { tendon: 2, .. }),
        "{e}"
    );

    let r = r2_index_radii();
    let e = TendonMap::new(&r, Some(&[1.0, 1.0, 1.0])).unwrap_err();
    assert!(
        matches!(
            e,
            ModelError::WrongInternalLength {
                len: 3,
                expected: 4
            }
        ),
        "{e}"
    );
    let e = TendonMap::new(&r, Some(&[1.0, f64::INFINITY, 1.0, 1.0])).unwrap_err();
    assert!(
        matches!(e, ModelError::NonFiniteInternal { index: 1, .. }),
        "{e}"
    );
    // W in the row space of R (W = first row of R): P singular.
    let e = TendonMap::new(&r, Some(&r[0])).unwrap_err();
    assert!(matches!(e, ModelError::SingularP { .. }), "{e}");
    // W with negative weights: a would be negative.
    let neg: Vec<f64> = R2_INDEX_INTERNAL.iter().map(|x| -x).collect();
    let e = TendonMap::new(&r, Some(&neg)).unwrap_err();
    assert!(matches!(e, ModelError::NonPositiveInternal { .. }), "{e}");
}

#[test]
fn from_parts_round_trips_and_rejects_inconsistent_parts() {
    let map = r2_index();
    let r = rows(&map);
    let a_rows: Vec<Vec<f64>> = (0..4).map(|k| map.a_row(k).to_vec()).collect();
    let again = TendonMap::from_parts(&r, map.internal_row(), &a_rows, map.a()).unwrap();
    assert_eq!(again, map);
    let mut bad = a_rows.clone();
    bad[0][0] += 1.0;
    assert!(matches!(
        TendonMap::from_parts(&r, map.internal_row(), &bad, map.a()),
        Err(ModelError::InconsistentParts { .. })
    ));
    let mut neg = map.a().to_vec();
    neg[2] = -neg[2];
    assert!(matches!(
        TendonMap::from_parts(&r, map.internal_row(), &a_rows, &neg),
        Err(ModelError::InvalidPart {
            what: "a",
            index: 2,
            ..
        })
    ));
}

#[test]
fn apply_and_invert_are_inverse() {
    let map = r2_index();
    let tau = [0.3, -1.2, 0.5];
    let mut f = [0.0; 4];
    map.invert(&tau, 20.0, &mut f);
    let mut back = [0.0; 3];
    let t = map.apply(&f, &mut back);
    assert!((t - 20.0).abs() < 1e-9);
    for j in 0..3 {
        assert!((back[j] - tau[j]).abs() < 1e-12);
    }
}

/// Issue "Hardening": radii of about 1e-154 m passed and made `distribute` print NaN. A map
/// whose radii are all below 1 µm (or one above 1 km) is refused, naming the scale.
#[test]
fn radii_far_from_a_finger_scale_are_refused() {
    use sinew_core::{MAX_RADIUS, MIN_RADIUS};
    for scale in [1e-154, 1e-7, 1e4] {
        let r = [[scale, -scale]];
        match TendonMap::new(&r, None) {
            Err(ModelError::RadiusScale { largest, min, max }) => {
                assert_eq!((largest, min, max), (scale, MIN_RADIUS, MAX_RADIUS));
            }
            other => panic!("radius {scale}: {other:?}"),
        }
    }
    // The limits themselves are accepted.
    for scale in [MIN_RADIUS, MAX_RADIUS] {
        assert!(TendonMap::new(&[[scale, -scale]], None).is_ok());
    }
}

/// The closed form (`set_radii`, as a guided finger's every tick) refuses a map that is not
/// tendon-controllable as the SVD path does: the same tendon named, a unit null vector whose
/// entry there is not positive, and the map left as it was.
#[test]
fn the_closed_form_names_the_tendon_that_is_not_controllable() {
    use sinew_core::MAX_TENDONS;
    let cases: [(&[[f64; 3]], usize); 2] = [
        // The null vector (1, 1, 0)/√2 has a zero entry on tendon 2.
        (&[[0.01, -0.01, 0.0], [0.0, 0.0, 0.01]], 2),
        // Tendon 0 pulls against nothing: (0, 1, 1)/√2 up to sign.
        (&[[0.0, 0.01, -0.01], [0.02, 0.0, 0.0]], 0),
    ];
    for (radii, expected) in cases {
        let svd = TendonMap::new(radii, None).unwrap_err();
        assert!(
            matches!(svd, ModelError::NotTendonControllable { tendon, .. } if tendon == expected),
            "{svd}"
        );
        let mut map = TendonMap::new(&[[0.01, -0.01, 0.005], [0.0, 0.01, -0.01]], None).unwrap();
        let before = map.clone();
        let mut stored = [[0.0; MAX_TENDONS]; sinew_core::MAX_JOINTS];
        for (i, row) in radii.iter().enumerate() {
            stored[i][..3].copy_from_slice(row);
        }
        match map.set_radii(&stored).unwrap_err() {
            ModelError::NotTendonControllable {
                null_vector,
                tendon,
            } => {
                assert_eq!(tendon, expected);
                let norm: f64 = null_vector.iter().map(|v| v * v).sum::<f64>().sqrt();
                assert!((norm - 1.0).abs() < 1e-12, "unit null vector, |c| = {norm}");
                assert!(null_vector[tendon] <= 1e-12, "{null_vector}");
            }
            other => panic!("expected NotTendonControllable, got {other}"),
        }
        assert_eq!(map, before, "a refused update leaves the map unchanged");
    }
}
