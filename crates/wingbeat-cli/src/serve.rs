//! `wingbeat serve`: the viewer on a local address.

use std::io::Write as _;
use std::net::{IpAddr, SocketAddr};

use anyhow::{Context, Result};
use wingbeat_formats::scenario::AnyScenario;
use wingbeat_viewer::{MeshSource, ServeOptions, Source, Viewer};

use crate::args::ServeArgs;

/// A mesh with the flight flags, computed with the default force model;
/// what the flags left assumed is added to `notes`.
fn mesh_source(
    mesh: wingbeat_core::AnimatedMesh,
    a: &ServeArgs,
    notes: &mut Vec<String>,
) -> Result<Source> {
    let f = a.flight.flight(None)?;
    notes.extend(f.assumptions);
    if f.weight.is_none() {
        notes.push("No mass given (--mass), so no lift ratio.".into());
    }
    Ok(Source::Mesh(Box::new(MeshSource {
        mesh,
        velocity: f.velocity,
        weight: f.weight,
        model: wingbeat_core::ForceModel::default(),
    })))
}

/// A scenario file (.toml), which names its own inputs.
fn is_scenario(p: &std::path::Path) -> bool {
    p.extension().is_some_and(|e| e == "toml")
}

/// The server's guards from the flags: the host names it answers, and
/// the compute limit. An address other machines can reach needs
/// --allow-remote, and is warned about.
fn serve_options(a: &ServeArgs, ip: IpAddr) -> Result<ServeOptions> {
    if !ip.is_loopback() {
        if !a.allow_remote {
            anyhow::bail!(
                "--host {ip} would let other machines use the viewer (it has no password); add --allow-remote to do so, or leave --host out to keep it on this machine"
            );
        }
        eprintln!(
            "warning: listening on {ip}: anyone who can reach this machine can use the viewer (add the name they use for it with --allow-host)"
        );
    }
    let mut options = ServeOptions::default();
    let given = match ip {
        IpAddr::V6(v6) => format!("[{v6}]"),
        IpAddr::V4(v4) => v4.to_string(),
    };
    for h in std::iter::once(&given).chain(&a.allow_host) {
        let h = h.to_ascii_lowercase();
        if !options.hosts.contains(&h) {
            options.hosts.push(h);
        }
    }
    options.computes = usize::from(a.max_computes);
    options.queue = 4 * options.computes;
    Ok(options)
}

pub fn run(a: ServeArgs) -> Result<()> {
    let scenario = a.source.as_deref().is_none_or(is_scenario);
    if let (true, Some(flag)) = (scenario, a.input.options(true).first_mesh_option()) {
        anyhow::bail!(
            "{flag} is for a mesh file (glTF, USD, a point cache or OBJ frames); a scenario names its own inputs"
        );
    }
    // What was assumed, printed and shown on the page.
    let mut notes = Vec::new();
    let source = match &a.source {
        None => {
            let s = wingbeat_bird::Scenario::blackbird();
            notes = crate::run::assumptions(&s, true);
            Source::Bird(Box::new(s), Default::default())
        }
        Some(p) if is_scenario(p) => {
            match wingbeat_formats::scenario::read_any(p)? {
                AnyScenario::Bird(s, loaded) => {
                    notes = crate::run::assumptions(&s, false);
                    Source::Bird(s, loaded)
                }
                AnyScenario::Wing(s, loaded) => {
                    // An angle-driven wing is shown as its posed mesh.
                    let v = s.flight_velocity();
                    notes.push(format!(
                        "Flight velocity ({}, {}, {}) m/s{} from the scenario.",
                        v.x,
                        v.y,
                        v.z,
                        s.weight()
                            .map_or(String::new(), |w| format!(" and mass {} kg", w.mass))
                    ));
                    Source::Mesh(Box::new(MeshSource {
                        mesh: s.wing(&loaded)?.to_mesh()?,
                        velocity: v,
                        weight: s.weight(),
                        model: s.force_model(loaded.table.clone())?,
                    }))
                }
            }
        }
        Some(p) => {
            // Shown as one period, as the viewer plays it.
            let mesh =
                crate::reader_process::opener().read_mesh(p, &a.input.options(true), &mut notes)?;
            mesh_source(mesh, &a, &mut notes)?
        }
    };
    for n in &notes {
        eprintln!("assumed: {n}");
    }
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
    let options = serve_options(&a, ip)?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the server")?;
    let viewer = Viewer::new(source).with_notes(notes);
    rt.block_on(wingbeat_viewer::serve(viewer, addr, options, |bound| {
        println!("wingbeat viewer at http://{bound}/  (Ctrl-C to stop)");
        let _ = std::io::stdout().flush();
    }))
    .with_context(|| format!("serving on {addr}"))?;
    Ok(())
}
