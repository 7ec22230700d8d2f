//! The PNGs of `sinew analyze --plot DIR`: for every pair of a finger's joints, the slice of
//! its torque polytope T through that plane (the other joint torques at zero) as a polygon with
//! the required box; for a posture-dependent finger also the slice at the worst posture, and a
//! heatmap of the capacity margin over every pair of joint angles (the others at the reference
//! posture).

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use sinew_core::{TorquePolytope, slice_polygon};
use sinew_urdf::Finger;

use sinew::scenario::report::{self, slug};

use crate::Units;
use crate::analyze::FingerAnalysis;

/// Cells per axis of a margin heatmap.
pub const HEATMAP_CELLS: usize = 41;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Writes every plot of one finger into `dir`; returns the files written.
pub fn write_plots(
    dir: &Path,
    finger: &Finger,
    a: &FingerAnalysis,
    units: Units,
) -> Result<Vec<PathBuf>, String> {
    report::register_font();
    let n = finger.joints().len();
    let mut out = Vec::new();
    let worst = a.survey.as_ref().and_then(|s| {
        let q = s.worst_posture();
        finger
            .map_at(q)
            .ok()
            .map(|m| (q.to_vec(), TorquePolytope::of(&m, &finger.bounds())))
    });
    for i in 0..n {
        for j in i + 1..n {
            let path = dir.join(format!(
                "{}_slice_{}_{}.png",
                slug(finger.name()),
                slug(&finger.joints()[i]),
                slug(&finger.joints()[j])
            ));
            slice_plot(&path, finger, a, worst.as_ref(), i, j, units)?;
            out.push(path);
        }
    }
    if n == 1 {
        let path = dir.join(format!("{}_interval.png", slug(finger.name())));
        interval_plot(&path, finger, a, units)?;
        out.push(path);
    }
    if a.survey.is_some() {
        for i in 0..n {
            for j in i + 1..n {
                let path = dir.join(format!(
                    "{}_margin_{}_{}.png",
                    slug(finger.name()),
                    slug(&finger.joints()[i]),
                    slug(&finger.joints()[j])
                ));
                heatmap(&path, finger, a, i, j, units)?;
                out.push(path);
            }
        }
    }
    Ok(out)
}

const BLUE: RGBColor = RGBColor(0, 90, 181);
const RED: RGBColor = RGBColor(220, 50, 32);
const GREY: RGBColor = RGBColor(90, 90, 90);

fn slice_plot(
    path: &Path,
    finger: &Finger,
    a: &FingerAnalysis,
    worst: Option<&(Vec<f64>, TorquePolytope)>,
    i: usize,
    j: usize,
    units: Units,
) -> Result<(), String> {
    let u = |x: f64| units.torque_from_si(x);
    let conv = |poly: Vec<[f64; 2]>| -> Vec<(f64, f64)> {
        poly.into_iter().map(|p| (u(p[0]), u(p[1]))).collect()
    };
    let poly = conv(slice_polygon(&a.polytope, i, j));
    let worst_poly = worst.map(|(_, p)| conv(slice_polygon(p, i, j)));
    let rect = [(u(a.lo[i]), u(a.lo[j])), (u(a.hi[i]), u(a.hi[j]))];
    // Equal scales on both axes, around everything drawn.
    let all = poly
        .iter()
        .chain(worst_poly.iter().flatten())
        .chain(rect.iter())
        .copied()
        .chain([(0.0, 0.0)]);
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let half = (0.5 * (x1 - x0)).max(0.5 * (y1 - y0)).max(1e-9) * 1.12;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let root = BitMapBackend::new(path, (760, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let tu = units.torque_unit();
    let title = format!("finger `{}`: T at τ = 0 on the other joints", finger.name());
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d((cx - half)..(cx + half), (cy - half)..(cy + half))
        .map_err(err)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc(format!("τ {} ({tu})", finger.joints()[i]))
        .y_desc(format!("τ {} ({tu})", finger.joints()[j]))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(err)?;
    if !poly.is_empty() {
        chart
            .draw_series(std::iter::once(Polygon::new(poly.clone(), BLUE.mix(0.18))))
            .map_err(err)?;
        let mut closed = poly.clone();
        closed.push(poly[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(
                closed,
                BLUE.stroke_width(2),
            )))
            .map_err(err)?
            .label(if finger.posture_dependent() {
                "T at the reference posture"
            } else {
                "T"
            })
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    }
    if let (Some(wp), Some((q, _))) = (worst_poly, worst)
        && !wp.is_empty()
    {
        let mut closed = wp.clone();
        closed.push(wp[0]);
        let label = format!(
            "T at the worst posture ({}) rad",
            q.iter()
                .map(|x| format!("{x:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        chart
            .draw_series(std::iter::once(PathElement::new(
                closed,
                GREY.stroke_width(2),
            )))
            .map_err(err)?
            .label(label)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREY.stroke_width(2)));
    }
    let (lo, hi) = (rect[0], rect[1]);
    let inside = a.figures.margin >= 0.0;
    let color = if inside { RGBColor(0, 150, 80) } else { RED };
    if lo == hi {
        chart
            .draw_series(std::iter::once(Circle::new(lo, 5, color.filled())))
            .map_err(err)?
            .label("required torque")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, color.filled()));
    } else {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [lo, hi],
                color.stroke_width(3),
            )))
            .map_err(err)?
            .label(format!(
                "required box (margin {:.3} {tu})",
                units.torque_from_si(a.figures.margin)
            ))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 20, y + 5)], color.stroke_width(3))
            });
    }
    // The torques of each joint alone, on the axes.
    let r = &a.figures.max_torques;
    let marks = [
        (u(r[i][0]), 0.0),
        (u(r[i][1]), 0.0),
        (0.0, u(r[j][0])),
        (0.0, u(r[j][1])),
    ];
    chart
        .draw_series(
            marks
                .iter()
                .map(|&p| Cross::new(p, 6, BLACK.stroke_width(2))),
        )
        .map_err(err)?
        .label("each joint alone")
        .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

fn interval_plot(
    path: &Path,
    finger: &Finger,
    a: &FingerAnalysis,
    units: Units,
) -> Result<(), String> {
    let u = |x: f64| units.torque_from_si(x);
    let r = a.figures.max_torques[0];
    let (lo, hi) = (u(r[0]).min(u(a.lo[0])), u(r[1]).max(u(a.hi[0])));
    let pad = 0.1 * (hi - lo).max(1e-9);
    let root = BitMapBackend::new(path, (760, 240)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("finger `{}`: T (one joint)", finger.name()),
            ("sans-serif", 20),
        )
        .margin(14)
        .x_label_area_size(48)
        .build_cartesian_2d((lo - pad)..(hi + pad), 0.0..1.0)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_y_axis()
        .disable_y_mesh()
        .x_desc(format!(
            "τ {} ({})",
            finger.joints()[0],
            units.torque_unit()
        ))
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(u(r[0]), 0.3), (u(r[1]), 0.7)],
            BLUE.mix(0.3).filled(),
        )))
        .map_err(err)?;
    let color = if a.figures.margin >= 0.0 {
        RGBColor(0, 150, 80)
    } else {
        RED
    };
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(u(a.lo[0]), 0.2), (u(a.hi[0]), 0.8)],
            color.stroke_width(3),
        )))
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// Diverging colour for `v` in [−s, s]: red below zero, white at zero, blue above.
fn diverging(v: f64, s: f64) -> RGBColor {
    let x = (v / s).clamp(-1.0, 1.0);
    let mix =
        |a: u8, b: u8, t: f64| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
    if x >= 0.0 {
        RGBColor(mix(255, 0, x), mix(255, 90, x), mix(255, 181, x))
    } else {
        RGBColor(mix(255, 200, -x), mix(255, 30, -x), mix(255, 20, -x))
    }
}

fn heatmap(
    path: &Path,
    finger: &Finger,
    a: &FingerAnalysis,
    i: usize,
    j: usize,
    units: Units,
) -> Result<(), String> {
    let limits = finger.joint_limits();
    let bounds = finger.bounds();
    let k = HEATMAP_CELLS;
    let at = |l: [f64; 2], s: usize| l[0] + (l[1] - l[0]) * s as f64 / (k - 1) as f64;
    let mut cells = Vec::with_capacity(k * k);
    for sj in 0..k {
        for si in 0..k {
            let mut q = finger.reference_posture().to_vec();
            q[i] = at(limits[i], si);
            q[j] = at(limits[j], sj);
            let m = finger.map_at(&q).ok().and_then(|map| {
                TorquePolytope::of(&map, &bounds)
                    .capacity_margin(&a.lo, &a.hi)
                    .ok()
            });
            cells.push((q[i], q[j], m.map(|x| units.torque_from_si(x))));
        }
    }
    let scale = cells
        .iter()
        .filter_map(|c| c.2)
        .fold(0.0_f64, |s, m| s.max(m.abs()))
        .max(1e-12);
    let (lo_m, hi_m) = cells
        .iter()
        .filter_map(|c| c.2)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| {
            (a.min(m), b.max(m))
        });
    let dx = (limits[i][1] - limits[i][0]) / (k - 1) as f64;
    let dy = (limits[j][1] - limits[j][0]) / (k - 1) as f64;
    let root = BitMapBackend::new(path, (860, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (top, footer) = root.split_vertically(730);
    let (main, bar) = top.split_horizontally(740);
    let tu = units.torque_unit();
    let mut chart = ChartBuilder::on(&main)
        .caption(
            format!(
                "finger `{}`: capacity margin over the posture ({tu})",
                finger.name()
            ),
            ("sans-serif", 20),
        )
        .margin(14)
        .x_label_area_size(52)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (limits[i][0] - dx / 2.0)..(limits[i][1] + dx / 2.0),
            (limits[j][0] - dy / 2.0)..(limits[j][1] + dy / 2.0),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(format!("q {} (rad)", finger.joints()[i]))
        .y_desc(format!("q {} (rad)", finger.joints()[j]))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(cells.iter().map(|&(x, y, m)| {
            let c = m.map_or(RGBColor(60, 60, 60), |m| diverging(m, scale));
            Rectangle::new(
                [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
                c.filled(),
            )
        }))
        .map_err(err)?;
    // Cells where the required box is not inside T: a dot.
    chart
        .draw_series(
            cells
                .iter()
                .filter(|c| c.2.is_some_and(|m| m < 0.0))
                .map(|&(x, y, _)| Circle::new((x, y), 1, BLACK.filled())),
        )
        .map_err(err)?;
    let r = finger.reference_posture();
    chart
        .draw_series(std::iter::once(Cross::new(
            (r[i], r[j]),
            8,
            BLACK.stroke_width(2),
        )))
        .map_err(err)?;
    footer.draw(&Text::new(
        format!(
            "other joints at the reference posture (×); dots: required box not inside T; margin {lo_m:.3} … {hi_m:.3} {tu}"
        ),
        (90, 6),
        ("sans-serif", 13),
    ))
    .map_err(err)?;
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(8)
        .y_label_area_size(62)
        .build_cartesian_2d(0.0..1.0, -scale..scale)
        .map_err(err)?;
    cb.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    let steps = 100;
    cb.draw_series((0..steps).map(|s| {
        let v0 = -scale + 2.0 * scale * s as f64 / steps as f64;
        let v1 = v0 + 2.0 * scale / steps as f64;
        Rectangle::new(
            [(0.0, v0), (1.0, v1)],
            diverging(0.5 * (v0 + v1), scale).filled(),
        )
    }))
    .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}
