//! Guide sites (`<sinew:site link xyz>`): resolving each site's link to a frame of the
//! finger's chain, checking the segments between consecutive sites, and building the
//! [`TendonRouting`] of a finger whose moment arms depend on the posture.

use std::collections::HashMap;

use sinew_core::{RoutingFrame, RoutingSite, TendonRouting};

use crate::Problem;
use crate::annotations::RawTendon;
use crate::kinematics::JointTable;
use crate::source::Source;

/// Closest two consecutive sites may come at a sampled posture, m.
pub(crate) const MIN_SEGMENT: f64 = 1e-6;

/// A rigid transform: rotation (row-major) and translation.
#[derive(Clone, Copy)]
struct Transform {
    rot: [[f64; 3]; 3],
    trans: [f64; 3],
}

const IDENTITY: Transform = Transform {
    rot: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    trans: [0.0; 3],
};

fn mat_vec(a: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

impl Transform {
    /// A URDF `<origin xyz rpy>`: R = Rz(yaw) · Ry(pitch) · Rx(roll).
    fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let (sr, cr) = rpy[0].sin_cos();
        let (sp, cp) = rpy[1].sin_cos();
        let (sy, cy) = rpy[2].sin_cos();
        Self {
            rot: [
                [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ],
            trans: xyz,
        }
    }

    /// self · other.
    fn then(&self, other: &Transform) -> Transform {
        let mut rot = [[0.0; 3]; 3];
        for (i, row) in rot.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (0..3).map(|k| self.rot[i][k] * other.rot[k][j]).sum();
            }
        }
        Transform {
            rot,
            trans: self.apply(&other.trans),
        }
    }

    fn apply(&self, p: &[f64; 3]) -> [f64; 3] {
        let v = mat_vec(&self.rot, p);
        [0, 1, 2].map(|i| v[i] + self.trans[i])
    }
}

/// The finger's base link: the parent link of its joint nearest the root of the URDF tree.
pub(crate) fn base_link(table: &JointTable, joints: &[String]) -> Option<String> {
    joints
        .iter()
        .filter_map(|j| table.joints.get(j))
        .map(|info| (depth(table, &info.parent), info.parent.clone()))
        .min_by_key(|(d, _)| *d)
        .map(|(_, link)| link)
}

/// How many joints lie above `link` (bounded by the number of joints, against cycles).
fn depth(table: &JointTable, link: &str) -> usize {
    let mut cur = link;
    let mut d = 0;
    while let Some(j) = table.parent_joint.get(cur) {
        if d > table.order.len() {
            break;
        }
        d += 1;
        cur = &table.joints[j].parent;
    }
    d
}

/// The joints from `base` down to `link`, top first; `Err(via)` when `link` is off the
/// finger's chain (see [`Problem::SiteOffChain`]).
fn path_from_base(
    table: &JointTable,
    joints: &[String],
    base: &str,
    link: &str,
) -> Result<Vec<String>, Option<String>> {
    let mut path = Vec::new();
    let mut cur = link;
    while cur != base {
        if path.len() > table.order.len() {
            return Err(None); // a cycle
        }
        let Some(j) = table.parent_joint.get(cur) else {
            return Err(None);
        };
        path.push(j.clone());
        cur = &table.joints[j].parent;
    }
    path.reverse();
    for j in &path {
        if driver(table, joints, j).is_none() && table.joints[j].joint_type != "fixed" {
            return Err(Some(j.clone()));
        }
    }
    Ok(path)
}

/// The finger joint (row of R) that drives joint `j` and θ = multiplier · q + offset: a finger
/// joint itself, or a revolute/continuous mimic of one.
fn driver(table: &JointTable, joints: &[String], j: &str) -> Option<(usize, f64, f64)> {
    if let Some(i) = joints.iter().position(|x| x == j) {
        return Some((i, 1.0, 0.0));
    }
    let info = table.joints.get(j)?;
    if !matches!(info.joint_type.as_str(), "revolute" | "continuous") {
        return None;
    }
    let target = info.mimic.as_ref()?;
    let i = joints.iter().position(|x| x == target)?;
    Some((i, info.mimic_factors.0, info.mimic_factors.1))
}

/// A finger's sites, resolved.
pub(crate) struct Resolved {
    /// The routing (R⁰ = the pulley radii, the frames, the sites).
    pub(crate) routing: TendonRouting,
    /// `crossed[k][i]`: a segment of tendon k spans finger joint i.
    pub(crate) crossed: Vec<Vec<bool>>,
}

/// Resolves every site of the finger's tendons and builds the routing. Problems go to `src`;
/// `None` when there were any.
pub(crate) fn resolve(
    src: &mut Source<'_, '_>,
    finger: &str,
    joints: &[String],
    table: &JointTable,
    tendons: &mut [RawTendon],
    finger_at: &crate::Location,
) -> Option<Resolved> {
    let n = joints.len();
    let before = src.problems.len();
    let base = base_link(table, joints).unwrap_or_default();
    let mut frames: Vec<RoutingFrame> = Vec::new();
    let mut frame_of: HashMap<String, usize> = HashMap::new();
    let mut sites: Vec<Vec<RoutingSite>> = Vec::new();
    let mut crossed = vec![vec![false; n]; tendons.len()];
    for (k, t) in tendons.iter_mut().enumerate() {
        let name = &t.tendon.name;
        let mut resolved = Vec::new();
        let mut transforms = Vec::new();
        let mut paths: Vec<Option<Vec<String>>> = Vec::new();
        for (site, link_at) in t.tendon.sites.iter().zip(&t.site_link_at) {
            if !table.links.contains(&site.link) {
                src.report(
                    link_at.clone(),
                    Problem::UnknownSiteLink {
                        tendon: name.clone(),
                        link: site.link.clone(),
                    },
                );
                paths.push(None);
                continue;
            }
            let path = match path_from_base(table, joints, &base, &site.link) {
                Ok(path) => path,
                Err(via) => {
                    src.report(
                        link_at.clone(),
                        Problem::SiteOffChain {
                            tendon: name.clone(),
                            link: site.link.clone(),
                            finger: finger.to_owned(),
                            base: base.clone(),
                            via,
                        },
                    );
                    paths.push(None);
                    continue;
                }
            };
            // Walk down: fixed joints fold into the transform, moving ones become frames.
            let mut frame = None;
            let mut tf = IDENTITY;
            for j in &path {
                let info = &table.joints[j];
                let here = tf.then(&Transform::origin(info.xyz, info.rpy));
                match driver(table, joints, j) {
                    None => tf = here,
                    Some((joint, multiplier, offset)) => {
                        let idx = *frame_of.entry(j.clone()).or_insert_with(|| {
                            frames.push(RoutingFrame {
                                parent: frame,
                                rotation: here.rot,
                                translation: here.trans,
                                axis: info.axis,
                                joint,
                                multiplier,
                                offset,
                            });
                            frames.len() - 1
                        });
                        frame = Some(idx);
                        tf = IDENTITY;
                    }
                }
            }
            let to_frame = crate::SiteTransform {
                rotation: tf.rot,
                translation: tf.trans,
            };
            resolved.push(RoutingSite {
                frame,
                point: to_frame.apply(&site.xyz),
            });
            transforms.push(to_frame);
            paths.push(Some(path));
        }
        if transforms.len() == t.tendon.sites.len() {
            for (site, tf) in t.tendon.sites.iter_mut().zip(transforms) {
                site.frame_transform = tf;
            }
        }
        // Segments: the joints between consecutive sites' links.
        let mut crossing_lines: HashMap<usize, [u32; 2]> = HashMap::new();
        for s in 1..paths.len() {
            let (Some(a), Some(b)) = (&paths[s - 1], &paths[s]) else {
                continue;
            };
            let common = a.iter().zip(b).take_while(|(x, y)| x == y).count();
            let lines = [
                t.tendon.sites[s - 1].location.line,
                t.tendon.sites[s].location.line,
            ];
            for j in a[common..].iter().chain(&b[common..]) {
                let info = &table.joints[j];
                if let Some(i) = joints.iter().position(|x| x == j) {
                    crossed[k][i] = true;
                    crossing_lines.entry(i).or_insert(lines);
                } else if let Some(mimicked) = &info.mimic {
                    src.report(
                        t.tendon.sites[s].location.clone(),
                        Problem::SegmentCrossesMimic {
                            tendon: name.clone(),
                            joint: j.clone(),
                            mimicked: mimicked.clone(),
                            site_lines: lines,
                        },
                    );
                }
            }
        }
        for route in &t.routes {
            if let Some(&site_lines) = crossing_lines.get(&route.joint) {
                src.report(
                    route.at.clone(),
                    Problem::RouteCrossedBySites {
                        tendon: name.clone(),
                        joint: joints[route.joint].clone(),
                        site_lines,
                    },
                );
            }
        }
        sites.push(resolved);
    }
    if src.problems.len() != before {
        return None;
    }
    let mut r0 = vec![vec![0.0; n + 1]; n];
    for (k, t) in tendons.iter().enumerate() {
        for route in &t.routes {
            r0[route.joint][k] = route.radius;
        }
    }
    match TendonRouting::new(&r0, &frames, &sites) {
        Ok(routing) => Some(Resolved { routing, crossed }),
        Err(source) => {
            src.report(
                finger_at.clone(),
                Problem::Routing {
                    finger: finger.to_owned(),
                    source,
                },
            );
            None
        }
    }
}

/// Reports consecutive sites closer than [`MIN_SEGMENT`] at any of `postures` (the first such
/// posture per segment). Returns whether there were none.
pub(crate) fn check_segments(
    src: &mut Source<'_, '_>,
    routing: &TendonRouting,
    tendons: &[RawTendon],
    postures: &[Vec<f64>],
) -> bool {
    let mut ok = true;
    for (k, t) in tendons.iter().enumerate() {
        for j in 1..t.tendon.sites.len() {
            let hit = postures.iter().find_map(|q| {
                let d = routing.segment_length(q, k, j - 1)?;
                (!(d >= MIN_SEGMENT)).then_some((q, d))
            });
            if let Some((q, distance)) = hit {
                src.report(
                    t.tendon.sites[j].location.clone(),
                    Problem::CoincidentSites {
                        tendon: t.tendon.name.clone(),
                        site_lines: [
                            t.tendon.sites[j - 1].location.line,
                            t.tendon.sites[j].location.line,
                        ],
                        distance,
                        min: MIN_SEGMENT,
                        posture: q.clone(),
                    },
                );
                ok = false;
            }
        }
    }
    ok
}
