//! `wingbeat serve`: the viewer on a local address.

use std::io::Write as _;
use std::net::{IpAddr, SocketAddr};

use anyhow::{bail, Context, Result};
use wingbeat_core::Timing;
use wingbeat_formats::scenario::AnyScenario;
use wingbeat_formats::sequence::{read_obj_sequence, LoadOptions};
use wingbeat_viewer::{MeshSource, Source, Viewer};

use crate::args::ServeArgs;

/// A mesh with the flight flags, computed with the default force model.
fn mesh_source(mesh: wingbeat_core::AnimatedMesh, a: &ServeArgs) -> Result<Source> {
    let f = crate::analyze::flight(&a.flight, None)?;
    Ok(Source::Mesh(Box::new(MeshSource {
        mesh,
        velocity: f.velocity,
        weight: f.weight,
        model: wingbeat_core::ForceModel::default(),
    })))
}

/// A .pc2 or .mdd point cache with its --base OBJ, as one period.
fn point_cache(p: &std::path::Path, a: &ServeArgs) -> Result<wingbeat_core::AnimatedMesh> {
    let base = crate::input::base_obj(p, a.base.as_deref())?;
    let dt = match a.fps {
        Some(fps) => Some(1.0 / crate::analyze::positive(fps, "--fps", "frames per second")?),
        None => None,
    };
    if crate::input::mesh_kind(p) == crate::input::MeshKind::Mdd {
        let options = wingbeat_formats::mdd::MddOptions {
            scale: a.units.scale(),
            flip_normals: false,
            axes: crate::input::axes(&a.axes, wingbeat_formats::mdd::mdd_axes())?,
            dt,
            periodic: true,
        };
        return Ok(wingbeat_formats::mdd::read(p, base, &options)?.0);
    }
    let Some(dt) = dt else {
        bail!("a .pc2 point cache needs its frame rate: --fps N");
    };
    let load = LoadOptions {
        scale: a.units.scale(),
        flip_normals: false,
        axes: crate::input::axes(&a.axes, wingbeat_core::AxisMap::IDENTITY)?,
        timing: Timing { dt, periodic: true },
    };
    Ok(wingbeat_formats::pc2::read(p, base, &load)?)
}

pub fn run(a: ServeArgs) -> Result<()> {
    if let Some(p) = &a.source {
        crate::input::check_base(p, a.base.as_deref())?;
    }
    let source = match &a.source {
        None => Source::Bird(
            Box::new(wingbeat_bird::Scenario::blackbird()),
            Default::default(),
        ),
        Some(p) if p.extension().is_some_and(|e| e == "toml") => {
            match wingbeat_formats::scenario::read_any(p)? {
                AnyScenario::Bird(s, loaded) => Source::Bird(s, loaded),
                AnyScenario::Wing(s, loaded) => {
                    // An angle-driven wing is shown as its posed mesh.
                    Source::Mesh(Box::new(MeshSource {
                        mesh: s.wing(&loaded)?.to_mesh()?,
                        velocity: s.flight_velocity(),
                        weight: s.weight(),
                        model: s.force_model(loaded.table.clone())?,
                    }))
                }
            }
        }
        Some(p) if crate::input::mesh_kind(p) == crate::input::MeshKind::Gltf => {
            let (mesh, _) = wingbeat_formats::gltf::read(
                p,
                &wingbeat_formats::gltf::GltfOptions {
                    animation: None,
                    mesh_name: None,
                    fps: a.fps,
                    periodic: true,
                    scale: a.units.scale(),
                    flip_normals: false,
                    axes: crate::input::axes(&a.axes, wingbeat_formats::gltf::gltf_axes())?,
                },
            )?;
            mesh_source(mesh, &a)?
        }
        Some(p) if crate::input::mesh_kind(p) == crate::input::MeshKind::Usd => {
            let options = crate::input::usd_options(a.fps, a.units, &a.axes)?;
            let (mesh, _) = wingbeat_formats::usd::read(p, &options)?;
            mesh_source(mesh, &a)?
        }
        Some(p) if crate::input::mesh_kind(p).is_point_cache() => {
            mesh_source(point_cache(p, &a)?, &a)?
        }
        Some(p) => {
            let Some(fps) = a.fps else {
                bail!("an OBJ sequence needs its frame rate: --fps N");
            };
            crate::analyze::positive(fps, "--fps", "frames per second")?;
            let mesh = read_obj_sequence(
                p,
                &LoadOptions {
                    scale: a.units.scale(),
                    flip_normals: false,
                    axes: crate::input::axes(&a.axes, wingbeat_core::AxisMap::IDENTITY)?,
                    timing: Timing {
                        dt: 1.0 / fps,
                        periodic: true,
                    },
                },
            )?;
            mesh_source(mesh, &a)?
        }
    };
    // The viewer colours every face at every frame, so each computation
    // holds the per-face fields.
    if let Source::Mesh(m) = &source {
        let (faces, frames) = (m.mesh.topology.face_count(), m.mesh.frame_count());
        wingbeat_viewer::fits_page(faces, frames).map_err(anyhow::Error::msg)?;
        wingbeat_formats::memory::per_face_fits(faces, frames)
            .map_err(|e| anyhow::anyhow!("the viewer's {e}; serve fewer frames or faces"))?;
    }
    let ip: IpAddr = a
        .host
        .parse()
        .with_context(|| format!("--host: `{}` is not an IP address", a.host))?;
    let addr = SocketAddr::new(ip, a.port);
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the server")?;
    rt.block_on(wingbeat_viewer::serve(Viewer::new(source), addr, |bound| {
        println!("wingbeat viewer at http://{bound}/  (Ctrl-C to stop)");
        let _ = std::io::stdout().flush();
    }))
    .with_context(|| format!("serving on {addr}"))?;
    Ok(())
}
