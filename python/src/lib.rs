//! `wingbeat._wingbeat`: the engine for Python. The public, typed API is
//! the pure-Python `wingbeat` package around it (`pysrc/wingbeat`).
//!
//! Positions arrive as NumPy float64 arrays of shape (frames, vertices, 3)
//! in metres (x forward, y up, z side); a C-contiguous array is read in
//! place, without a copy, and the GIL is released while the engine runs.

use std::borrow::Cow;

use glam::DVec3;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use wingbeat_core::{
    analyze_with, Air, Analysis, CoefficientModel, ElementRule, FitCoefficients, ForceModel,
    FrameSource, Preset, SolveOptions, Term, Terms, Timing, Topology, Weight,
};

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn format_error(e: wingbeat_formats::FormatError) -> PyErr {
    match e {
        wingbeat_formats::FormatError::Io { .. } => PyOSError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// Frames borrowed from a NumPy buffer.
struct Borrowed<'a> {
    data: &'a [DVec3],
    vertices: usize,
    frames: usize,
}

impl FrameSource for Borrowed<'_> {
    fn frame_count(&self) -> usize {
        self.frames
    }
    fn frame(&self, k: usize) -> Cow<'_, [DVec3]> {
        Cow::Borrowed(&self.data[k * self.vertices..(k + 1) * self.vertices])
    }
    fn holds_frames(&self) -> bool {
        true
    }
}

/// The positions as `[DVec3]`: borrowed when the array is C-contiguous
/// and aligned, else copied.
fn positions<'a>(
    array: &'a PyReadonlyArray3<'_, f64>,
) -> PyResult<(Cow<'a, [DVec3]>, usize, usize)> {
    let shape = array.shape();
    if shape[2] != 3 {
        return Err(PyValueError::new_err(format!(
            "positions must have shape (frames, vertices, 3), got ({}, {}, {})",
            shape[0], shape[1], shape[2]
        )));
    }
    let (frames, vertices) = (shape[0], shape[1]);
    // Only C order lays each vertex's x, y, z side by side (as_slice also
    // accepts Fortran order, whose memory is contiguous but transposed).
    if array.is_c_contiguous() {
        if let Ok(flat) = array.as_slice() {
            if let Ok(v) = bytemuck::try_cast_slice::<f64, DVec3>(flat) {
                return Ok((Cow::Borrowed(v), frames, vertices));
            }
        }
    }
    let a = array.as_array();
    let mut v = Vec::with_capacity(frames * vertices);
    for k in 0..frames {
        for i in 0..vertices {
            v.push(DVec3::new(a[[k, i, 0]], a[[k, i, 1]], a[[k, i, 2]]));
        }
    }
    Ok((Cow::Owned(v), frames, vertices))
}

/// Whether `positions` would be read in place (no copy).
#[pyfunction]
fn _reads_in_place(positions: PyReadonlyArray3<'_, f64>) -> PyResult<bool> {
    Ok(matches!(self::positions(&positions)?.0, Cow::Borrowed(_)))
}

#[allow(clippy::too_many_arguments)]
fn model(
    preset: &str,
    coefficients: &str,
    thesis_a: f64,
    thesis_b: f64,
    element: &str,
    pitch_axis: f64,
    rho: f64,
    mu: f64,
    terms: Option<Vec<String>>,
) -> PyResult<ForceModel> {
    let preset = match preset {
        "thesis" => Preset::Thesis,
        "thin-plate" | "thin_plate" => Preset::ThinPlate,
        other => {
            return Err(value_error(format!(
                "model: `{other}` is not a model; use \"thesis\" or \"thin-plate\""
            )))
        }
    };
    let coefficients = match coefficients {
        "thesis" => CoefficientModel::Thesis {
            lift_max: thesis_a,
            drag_half_max: thesis_b,
        },
        "dickinson-1999" => CoefficientModel::Fit(FitCoefficients::dickinson_1999()),
        "stalled-plate" => CoefficientModel::StalledPlate,
        "attached-plate" => CoefficientModel::AttachedPlate,
        path => CoefficientModel::Table(
            wingbeat_formats::coefficients::read_table(std::path::Path::new(path))
                .map_err(format_error)?,
        ),
    };
    let element = match element {
        "square" => ElementRule::Square,
        "strip" => ElementRule::Strip,
        other => {
            return Err(value_error(format!(
                "element: `{other}` is not an element rule; use \"square\" or \"strip\""
            )))
        }
    };
    let terms = match terms {
        None => Terms::default(),
        Some(list) => {
            let mut t = Terms {
                lift: false,
                drag: false,
                added_mass: false,
                rotational: false,
            };
            for name in list {
                match name.as_str() {
                    "lift" => t.lift = true,
                    "drag" => t.drag = true,
                    "added_mass" | "added-mass" => t.added_mass = true,
                    "rotational" => t.rotational = true,
                    other => {
                        return Err(value_error(format!(
                            "terms: unknown term `{other}` (lift, drag, added_mass, rotational)"
                        )))
                    }
                }
            }
            t
        }
    };
    let m = ForceModel {
        preset,
        coefficients,
        terms,
        element,
        pitch_axis,
        air: Air {
            density: rho,
            viscosity: mu,
        },
    };
    m.validate().map_err(value_error)?;
    Ok(m)
}

fn vec3s(v: impl Iterator<Item = DVec3>, n: usize) -> Array2<f64> {
    let flat: Vec<f64> = v.flat_map(|p| p.to_array()).collect();
    Array2::from_shape_vec((n, 3), flat).expect("n x 3")
}

/// The result as a dict of NumPy arrays and numbers (the Python `Result` wraps it).
fn result_dict<'py>(
    py: Python<'py>,
    a: &Analysis,
    weight: Option<Weight>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = a.frames.len();
    let col =
        |f: &dyn Fn(&wingbeat_core::FrameTotals) -> f64| Array1::from_iter(a.frames.iter().map(f));
    d.set_item("time_s", col(&|f| f.time).into_pyarray(py))?;
    d.set_item("area_m2", col(&|f| f.area).into_pyarray(py))?;
    d.set_item("mean_alpha_rad", col(&|f| f.mean_alpha).into_pyarray(py))?;
    d.set_item("mean_speed_m_s", col(&|f| f.mean_speed).into_pyarray(py))?;
    d.set_item("power_w", col(&|f| f.power).into_pyarray(py))?;
    d.set_item(
        "downstroke",
        Array1::from_iter(a.frames.iter().map(|f| f.downstroke)).into_pyarray(py),
    )?;
    for t in Term::ALL {
        d.set_item(
            format!("{}_n", t.key()),
            vec3s(a.frames.iter().map(|f| f.forces.get(t)), n).into_pyarray(py),
        )?;
    }
    d.set_item(
        "total_n",
        vec3s(a.frames.iter().map(|f| f.forces.total()), n).into_pyarray(py),
    )?;
    d.set_item(
        "impulse_one_wing_n_s",
        a.total_impulse().to_array().to_vec(),
    )?;
    d.set_item(
        "impulse_both_wings_n_s",
        a.impulse_both_wings().to_array().to_vec(),
    )?;
    d.set_item(
        "mean_force_one_wing_n",
        a.mean_force().total().to_array().to_vec(),
    )?;
    let terms = PyDict::new(py);
    for t in Term::ALL {
        terms.set_item(t.key(), a.impulse.get(t).to_array().to_vec())?;
    }
    d.set_item("term_impulse_one_wing_n_s", terms)?;
    d.set_item("vertical_shares", a.vertical_shares().map(|s| s.to_vec()))?;
    d.set_item("period_s", a.period())?;
    d.set_item("mean_power_w", a.mean_power)?;
    d.set_item(
        "required_impulse_n_s",
        weight.map(|w| a.required_impulse(w)),
    )?;
    d.set_item("lift_ratio", weight.map(|w| a.lift_ratio(w)))?;
    d.set_item("warnings", a.warnings.messages())?;
    if let Some(pf) = &a.per_face {
        let shape = (pf.frames, pf.faces);
        let arr = |v: &[f64]| Array2::from_shape_vec(shape, v.to_vec()).expect("frames x faces");
        d.set_item("face_area_m2", arr(&pf.area).into_pyarray(py))?;
        d.set_item("face_alpha_rad", arr(&pf.alpha).into_pyarray(py))?;
        d.set_item("face_speed_m_s", arr(&pf.speed).into_pyarray(py))?;
        d.set_item(
            "face_counted",
            Array2::from_shape_vec(shape, pf.counted.clone())
                .expect("frames x faces")
                .into_pyarray(py),
        )?;
        for t in Term::ALL {
            let flat: Vec<f64> = pf.forces.iter().flat_map(|f| f.get(t).to_array()).collect();
            d.set_item(
                format!("face_{}_n", t.key()),
                Array3::from_shape_vec((pf.frames, pf.faces, 3), flat)
                    .expect("shape")
                    .into_pyarray(py),
            )?;
        }
    }
    Ok(d)
}

/// Face `i`'s vertex `v`, checked against the vertex count.
fn vertex(i: usize, v: i64, vertices: usize) -> PyResult<u32> {
    if v < 0 || v as usize >= vertices {
        return Err(value_error(format!(
            "face {i} refers to vertex {v}, but positions have {vertices} vertices"
        )));
    }
    Ok(v as u32)
}

/// The polygons of `faces`: a C-contiguous int64 array (faces, corners),
/// read in place, or a sequence of sequences of integers (lists are read
/// without going through Python's iteration protocol).
fn polygons(faces: &Bound<'_, PyAny>, vertices: usize) -> PyResult<Vec<Vec<u32>>> {
    if let Ok(array) = faces.cast::<PyArray2<i64>>() {
        let array = array.readonly();
        let corners = array.shape()[1];
        if corners < 3 {
            return Err(value_error(format!(
                "faces must have at least 3 columns (vertices per face), got {corners}"
            )));
        }
        let flat = array.as_slice().map_err(|_| {
            value_error("faces: an integer array must be C-contiguous (np.ascontiguousarray)")
        })?;
        return flat
            .chunks_exact(corners)
            .enumerate()
            .map(|(i, f)| f.iter().map(|&v| vertex(i, v, vertices)).collect())
            .collect();
    }
    let face = |i: usize, f: Bound<'_, PyAny>| -> PyResult<Vec<u32>> {
        let corner = |j: usize, v: Bound<'_, PyAny>| -> PyResult<u32> {
            let v: i64 = v.extract().map_err(|_| {
                value_error(format!(
                    "face {i}, corner {j}: {} is not an integer vertex index",
                    v.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                ))
            })?;
            vertex(i, v, vertices)
        };
        let p: Vec<u32> = match f.cast::<PyList>() {
            Ok(list) => list
                .iter()
                .enumerate()
                .map(|(j, v)| corner(j, v))
                .collect::<PyResult<_>>(),
            Err(_) => f
                .try_iter()
                .map_err(|_| value_error(format!("face {i} is not a sequence of vertex indices")))?
                .enumerate()
                .map(|(j, v)| corner(j, v?))
                .collect::<PyResult<_>>(),
        }?;
        if p.len() < 3 {
            return Err(value_error(format!(
                "face {i} has {} vertices; a polygon needs at least 3",
                p.len()
            )));
        }
        Ok(p)
    };
    match faces.cast::<PyList>() {
        Ok(list) => list.iter().enumerate().map(|(i, f)| face(i, f)).collect(),
        Err(_) => faces
            .try_iter()
            .map_err(|_| value_error("faces must be a sequence of polygons or an integer array"))?
            .enumerate()
            .map(|(i, f)| face(i, f?))
            .collect(),
    }
}

/// Analyses an animated mesh (see `wingbeat.analyze` for the parameters).
#[pyfunction]
#[pyo3(signature = (positions, faces, dt, periodic, flight_velocity, mass, g, preset, coefficients, thesis_a, thesis_b, element, pitch_axis, rho, mu, terms, per_face, groups))]
#[allow(clippy::too_many_arguments)]
fn analyze<'py>(
    py: Python<'py>,
    positions: PyReadonlyArray3<'py, f64>,
    faces: &Bound<'py, PyAny>,
    dt: f64,
    periodic: bool,
    flight_velocity: [f64; 3],
    mass: Option<f64>,
    g: f64,
    preset: &str,
    coefficients: &str,
    thesis_a: f64,
    thesis_b: f64,
    element: &str,
    pitch_axis: f64,
    rho: f64,
    mu: f64,
    terms: Option<Vec<String>>,
    per_face: bool,
    groups: Option<Vec<(String, Vec<u32>)>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (data, frames, vertices) = self::positions(&positions)?;
    let polys = polygons(faces, vertices)?;
    let topology = match groups {
        Some(g) => Topology::with_groups(vertices, &polys, g),
        None => Topology::new(vertices, &polys),
    }
    .map_err(value_error)?;
    let weight = match mass {
        Some(m) if m.is_finite() && m > 0.0 && g.is_finite() && g > 0.0 => {
            Some(Weight { mass: m, g })
        }
        Some(m) => {
            return Err(value_error(format!(
                "mass must be positive (kg) and g positive (m/s^2), got mass {m}, g {g}"
            )))
        }
        None => None,
    };
    let options = SolveOptions {
        model: model(
            preset,
            coefficients,
            thesis_a,
            thesis_b,
            element,
            pitch_axis,
            rho,
            mu,
            terms,
        )?,
        flight_velocity: DVec3::from_array(flight_velocity),
        per_face,
    };
    if per_face {
        wingbeat_formats::memory::per_face_fits(topology.face_count(), frames).map_err(|e| {
            pyo3::exceptions::PyMemoryError::new_err(format!("{e}; call with per_face=False"))
        })?;
    }
    let timing = Timing { dt, periodic };
    let source = Borrowed {
        data: &data,
        vertices,
        frames,
    };
    let analysis = py
        .detach(|| analyze_with(&topology, &source, timing, &options, None))
        .map_err(value_error)?;
    result_dict(py, &analysis, weight)
}

/// Reads an animated mesh: an OBJ sequence (directory or pattern), a .pc2
/// point cache with its `base` OBJ, an .mdd cache with its `base` OBJ (in
/// Blender's scene axes, at `fps`/`dt` or its frame times' rate), a glTF
/// animation (.gltf/.glb, in glTF's axes mapped to wingbeat's, sampled at
/// `fps` or at its keys' rate; `animation` a name, an index or "all", by
/// default those that move the meshes read, together when no two animate
/// the same thing), or a USD stage
/// (.usd/.usda/.usdc/.usdz, in its own units and up axis, sampled at `fps`
/// or once per time code).
/// `groups` keeps only the faces of the named face groups (OBJ `g`/`o`
/// names, glTF meshes). Returns (positions (frames, vertices, 3) in m,
/// faces, dt).
#[pyfunction]
#[pyo3(signature = (path, fps=None, dt=None, units="m", flip_normals=false, periodic=true, base=None, animation=None, mesh_name=None, groups=None))]
#[allow(clippy::too_many_arguments)]
fn load_mesh<'py>(
    py: Python<'py>,
    path: &str,
    fps: Option<f64>,
    dt: Option<f64>,
    units: &str,
    flip_normals: bool,
    periodic: bool,
    base: Option<&str>,
    animation: Option<&str>,
    mesh_name: Option<&str>,
    groups: Option<Vec<String>>,
) -> PyResult<(Bound<'py, PyAny>, Vec<Vec<u32>>, f64)> {
    let p = std::path::Path::new(path);
    let ext = p
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let gltf = matches!(ext.as_deref(), Some("gltf" | "glb"));
    let usd = matches!(ext.as_deref(), Some("usd" | "usda" | "usdc" | "usdz"));
    let scale = match units {
        "m" => 1.0,
        "cm" => 0.01,
        "mm" => 0.001,
        other => return Err(value_error(format!("units: `{other}` is not m, cm or mm"))),
    };
    if !gltf && animation.is_some() {
        return Err(value_error("animation chooses within a glTF file"));
    }
    if !(gltf || usd) && mesh_name.is_some() {
        return Err(value_error(
            "mesh_name chooses within a glTF file or a USD stage",
        ));
    }
    let mesh = if ext.as_deref() == Some("mdd") {
        let Some(b) = base else {
            return Err(value_error(
                "an .mdd point cache needs base=\"wing.obj\" for its polygons",
            ));
        };
        let dt = frame_interval(fps, dt, false)?;
        wingbeat_formats::mdd::read(
            p,
            std::path::Path::new(b),
            &wingbeat_formats::mdd::MddOptions {
                scale,
                flip_normals,
                axes: wingbeat_formats::mdd::mdd_axes(),
                dt,
                periodic,
            },
        )
        .map_err(format_error)?
        .0
    } else if usd {
        if dt.is_some() {
            return Err(value_error(
                "a USD stage is sampled at fps (default: one frame per time code), not dt",
            ));
        }
        wingbeat_formats::usd::read(
            p,
            &wingbeat_formats::usd::UsdOptions {
                mesh_name: mesh_name.map(str::to_string),
                fps,
                periodic,
                scale: (units != "m").then_some(scale),
                flip_normals,
                axes: None,
            },
        )
        .map_err(format_error)?
        .0
    } else if gltf {
        if dt.is_some() {
            return Err(value_error(
                "a glTF animation is sampled at fps (default: its keys' rate), not dt",
            ));
        }
        wingbeat_formats::gltf::read(
            p,
            &wingbeat_formats::gltf::GltfOptions {
                animation: animation.map(wingbeat_formats::gltf::AnimationChoice::parse),
                mesh_name: mesh_name.map(str::to_string),
                fps,
                periodic,
                scale,
                flip_normals,
                axes: wingbeat_formats::gltf::gltf_axes(),
            },
        )
        .map_err(format_error)?
        .0
    } else {
        let dt = frame_interval(fps, dt, true)?.expect("required");
        let load = wingbeat_formats::sequence::LoadOptions {
            scale,
            flip_normals,
            axes: wingbeat_core::AxisMap::IDENTITY,
            timing: Timing { dt, periodic },
        };
        match (ext.as_deref(), base) {
            (Some("pc2"), Some(b)) => {
                wingbeat_formats::pc2::read(p, std::path::Path::new(b), &load)
                    .map_err(format_error)?
            }
            (Some("pc2"), None) => {
                return Err(value_error(
                    "a .pc2 point cache needs base=\"wing.obj\" for its polygons",
                ))
            }
            _ => wingbeat_formats::sequence::read_obj_sequence(p, &load).map_err(format_error)?,
        }
    };
    // Only the named face groups' faces (one wing of a mesh of both).
    let mesh = match groups {
        Some(names) => {
            let part = mesh.topology.only_groups(&names).map_err(value_error)?;
            mesh.with_topology(part).map_err(value_error)?
        }
        None => mesh,
    };
    Ok(mesh_tuple(py, &mesh))
}

/// The frame interval (s) from `fps` or `dt`, at most one of them given
/// and positive; `None` when neither is, unless one is `required`.
fn frame_interval(fps: Option<f64>, dt: Option<f64>, required: bool) -> PyResult<Option<f64>> {
    match (fps, dt) {
        (Some(f), None) if f > 0.0 && f.is_finite() => Ok(Some(1.0 / f)),
        (None, Some(d)) if d > 0.0 && d.is_finite() => Ok(Some(d)),
        (None, None) if !required => Ok(None),
        _ if required => Err(value_error("give exactly one of fps > 0 or dt > 0")),
        _ => Err(value_error("give at most one of fps > 0 or dt > 0")),
    }
}

/// An animated mesh as Python sees it: (positions (frames, vertices, 3) in
/// m, faces, dt in s).
fn mesh_tuple<'py>(
    py: Python<'py>,
    mesh: &wingbeat_core::AnimatedMesh,
) -> (Bound<'py, PyAny>, Vec<Vec<u32>>, f64) {
    let (n, v) = (mesh.frame_count(), mesh.topology.vertex_count());
    let flat: Vec<f64> = mesh
        .flat_positions()
        .iter()
        .flat_map(|p| p.to_array())
        .collect();
    let arr = Array3::from_shape_vec((n, v, 3), flat)
        .expect("shape")
        .into_pyarray(py)
        .into_any();
    (
        arr,
        mesh.topology.faces().map(<[u32]>::to_vec).collect(),
        mesh.timing.dt,
    )
}

/// Reads a marker file (CSV, DLTdv, C3D): returns (names, dt, data (frames, markers, 3) with NaN where untracked), in the file's units and axes.
#[pyfunction]
#[pyo3(signature = (path, names=None, fps=None))]
fn load_markers<'py>(
    py: Python<'py>,
    path: &str,
    names: Option<Vec<String>>,
    fps: Option<f64>,
) -> PyResult<(Vec<String>, f64, Bound<'py, PyAny>)> {
    let set = wingbeat_formats::markers::read(
        std::path::Path::new(path),
        None,
        &names.unwrap_or_default(),
        fps,
    )
    .map_err(format_error)?;
    let (n, m) = (set.frames(), set.names.len());
    let flat: Vec<f64> = set.data.iter().flat_map(|p| p.to_array()).collect();
    Ok((
        set.names.clone(),
        set.dt,
        Array3::from_shape_vec((n, m, 3), flat)
            .expect("shape")
            .into_pyarray(py)
            .into_any(),
    ))
}

/// The marker pipeline (see `wingbeat.markers`): returns the cleaning record
/// and one result dict per wingbeat.
#[pyfunction]
#[pyo3(signature = (path, panels, names, fps, units, axes, mirror, max_gap, filter_hz, gaps, wingbeats, tip, subdivide, orient, flight_velocity, mass, g, preset, element))]
#[allow(clippy::too_many_arguments)]
fn markers<'py>(
    py: Python<'py>,
    path: &str,
    panels: &str,
    names: Option<Vec<String>>,
    fps: Option<f64>,
    units: f64,
    axes: &str,
    mirror: bool,
    max_gap: usize,
    filter_hz: Option<f64>,
    gaps: &str,
    wingbeats: &str,
    tip: Option<String>,
    subdivide: usize,
    orient: bool,
    flight_velocity: [f64; 3],
    mass: Option<f64>,
    g: f64,
    preset: &str,
    element: &str,
) -> PyResult<Bound<'py, PyDict>> {
    use wingbeat_mocap::pipeline::{self, Cleaning, GapPolicy, Selection};
    let raw = wingbeat_formats::markers::read(
        std::path::Path::new(path),
        None,
        &names.unwrap_or_default(),
        fps,
    )
    .map_err(format_error)?;
    let axes = wingbeat_mocap::AxisMap::parse(axes).map_err(value_error)?;
    let set = raw.to_analysis(units, axes);
    let set = if mirror { set.mirrored() } else { set };
    let panels = wingbeat_mocap::panels::parse(panels).map_err(value_error)?;
    let mut used = Vec::new();
    for n in panels.iter().flatten().chain(tip.iter()) {
        let i = set.index(n).map_err(value_error)?;
        if !used.contains(&i) {
            used.push(i);
        }
    }
    let tip = match &tip {
        Some(t) => set.index(t).map_err(value_error)?,
        None => pipeline::default_tip(&set, &panels).map_err(value_error)?,
    };
    let policy = match gaps {
        "drop" => GapPolicy::Drop,
        "refuse" => GapPolicy::Refuse,
        other => {
            return Err(value_error(format!(
                "gaps: `{other}` is not \"drop\" or \"refuse\""
            )))
        }
    };
    let cleaning = Cleaning {
        max_gap,
        filter_hz,
        policy,
    };
    let selection = Selection::parse(wingbeats).map_err(value_error)?;
    let weight = mass.map(|m| Weight { mass: m, g });
    let options = SolveOptions {
        model: model(
            preset, "thesis", 1.64, 1.5, element, 0.25, 1.225, 1.53e-5, None,
        )?,
        flight_velocity: DVec3::from_array(flight_velocity),
        per_face: false,
    };
    let prepared = py
        .detach(|| pipeline::prepare(&set, &used, tip, cleaning, selection))
        .map_err(value_error)?;
    let out = PyDict::new(py);
    out.set_item("frame_rate_hz", 1.0 / prepared.set.dt)?;
    out.set_item(
        "gaps",
        prepared
            .gaps
            .iter()
            .map(|g| (g.marker.clone(), g.start, g.len, g.filled))
            .collect::<Vec<_>>(),
    )?;
    out.set_item(
        "left_out",
        prepared
            .dropped
            .iter()
            .map(|(b, m, k)| (b.start, b.end, m.clone(), *k))
            .collect::<Vec<_>>(),
    )?;
    let list = PyList::empty(py);
    for b in &prepared.kept {
        let (mesh, turned) = pipeline::wingbeat_mesh(&prepared.set, b, &panels, subdivide, orient)
            .map_err(value_error)?;
        let analysis = py
            .detach(|| wingbeat_core::analyze(&mesh, &options))
            .map_err(value_error)?;
        let d = PyDict::new(py);
        d.set_item("frames", (b.start, b.end))?;
        d.set_item("period_s", b.frames() as f64 * prepared.set.dt)?;
        d.set_item("turned_panels", turned)?;
        d.set_item("result", result_dict(py, &analysis, weight)?)?;
        list.append(d)?;
    }
    out.set_item("wingbeats", list)?;
    Ok(out)
}

/// A scenario: the digital bird, its wingbeat, the flight and the model.
#[pyclass(module = "wingbeat._wingbeat")]
struct Scenario {
    inner: wingbeat_bird::Scenario,
    loaded: wingbeat_bird::Loaded,
}

#[pymethods]
impl Scenario {
    /// The built-in blackbird (a reconstruction from published dimensions).
    #[staticmethod]
    fn default() -> Scenario {
        Scenario {
            inner: wingbeat_bird::Scenario::blackbird(),
            loaded: wingbeat_bird::Loaded::default(),
        }
    }

    /// A scenario from TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Scenario> {
        Ok(Scenario {
            inner: wingbeat_bird::Scenario::from_toml(text).map_err(value_error)?,
            loaded: wingbeat_bird::Loaded::default(),
        })
    }

    /// A scenario file and the files it names.
    #[staticmethod]
    fn load(path: &str) -> PyResult<Scenario> {
        let (inner, loaded) = wingbeat_formats::study::read_scenario(std::path::Path::new(path))
            .map_err(format_error)?;
        Ok(Scenario { inner, loaded })
    }

    /// The scenario as TOML text.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// Scenario name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Body mass (kg).
    #[getter]
    fn mass_kg(&self) -> f64 {
        self.inner.bird.mass_kg
    }

    /// Runs one case (`fine_rigid`, `coarse_markers`, `fine_bend`, `fine_twist`),
    /// or with no case the scenario as written; returns the result dict.
    #[pyo3(signature = (case=None, per_face=false))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        case: Option<&str>,
        per_face: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let w = wingbeat_bird::study::weight(&self.inner);
        let r = match case {
            None => py.detach(|| wingbeat_bird::study::run_scenario(&self.inner, &self.loaded, per_face)),
            Some(key) => {
                let c = wingbeat_bird::Case::ALL
                    .into_iter()
                    .find(|c| c.key() == key)
                    .ok_or_else(|| value_error(format!("case: `{key}` is not one of coarse_markers, fine_rigid, fine_bend, fine_twist")))?;
                py.detach(|| wingbeat_bird::study::run_case(&self.inner, c, &self.loaded, per_face))
            }
        }
        .map_err(value_error)?;
        result_dict(py, &r.analysis, Some(w))
    }

    /// The thesis's four cases: a list of dicts with our figures beside the thesis's.
    fn study<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let results: Vec<_> = py
            .detach(|| {
                wingbeat_bird::Case::ALL
                    .iter()
                    .map(|&c| wingbeat_bird::study::run_case(&self.inner, c, &self.loaded, false))
                    .collect::<Result<Vec<_>, _>>()
            })
            .map_err(value_error)?;
        let rec = wingbeat_formats::study::record(&self.inner, &results);
        let list = PyList::empty(py);
        for c in &rec.cases {
            let d = PyDict::new(py);
            d.set_item("key", c.key)?;
            d.set_item("title", c.title)?;
            d.set_item("impulse_y_one_wing_n_s", c.impulse_y_one_wing_n_s)?;
            d.set_item("mean_force_y_one_wing_n", c.mean_force_y_one_wing_n)?;
            d.set_item("lift_ratio", c.lift_ratio)?;
            d.set_item("vertical_shares", c.vertical_shares.map(|s| s.to_vec()))?;
            d.set_item("thesis_lift_ratio", c.thesis.lift_ratio)?;
            list.append(d)?;
        }
        Ok(list)
    }
}

/// A wing driven by stroke, deviation and pitch angles (the scenario's
/// `[wing]` and `[motion]` sections).
#[pyclass(module = "wingbeat._wingbeat")]
struct WingScenario {
    inner: wingbeat_bird::angle_wing::WingScenario,
    loaded: wingbeat_bird::angle_wing::WingLoaded,
}

#[pymethods]
impl WingScenario {
    /// The built-in hovering wing (an illustration, not a measured insect).
    #[staticmethod]
    fn hover() -> WingScenario {
        WingScenario {
            inner: wingbeat_bird::angle_wing::WingScenario::hover(),
            loaded: Default::default(),
        }
    }

    /// A scenario from TOML text (one that names no files).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<WingScenario> {
        Ok(WingScenario {
            inner: wingbeat_bird::angle_wing::WingScenario::from_toml(text).map_err(value_error)?,
            loaded: Default::default(),
        })
    }

    /// A scenario file and the files it names (outline, angle series, table).
    #[staticmethod]
    fn load(path: &str) -> PyResult<WingScenario> {
        let (inner, loaded) =
            wingbeat_formats::scenario::read_wing_scenario(std::path::Path::new(path))
                .map_err(format_error)?;
        Ok(WingScenario { inner, loaded })
    }

    /// The scenario as TOML text.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// Scenario name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Runs the wingbeat; returns the result dict (lift ratio when the
    /// scenario gives a mass).
    #[pyo3(signature = (per_face=false))]
    fn run<'py>(&self, py: Python<'py>, per_face: bool) -> PyResult<Bound<'py, PyDict>> {
        let wing = self.inner.wing(&self.loaded).map_err(value_error)?;
        let model = self
            .inner
            .force_model(self.loaded.table.clone())
            .map_err(value_error)?;
        let options = SolveOptions {
            model,
            flight_velocity: self.inner.flight_velocity(),
            per_face,
        };
        let a = py.detach(|| wing.analyze(&options)).map_err(value_error)?;
        result_dict(py, &a, self.inner.weight())
    }

    /// The posed wing: (positions (frames, vertices, 3) in m, faces, dt).
    fn mesh<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Vec<Vec<u32>>, f64)> {
        let mesh = self
            .inner
            .wing(&self.loaded)
            .map_err(value_error)?
            .to_mesh()
            .map_err(value_error)?;
        Ok(mesh_tuple(py, &mesh))
    }
}

#[pymodule]
fn _wingbeat(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(load_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(load_markers, m)?)?;
    m.add_function(wrap_pyfunction!(markers, m)?)?;
    m.add_function(wrap_pyfunction!(_reads_in_place, m)?)?;
    m.add_class::<Scenario>()?;
    m.add_class::<WingScenario>()?;
    Ok(())
}
