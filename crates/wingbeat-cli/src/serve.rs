//! `wingbeat serve`: the viewer on a local address.

use std::io::Write as _;
use std::net::{IpAddr, SocketAddr};

use anyhow::{Context, Result};
use wingbeat_formats::scenario::AnyScenario;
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

pub fn run(a: ServeArgs) -> Result<()> {
    let scenario = a
        .source
        .as_ref()
        .is_none_or(|p| p.extension().is_some_and(|e| e == "toml"));
    if let (true, Some(flag)) = (scenario, a.input.first_given()) {
        anyhow::bail!(
            "{flag} is for a mesh file (glTF, USD, a point cache or OBJ frames); a scenario names its own inputs"
        );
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
        Some(p) => {
            // Shown as one period, as the viewer plays it.
            let mut notes = Vec::new();
            let mesh = crate::input::read_mesh(p, &a.input, true, &mut notes)?;
            for n in &notes {
                eprintln!("assumed: {n}");
            }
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
