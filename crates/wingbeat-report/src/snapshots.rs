//! Line drawings of the wing through the wingbeat from the top, the side,
//! the front and in perspective (thesis Figs. 6.1, 6.16, 6.17), and one
//! frame with the occluded faces in a different colour (Fig. 6.15).
//!
//! Snapshots are spread along the flight direction by `V t`, as a
//! stroboscopic picture of a bird flying past.

use glam::{DQuat, DVec3};
use plotters::coord::Shift;
use plotters::prelude::*;
use wingbeat_core::{FaceMask, MeshFrames};

use crate::render::{png_bytes, register_font, PALETTE};

/// A view: how a point of the analysis frame maps to the page (right, up).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// Looking down: forward to the right, the wing's span (+z) down the page.
    Top,
    /// Looking from the wing's side: forward to the right, up is up.
    Side,
    /// Looking from ahead: the span (+z) to the left, up is up.
    Front,
    /// From above, behind and to the side.
    Perspective,
}

impl View {
    /// All four, in the thesis's order.
    pub const ALL: [View; 4] = [View::Top, View::Side, View::Front, View::Perspective];

    fn name(self) -> &'static str {
        match self {
            View::Top => "top",
            View::Side => "side",
            View::Front => "front",
            View::Perspective => "perspective",
        }
    }

    /// Page coordinates (m) of a point.
    #[must_use]
    pub fn project(self, p: DVec3) -> (f64, f64) {
        match self {
            View::Top => (p.x, -p.z),
            View::Side => (p.x, p.y),
            View::Front => (-p.z, p.y),
            View::Perspective => {
                let q = DQuat::from_rotation_x(-0.45) * DQuat::from_rotation_y(0.6) * p;
                (q.x, q.y)
            }
        }
    }

    fn spread(self) -> bool {
        !matches!(self, View::Front)
    }
}

const SIZE: (u32, u32) = (1100, 820);

/// Polygons on the page, their outline colour, and optionally which are counted (filled blue) or not (red).
type Layer = (Vec<Vec<(f64, f64)>>, RGBColor, Option<Vec<bool>>);

/// A panel's title and what it draws.
type Panel = (String, Vec<Layer>);

/// Every face at positions `p` (one frame's), moved by `shift`, on the page.
fn polygons(
    topology: &wingbeat_core::Topology,
    p: &[DVec3],
    shift: DVec3,
    view: View,
) -> Vec<Vec<(f64, f64)>> {
    topology
        .faces()
        .map(|f| {
            let mut v: Vec<(f64, f64)> = f
                .iter()
                .map(|&i| view.project(p[i as usize] + shift))
                .collect();
            v.push(v[0]);
            v
        })
        .collect()
}

/// Above this many faces a snapshot draws the mesh's outline, not every
/// face: at the panels' size a denser mesh's faces fill the wing solid, and
/// drawing them all makes drawings of tens of megabytes.
const DENSE: usize = 4000;

/// The mesh's boundary (the edges used by one face only) as chains of
/// vertices, each drawn as one line.
fn outline(topology: &wingbeat_core::Topology) -> Vec<Vec<u32>> {
    let edges = topology.boundary_edges();
    let mut at: std::collections::HashMap<u32, Vec<usize>> = std::collections::HashMap::new();
    for (i, &(a, b)) in edges.iter().enumerate() {
        at.entry(a).or_default().push(i);
        at.entry(b).or_default().push(i);
    }
    let mut used = vec![false; edges.len()];
    let mut chains = Vec::new();
    for first in 0..edges.len() {
        if used[first] {
            continue;
        }
        used[first] = true;
        let mut chain = vec![edges[first].0, edges[first].1];
        // Onward from the last vertex while an unused edge leaves it.
        while let Some(&e) = at[chain.last().expect("two vertices")]
            .iter()
            .find(|&&e| !used[e])
        {
            used[e] = true;
            let (a, b) = edges[e];
            chain.push(if a == *chain.last().expect("two vertices") {
                b
            } else {
                a
            });
        }
        chains.push(chain);
    }
    chains
}

/// The `chains` of vertices at positions `p` (one frame's), moved by
/// `shift`, as lines on the page.
fn lines(p: &[DVec3], shift: DVec3, view: View, chains: &[Vec<u32>]) -> Vec<Vec<(f64, f64)>> {
    chains
        .iter()
        .map(|c| straight(c.iter().map(|&v| view.project(p[v as usize] + shift))))
        .collect()
}

/// A line's points without those where it runs straight on (turning by
/// under about a tenth of a degree): a mesh's edge of a hundred short
/// segments is drawn as one, and drawn whole rather than dotted.
fn straight(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for q in points {
        if let [.., a, b] = out[..] {
            let (u, w) = ((b.0 - a.0, b.1 - a.1), (q.0 - b.0, q.1 - b.1));
            let cross = u.0 * w.1 - u.1 * w.0;
            let dot = u.0 * w.0 + u.1 * w.1;
            if dot > 0.0 && cross.abs() <= 2e-3 * dot {
                *out.last_mut().expect("two points") = q;
                continue;
            }
        }
        out.push(q);
    }
    out
}

fn bounds(polys: &[Vec<(f64, f64)>], aspect: f64) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in polys.iter().flatten() {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    let (w, h) = ((x1 - x0).max(1e-6) * 1.08, (y1 - y0).max(1e-6) * 1.08);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    // Equal scale on both axes: grow the short side to the panel's aspect.
    let (w, h) = if w / h > aspect {
        (w, w / aspect)
    } else {
        (h * aspect, h)
    };
    ((cx - w / 2.0, cx + w / 2.0), (cy - h / 2.0, cy + h / 2.0))
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    layers: &[Layer],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    let (w, h) = area.dim_in_pixel();
    let all: Vec<Vec<(f64, f64)>> = layers.iter().flat_map(|l| l.0.clone()).collect();
    let (xr, yr) = bounds(&all, w as f64 / (h as f64 - 40.0).max(1.0));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(6)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(err)?;
    for (polys, color, fill) in layers {
        for (i, poly) in polys.iter().enumerate() {
            if let Some(f) = fill {
                let c = if f[i] {
                    RGBColor(70, 130, 220)
                } else {
                    RGBColor(220, 60, 50)
                };
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        poly.clone(),
                        c.mix(0.75).filled(),
                    )))
                    .map_err(err)?;
            }
            chart
                .draw_series(std::iter::once(PathElement::new(
                    poly.clone(),
                    color.stroke_width(1),
                )))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// A page titled `title` (in `size` points) of `panels` in a grid of
/// `rows` x `cols`.
fn draw_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    size: u32,
    (rows, cols): (usize, usize),
    panels: &[Panel],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| format!("{e:?}"))?;
    let root = root
        .titled(title, ("sans-serif", size))
        .map_err(|e| format!("{e:?}"))?;
    for (area, (name, layers)) in root.split_evenly((rows, cols)).iter().zip(panels) {
        panel(area, name, layers)?;
    }
    Ok(())
}

/// The page drawn as SVG and as PNG.
fn svg_and_png(
    title: &str,
    size: u32,
    grid: (usize, usize),
    panels: &[Panel],
) -> Result<(String, Vec<u8>), String> {
    register_font();
    let mut svg = String::new();
    draw_panels(
        SVGBackend::with_string(&mut svg, SIZE).into_drawing_area(),
        title,
        size,
        grid,
        panels,
    )?;
    let mut buf = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    draw_panels(
        BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area(),
        title,
        size,
        grid,
        panels,
    )?;
    Ok((svg, png_bytes(buf, SIZE)?))
}

/// SVG and PNG of the snapshots: `count` frames spread through the
/// wingbeat, each read once (a mesh read from its files frame by frame is
/// read no more than that) and drawn in four views.
pub fn snapshots(
    mesh: &MeshFrames<'_>,
    flight_velocity: DVec3,
    count: usize,
) -> Result<(String, Vec<u8>), String> {
    // The outline of a dense mesh, drawn instead of its faces.
    let edges = if mesh.topology.face_count() > DENSE {
        outline(mesh.topology)
    } else {
        Vec::new()
    };
    let n = mesh.frame_count();
    let frames: Vec<usize> = (0..count).map(|i| i * n / count).collect();
    let positions: Vec<_> = frames.iter().map(|&k| mesh.positions(k)).collect();
    let what = if edges.is_empty() {
        String::new()
    } else {
        format!(", outlines ({} faces)", mesh.topology.face_count())
    };
    let panels: Vec<Panel> = View::ALL
        .into_iter()
        .map(|view| {
            let layers = frames
                .iter()
                .zip(&positions)
                .enumerate()
                .map(|(j, (&k, p))| {
                    let shift = if view.spread() {
                        flight_velocity * (k as f64 * mesh.timing.dt)
                    } else {
                        DVec3::ZERO
                    };
                    let lines = if edges.is_empty() {
                        polygons(mesh.topology, p, shift, view)
                    } else {
                        lines(p, shift, view, &edges)
                    };
                    (lines, PALETTE[j % PALETTE.len()], None)
                })
                .collect();
            let name = format!("{} view, {} frames{what}", view.name(), frames.len());
            (name, layers)
        })
        .collect();
    svg_and_png(
        "The wing through the wingbeat (cf. thesis Figs. 6.1, 6.16, 6.17)",
        22,
        (2, 2),
        &panels,
    )
}

/// SVG and PNG of one frame's occlusion, in two views.
pub fn occlusion(
    mesh: &MeshFrames<'_>,
    mask: &FaceMask,
    frame: usize,
) -> Result<(String, Vec<u8>), String> {
    let counted: Vec<bool> = (0..mesh.topology.face_count())
        .map(|f| mask.get(frame, f))
        .collect();
    // Drawn from the bottom layer up, so that the top faces show.
    let mut order: Vec<usize> = (0..counted.len()).collect();
    order.sort_by_key(|&f| counted[f]);
    let fill: Vec<bool> = order.iter().map(|&f| counted[f]).collect();
    let p = mesh.positions(frame);
    let panels: Vec<Panel> = [View::Top, View::Perspective]
        .into_iter()
        .map(|view| {
            let polys = polygons(mesh.topology, &p, DVec3::ZERO, view);
            let sorted: Vec<_> = order.iter().map(|&f| polys[f].clone()).collect();
            let layer = (sorted, RGBColor(60, 60, 60), Some(fill.clone()));
            (format!("{} view", view.name()), vec![layer])
        })
        .collect();
    let title = format!(
        "Counted (blue) and occluded (red) faces at frame {frame}, {:.1} ms (cf. thesis Fig. 6.15)",
        frame as f64 * mesh.timing.dt * 1e3
    );
    svg_and_png(&title, 20, (1, 2), &panels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grids_outline_is_one_closed_chain_round_its_border() {
        let mesh = wingbeat_core::synthetic::FlappingWing::blackbird_like(3, 2, 3)
            .unwrap()
            .to_mesh()
            .unwrap();
        let chains = outline(&mesh.topology);
        assert_eq!(chains.len(), 1);
        let c = &chains[0];
        // 2 (3 + 2) border edges: 10 vertices and the first again.
        assert_eq!(c.len(), 11);
        assert_eq!(c.first(), c.last());
        let mut inner: Vec<u32> = c[..10].to_vec();
        inner.sort_unstable();
        inner.dedup();
        assert_eq!(inner.len(), 10, "each border vertex once");
        // The grid's two interior vertices are not on it.
        assert!(!c.contains(&5) && !c.contains(&6), "{c:?}");
    }

    #[test]
    fn straight_runs_become_one_segment_and_corners_stay() {
        let pts = [
            (0.0, 0.0),
            (1.0, 0.0),
            (2.0, 1e-5),
            (3.0, 0.0),
            (3.0, 1.0),
            (3.0, 2.0),
        ];
        assert_eq!(
            straight(pts.into_iter()),
            vec![(0.0, 0.0), (3.0, 0.0), (3.0, 2.0)]
        );
        // Turning back is not running on.
        let back = [(0.0, 0.0), (1.0, 0.0), (0.5, 0.0)];
        assert_eq!(straight(back.into_iter()), back.to_vec());
    }
}
