//! A coarse wing mesh from markers (thesis section 6.2): panels given as
//! lists of marker names, optionally subdivided.

use glam::DVec3;
use wingbeat_core::{AnimatedMesh, Timing, Topology};

use crate::marker_set::MarkerSet;
use crate::MocapError;

/// Parses panels written `A,B,C,D;B,E,C` (marker names, `;` between panels).
pub fn parse(spec: &str) -> Result<Vec<Vec<String>>, MocapError> {
    let panels: Vec<Vec<String>> = spec
        .split(';')
        .map(|p| {
            p.split(',')
                .map(|n| n.trim().to_string())
                .filter(|n| !n.is_empty())
                .collect::<Vec<_>>()
        })
        .filter(|p| !p.is_empty())
        .collect();
    if panels.is_empty() {
        return Err(MocapError::Parameter {
            name: "panels",
            message: "no panels: give marker names like `A,B,C,D;B,E,C`".into(),
        });
    }
    for (i, p) in panels.iter().enumerate() {
        if !(3..=4).contains(&p.len()) {
            return Err(MocapError::Parameter {
                name: "panels",
                message: format!(
                    "panel {} has {} markers; panels are triangles or quads",
                    i + 1,
                    p.len()
                ),
            });
        }
    }
    Ok(panels)
}

/// The largest `n` for [`mesh`].
pub const MAX_SUBDIVIDE: usize = 200;

/// Reverses the panels whose normal points down at the frame where the
/// panels spread widest (so that normals point dorsally); the indices of
/// those turned.
fn orient_dorsally(set: &MarkerSet, idx: &mut [Vec<usize>]) -> Vec<usize> {
    let frames = set.frames();
    let mut turned = Vec::new();
    let corners = |k: usize, p: &[usize]| -> Vec<DVec3> {
        p.iter().map(|&m| set.get(k, m).expect("checked")).collect()
    };
    let area_vec = |c: &[DVec3]| {
        let mut a = DVec3::ZERO;
        for j in 0..c.len() {
            a += c[j].cross(c[(j + 1) % c.len()]);
        }
        0.5 * a
    };
    let k_max = (0..frames)
        .max_by(|&a, &b| {
            let s = |k: usize| {
                idx.iter()
                    .map(|p| area_vec(&corners(k, p)).length())
                    .sum::<f64>()
            };
            s(a).total_cmp(&s(b))
        })
        .unwrap_or(0);
    for (pi, p) in idx.iter_mut().enumerate() {
        if area_vec(&corners(k_max, p)).y < 0.0 {
            p[1..].reverse();
            turned.push(pi);
        }
    }
    turned
}

/// Each panel split into `n` x `n` quads (four corners) or `n`^2 triangles
/// (three): the polygons, a face group per panel, and each point's recipe
/// (panel, u, v) for interpolating it from the panel's corners.
#[allow(clippy::type_complexity)]
fn panel_grids(
    idx: &[Vec<usize>],
    n: usize,
) -> (
    Vec<Vec<u32>>,
    Vec<(String, Vec<u32>)>,
    Vec<(usize, f64, f64)>,
) {
    let mut polys: Vec<Vec<u32>> = Vec::new();
    let mut groups = Vec::new();
    let mut recipes: Vec<(usize, f64, f64)> = Vec::new(); // (panel, u, v)
    for (pi, p) in idx.iter().enumerate() {
        let base = recipes.len() as u32;
        let mut faces = Vec::new();
        if p.len() == 4 {
            for j in 0..=n {
                for i in 0..=n {
                    recipes.push((pi, i as f64 / n as f64, j as f64 / n as f64));
                }
            }
            let id = |i: usize, j: usize| base + (j * (n + 1) + i) as u32;
            for j in 0..n {
                for i in 0..n {
                    faces.push(polys.len() as u32);
                    polys.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
                }
            }
        } else {
            // Barycentric grid: points (i, j) with i + j <= n.
            let mut at = std::collections::HashMap::new();
            for j in 0..=n {
                for i in 0..=n - j {
                    at.insert((i, j), recipes.len() as u32 - base);
                    recipes.push((pi, i as f64 / n as f64, j as f64 / n as f64));
                }
            }
            let id = |i: usize, j: usize| base + at[&(i, j)];
            for j in 0..n {
                for i in 0..n - j {
                    faces.push(polys.len() as u32);
                    polys.push(vec![id(i, j), id(i + 1, j), id(i, j + 1)]);
                    if i + j + 1 < n {
                        faces.push(polys.len() as u32);
                        polys.push(vec![id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
                    }
                }
            }
        }
        groups.push((format!("panel_{}", pi + 1), faces));
    }
    (polys, groups, recipes)
}

/// The panels over frames `0..frames` of `set` as a mesh; each panel is
/// split `n x n`, `1 <= n <=` [`MAX_SUBDIVIDE`] (quads bilinearly,
/// triangles into `n^2` triangles). Every
/// marker named must be present at every frame (fill or drop gaps first).
/// With `orient`, a panel whose normal points down (ventrally) at the frame
/// where the panels' total area is largest is turned over; the indices of
/// the turned panels are returned.
pub fn mesh(
    set: &MarkerSet,
    panels: &[Vec<String>],
    n: usize,
    timing: Timing,
    orient: bool,
) -> Result<(AnimatedMesh, Vec<usize>), MocapError> {
    if !(1..=MAX_SUBDIVIDE).contains(&n) {
        return Err(MocapError::Parameter {
            name: "subdivide",
            message: format!(
                "must be 1 to {MAX_SUBDIVIDE}, got {n} (1 keeps the panels whole; {MAX_SUBDIVIDE} already splits each into {} faces, finer than its markers can tell)",
                MAX_SUBDIVIDE * MAX_SUBDIVIDE
            ),
        });
    }
    let mut idx: Vec<Vec<usize>> = panels
        .iter()
        .map(|p| {
            p.iter()
                .map(|name| set.index(name))
                .collect::<Result<_, _>>()
        })
        .collect::<Result<_, _>>()?;
    let frames = set.frames();
    for k in 0..frames {
        for p in &idx {
            for &m in p {
                if set.get(k, m).is_none() {
                    return Err(MocapError::Gap {
                        marker: set.names[m].clone(),
                        frame: k,
                    });
                }
            }
        }
    }
    let turned = if orient && frames > 0 {
        orient_dorsally(set, &mut idx)
    } else {
        Vec::new()
    };
    let (polys, groups, recipes) = panel_grids(&idx, n);
    let topology = Topology::with_groups(recipes.len(), &polys, groups)?;
    let positions = (0..frames)
        .map(|k| {
            recipes
                .iter()
                .map(|&(pi, u, v)| {
                    let c: Vec<DVec3> = idx[pi]
                        .iter()
                        .map(|&m| set.get(k, m).expect("checked"))
                        .collect();
                    if c.len() == 4 {
                        c[0] * ((1.0 - u) * (1.0 - v))
                            + c[1] * (u * (1.0 - v))
                            + c[2] * (u * v)
                            + c[3] * ((1.0 - u) * v)
                    } else {
                        c[0] * (1.0 - u - v) + c[1] * u + c[2] * v
                    }
                })
                .collect()
        })
        .collect();
    Ok((AnimatedMesh::new(topology, positions, timing)?, turned))
}
