//! # wingbeat-viewer
//!
//! `wingbeat serve`: a local web page showing the wing in 3-D through the
//! wingbeat with its forces, and controls that change the model and
//! recompute on the server. The page, its script and three.js (vendored
//! from npm, MIT, `assets/vendor/three/`) are compiled into the binary.
//!
//! API (JSON):
//! - `GET /api/model`: the topology (faces, groups), frames, frame interval,
//!   the mode and the parameters' defaults and ranges;
//! - `POST /api/compute` with [`Params`]: positions of every frame, per-face
//!   fields, per-frame series, centre of pressure and total force, and the
//!   summary. Malformed JSON, unknown fields and values out of range get a
//!   400 with a message; bodies over 16 KiB get a 413.
//!
//! The server reads no file after it starts: everything it serves was
//! loaded or compiled in beforehand.
#![warn(missing_docs)]

use std::sync::Arc;

use axum::extract::rejection::JsonRejection;
use axum::extract::{DefaultBodyLimit, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use glam::DVec3;
use serde::Deserialize;
use serde_json::{json, Value};
use wingbeat_bird::study::{self, Loaded};
use wingbeat_bird::Scenario;
use wingbeat_core::{
    analyze, Analysis, AnimatedMesh, CoefficientModel, ElementRule, FaceMask, ForceModel, Preset,
    SolveOptions, Term, Weight,
};

static INDEX: &str = include_str!("../assets/index.html");
static APP: &str = include_str!("../assets/app.js");
static THREE_MODULE: &str = include_str!("../assets/vendor/three/three.module.js");
static THREE_CORE: &str = include_str!("../assets/vendor/three/three.core.js");
static ORBIT: &str = include_str!("../assets/vendor/three/OrbitControls.js");

/// Largest request body accepted (bytes).
pub const BODY_LIMIT: usize = 16 * 1024;

/// The most face-frames a mesh may have to be viewed: every recompute
/// sends the page each face at every frame (positions, colours, forces),
/// about 100 bytes of JSON a face-frame, so this is a page of about 100 MB.
/// Browsers fail to parse a few hundred.
pub const MAX_FACE_FRAMES: usize = 1_000_000;

/// Whether a mesh of `faces` x `frames` is small enough to view, or why not.
pub fn fits_page(faces: usize, frames: usize) -> Result<(), String> {
    let n = faces.saturating_mul(frames);
    if n <= MAX_FACE_FRAMES {
        return Ok(());
    }
    Err(format!(
        "the viewer sends every face at every frame to the browser, about 100 bytes each; {faces} faces x {frames} frames is {n} face-frames, over its limit of {MAX_FACE_FRAMES}: serve a coarser mesh or fewer frames (one in {} would do), or analyse this one with `wingbeat analyze`",
        n.div_ceil(MAX_FACE_FRAMES)
    ))
}

/// What the viewer shows.
pub enum Source {
    /// A bird scenario (the built-in blackbird, or a file), with what it refers to.
    Bird(Box<Scenario>, Loaded),
    /// An animated mesh with its flight condition and force model.
    Mesh(Box<MeshSource>),
}

/// An animated mesh to view, with what its forces are computed from.
pub struct MeshSource {
    /// The animation (m).
    pub mesh: AnimatedMesh,
    /// Flight velocity (m/s).
    pub velocity: DVec3,
    /// The weight, if known.
    pub weight: Option<Weight>,
    /// The force model the page's controls start from.
    pub model: ForceModel,
}

/// One recompute: the posed mesh (m), which faces counted, the analysis,
/// the bird's weight and the flight velocity (m/s).
pub struct Computed {
    /// The posed animation.
    pub mesh: AnimatedMesh,
    /// Counted faces, when occlusion was on.
    pub mask: Option<FaceMask>,
    /// The result.
    pub analysis: Analysis,
    /// The weight, when known.
    pub weight: Option<Weight>,
    /// Flight velocity (m/s).
    pub velocity: DVec3,
}

/// The server's state: the source, shared by every request.
pub struct Viewer {
    source: Source,
    /// What was assumed in reading and flying the source, for the page.
    notes: Vec<String>,
}

/// The parameters a page may change; missing ones keep the source's value.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Peak feather twist at P9 (deg); the study's twist curve scaled to it. Bird only.
    pub twist_deg: Option<f64>,
    /// Peak feather bend at P9 (deg); the study's bend curve scaled to it. Bird only.
    pub bend_deg: Option<f64>,
    /// A of the thesis's lift curve.
    pub thesis_a: Option<f64>,
    /// B of the thesis's drag curve.
    pub thesis_b: Option<f64>,
    /// `thesis` or `thin-plate`.
    pub preset: Option<String>,
    /// Flight speed (m/s) along +x.
    pub speed_m_s: Option<f64>,
    /// Feather occlusion on or off. Bird only.
    pub occlusion: Option<bool>,
    /// `square` or `strip`.
    pub element: Option<String>,
}

/// An error for the page: a status and a message.
#[derive(Debug)]
pub struct ApiError(StatusCode, String);

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.0, Json(json!({ "error": self.1 }))).into_response()
    }
}

fn bad(msg: impl Into<String>) -> ApiError {
    ApiError(StatusCode::BAD_REQUEST, msg.into())
}

fn range(name: &str, v: Option<f64>, lo: f64, hi: f64) -> Result<(), ApiError> {
    match v {
        Some(x) if !(x.is_finite() && (lo..=hi).contains(&x)) => Err(bad(format!(
            // `{x:?}`: 1e300 as `1e300`, not three hundred digits.
            "{name} must be a number in {lo}..{hi}, got {x:?}"
        ))),
        _ => Ok(()),
    }
}

impl Params {
    /// Checks every value's range.
    pub fn validate(&self, bird: bool) -> Result<(), ApiError> {
        range("twist_deg", self.twist_deg, -90.0, 90.0)?;
        range("bend_deg", self.bend_deg, -90.0, 90.0)?;
        range("thesis_a", self.thesis_a, 0.0, 5.0)?;
        range("thesis_b", self.thesis_b, 0.0, 5.0)?;
        range("speed_m_s", self.speed_m_s, 0.0, 50.0)?;
        if let Some(p) = &self.preset {
            if p != "thesis" && p != "thin-plate" {
                return Err(bad(format!(
                    "preset must be \"thesis\" or \"thin-plate\", got \"{p}\""
                )));
            }
        }
        if let Some(e) = &self.element {
            if e != "square" && e != "strip" {
                return Err(bad(format!(
                    "element must be \"square\" or \"strip\", got \"{e}\""
                )));
            }
        }
        if !bird
            && (self.twist_deg.is_some() || self.bend_deg.is_some() || self.occlusion.is_some())
        {
            return Err(bad(
                "twist_deg, bend_deg and occlusion apply to a bird scenario, not to a mesh",
            ));
        }
        Ok(())
    }
}

/// `keys` scaled so that their largest magnitude is `peak` (deg).
fn scaled(keys: &[[f64; 2]], peak: f64) -> Vec<[f64; 2]> {
    let m = keys.iter().map(|k| k[1].abs()).fold(0.0, f64::max);
    if m == 0.0 {
        return vec![[0.0, peak]];
    }
    keys.iter().map(|k| [k[0], k[1] * peak / m]).collect()
}

/// The scenario with the page's parameters applied: what `wingbeat run`
/// runs for the same settings (with the study off).
pub fn apply(s: &Scenario, p: &Params) -> Scenario {
    let mut s = s.clone();
    if let Some(t) = p.twist_deg {
        s.wingbeat.twist_deg = scaled(&s.study.twist_deg, t);
    }
    if let Some(b) = p.bend_deg {
        s.wingbeat.bend_deg = scaled(&s.study.bend_deg, b);
    }
    if let Some(a) = p.thesis_a {
        s.model.thesis_a = a;
    }
    if let Some(b) = p.thesis_b {
        s.model.thesis_b = b;
    }
    if let Some(pr) = &p.preset {
        s.model.preset = if pr == "thin-plate" {
            Preset::ThinPlate
        } else {
            Preset::Thesis
        };
    }
    if let Some(e) = &p.element {
        s.model.element = if e == "strip" {
            ElementRule::Strip
        } else {
            ElementRule::Square
        };
    }
    if let Some(v) = p.speed_m_s {
        s.flight.velocity_m_s = [v, 0.0, 0.0];
    }
    if let Some(o) = p.occlusion {
        s.occlusion.enabled = o;
    }
    s.study.enabled = false;
    s
}

impl Viewer {
    /// A viewer of `source`.
    #[must_use]
    pub fn new(source: Source) -> Viewer {
        Viewer {
            source,
            notes: Vec::new(),
        }
    }

    /// The viewer, with `notes` (what was assumed in reading and flying the
    /// source: a flight speed, a mass, a frame rate) shown on the page.
    #[must_use]
    pub fn with_notes(mut self, notes: Vec<String>) -> Viewer {
        self.notes = notes;
        self
    }

    /// Runs the model with `p`: the posed mesh, the mask and the analysis.
    pub fn compute(&self, p: &Params) -> Result<Computed, ApiError> {
        match &self.source {
            Source::Bird(s, loaded) => {
                p.validate(true)?;
                let s = apply(s, p);
                let r = study::run_scenario(&s, loaded, true).map_err(|e| bad(e.to_string()))?;
                Ok(Computed {
                    mesh: r.mesh,
                    mask: r.counted,
                    analysis: r.analysis,
                    weight: Some(study::weight(&s)),
                    velocity: s.flight_velocity(),
                })
            }
            Source::Mesh(m) => {
                p.validate(false)?;
                let mut model = m.model.clone();
                if let CoefficientModel::Thesis {
                    lift_max,
                    drag_half_max,
                } = &mut model.coefficients
                {
                    *lift_max = p.thesis_a.unwrap_or(*lift_max);
                    *drag_half_max = p.thesis_b.unwrap_or(*drag_half_max);
                }
                match p.preset.as_deref() {
                    Some("thin-plate") => model.preset = Preset::ThinPlate,
                    Some("thesis") => model.preset = Preset::Thesis,
                    _ => {}
                }
                match p.element.as_deref() {
                    Some("strip") => model.element = ElementRule::Strip,
                    Some("square") => model.element = ElementRule::Square,
                    _ => {}
                }
                let velocity = p.speed_m_s.map_or(m.velocity, |s| DVec3::new(s, 0.0, 0.0));
                let a = analyze(
                    &m.mesh,
                    &SolveOptions {
                        model,
                        flight_velocity: velocity,
                        per_face: true,
                    },
                )
                .map_err(|e| bad(e.to_string()))?;
                Ok(Computed {
                    mesh: m.mesh.clone(),
                    mask: None,
                    analysis: a,
                    weight: m.weight,
                    velocity,
                })
            }
        }
    }

    /// `/api/model`.
    pub fn model(&self) -> Result<Value, ApiError> {
        let (mesh, mode, model, speed) = match &self.source {
            Source::Bird(s, loaded) => (
                s.wing(&loaded.scans)
                    .map_err(|e| bad(e.to_string()))?
                    .to_mesh()
                    .map_err(|e| bad(e.to_string()))?,
                "bird",
                s.force_model(loaded.table.clone())
                    .map_err(|e| bad(e.to_string()))?,
                s.flight_velocity().length(),
            ),
            Source::Mesh(m) => (m.mesh.clone(), "mesh", m.model.clone(), m.velocity.length()),
        };
        // The animation's reach from the origin (m), to frame the view.
        let size = mesh
            .flat_positions()
            .iter()
            .map(|p| p.length())
            .fold(0.0, f64::max);
        let (thesis, a0, b0) = match model.coefficients {
            CoefficientModel::Thesis {
                lift_max,
                drag_half_max,
            } => (true, lift_max, drag_half_max),
            _ => (false, 1.64, 1.5),
        };
        let t = &mesh.topology;
        Ok(json!({
            "mode": mode,
            "assumptions": self.notes,
            "frames": mesh.frame_count(),
            "dt_s": mesh.timing.dt,
            "vertices": t.vertex_count(),
            "faces": t.faces().map(<[u32]>::to_vec).collect::<Vec<_>>(),
            "groups": t.groups().iter().map(|g| json!({"name": g.name, "faces": g.faces})).collect::<Vec<_>>(),
            "size_m": size,
            "thesis_coefficients": thesis,
            "params": {
                "twist_deg": {"min": -90, "max": 90, "default": 0},
                "bend_deg": {"min": -90, "max": 90, "default": 0},
                "thesis_a": {"min": 0, "max": 5, "default": a0},
                "thesis_b": {"min": 0, "max": 5, "default": b0},
                "speed_m_s": {"min": 0, "max": 50, "default": speed},
                "preset": {"default": match model.preset { Preset::Thesis => "thesis", Preset::ThinPlate => "thin-plate" }},
                "element": {"default": match model.element { ElementRule::Square => "square", ElementRule::Strip => "strip" }},
            },
        }))
    }
}

/// `x` to `step` (e.g. 1e-6 m), so the JSON carries short numbers.
fn to(x: f64, step: f64) -> f64 {
    if x.is_finite() {
        (x / step).round() * step
    } else {
        0.0
    }
}

/// Forces and rounded-off figures: six significant digits.
fn round(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return 0.0;
    }
    let e = x.abs().log10().floor() - 5.0;
    to(x, 10f64.powf(e))
}

/// The `/api/compute` answer.
pub fn answer(
    mesh: &AnimatedMesh,
    mask: Option<&FaceMask>,
    a: &Analysis,
    w: Option<Weight>,
    v: DVec3,
) -> Value {
    let pf = a.per_face.as_ref().expect("computed with per-face fields");
    let (n, f) = (pf.frames, pf.faces);
    let positions: Vec<f64> = mesh
        .flat_positions()
        .iter()
        .flat_map(|p| p.to_array())
        .map(|x| to(x, 1e-6))
        .collect();
    let mut force_per_area = Vec::with_capacity(n * f);
    let mut face_force = Vec::with_capacity(n * f * 3);
    let mut cop = Vec::with_capacity(n * 3);
    for k in 0..n {
        let pos = mesh.positions(k);
        let (mut wsum, mut c) = (0.0, DVec3::ZERO);
        for (fi, face) in mesh.topology.faces().enumerate() {
            let i = pf.index(k, fi);
            let total = pf.forces[i].total();
            force_per_area.push(to(
                if pf.area[i] > 0.0 {
                    total.length() / pf.area[i]
                } else {
                    0.0
                },
                1e-3,
            ));
            face_force.extend(total.to_array().map(|x| to(x, 1e-8)));
            let g = wingbeat_core::geometry::polygon(pos, face);
            wsum += total.length();
            c += g.centroid * total.length();
        }
        let cp = if wsum > 0.0 { c / wsum } else { DVec3::ZERO };
        cop.extend(cp.to_array().map(|x| to(x, 1e-6)));
    }
    let series = |t: Term| {
        a.frames
            .iter()
            .map(|fr| round(fr.forces.get(t).y))
            .collect::<Vec<_>>()
    };
    let shares = a.vertical_shares();
    let strokes = a.beats_up_and_down();
    json!({
        "frames": n,
        "faces": f,
        "dt_s": a.timing.dt,
        "positions": positions,
        "alpha_deg": pf.alpha.iter().map(|x| to(x.to_degrees(), 1e-3)).collect::<Vec<_>>(),
        "speed_m_s": pf.speed.iter().map(|x| to(*x, 1e-4)).collect::<Vec<_>>(),
        "force_per_area_n_m2": force_per_area,
        "counted": (0..n * f).map(|i| u8::from(mask.map_or(pf.counted[i], |m| m.get(i / f, i % f)))).collect::<Vec<_>>(),
        "face_force_n": face_force,
        "centre_of_pressure_m": cop,
        "total_force_n": a.frames.iter().flat_map(|fr| fr.forces.total().to_array().map(round)).collect::<Vec<_>>(),
        "series": {
            "time_ms": a.frames.iter().map(|fr| fr.time * 1e3).collect::<Vec<_>>(),
    "downstroke": a.frames.iter().map(|fr| fr.downstroke && strokes).collect::<Vec<_>>(),
            "lift_y": series(Term::Lift),
            "drag_y": series(Term::Drag),
            "added_mass_y": series(Term::AddedMass),
            "rotational_y": series(Term::Rotational),
            "total_y": a.frames.iter().map(|fr| round(fr.forces.total().y)).collect::<Vec<_>>(),
            "weight_per_wing_n": w.map(|w| 0.5 * w.mass * w.g),
        },
        "summary": {
            "impulse_one_wing_n_s": a.total_impulse().to_array(),
            "mean_force_one_wing_n": a.mean_force().total().to_array(),
            "lift_ratio": w.map(|w| a.lift_ratio(w)),
            "vertical_shares": shares,
            "mean_power_w": a.mean_power,
            "flight_velocity_m_s": v.to_array(),
            "warnings": a.warnings.messages(),
        },
    })
}

async fn compute(
    State(v): State<Arc<Viewer>>,
    body: Result<Json<Params>, JsonRejection>,
) -> Result<Json<Value>, ApiError> {
    let Json(p) = body.map_err(|e| match e {
        JsonRejection::BytesRejection(_) => ApiError(
            StatusCode::PAYLOAD_TOO_LARGE,
            format!("request body too large (limit {BODY_LIMIT} bytes)"),
        ),
        other => bad(format!("bad request: {}", other.body_text())),
    })?;
    let out = tokio::task::spawn_blocking(move || {
        let c = v.compute(&p)?;
        Ok::<_, ApiError>(answer(
            &c.mesh,
            c.mask.as_ref(),
            &c.analysis,
            c.weight,
            c.velocity,
        ))
    })
    .await
    .map_err(|e| ApiError(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))??;
    Ok(Json(out))
}

async fn model(State(v): State<Arc<Viewer>>) -> Result<Json<Value>, ApiError> {
    tokio::task::spawn_blocking(move || v.model().map(Json))
        .await
        .map_err(|e| ApiError(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?
}

fn asset(kind: &'static str, body: &'static str) -> impl IntoResponse {
    (
        [
            (header::CONTENT_TYPE, kind),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        body,
    )
}

/// The router: the page, its scripts and the API.
pub fn router(viewer: Viewer) -> Router {
    let js = "text/javascript; charset=utf-8";
    Router::new()
        .route(
            "/",
            get(|| async { asset("text/html; charset=utf-8", INDEX) }),
        )
        .route("/app.js", get(move || async move { asset(js, APP) }))
        .route(
            "/vendor/three.module.js",
            get(move || async move { asset(js, THREE_MODULE) }),
        )
        .route(
            "/vendor/three.core.js",
            get(move || async move { asset(js, THREE_CORE) }),
        )
        .route(
            "/vendor/OrbitControls.js",
            get(move || async move { asset(js, ORBIT) }),
        )
        .route("/favicon.ico", get(|| async { StatusCode::NO_CONTENT }))
        .route("/api/model", get(model))
        .route("/api/compute", post(compute))
        .layer(DefaultBodyLimit::max(BODY_LIMIT))
        .with_state(Arc::new(viewer))
}

/// Serves on `addr` until the process ends; calls `ready` with the bound address.
pub async fn serve(
    viewer: Viewer,
    addr: std::net::SocketAddr,
    ready: impl FnOnce(std::net::SocketAddr),
) -> std::io::Result<()> {
    let listener = tokio::net::TcpListener::bind(addr).await?;
    ready(listener.local_addr()?);
    axum::serve(listener, router(viewer)).await
}
