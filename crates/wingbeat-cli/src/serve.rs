//! `wingbeat serve`: the viewer on a local address.

use std::io::Write as _;
use std::net::{IpAddr, SocketAddr};

use anyhow::{bail, Context, Result};
use wingbeat_core::Timing;
use wingbeat_formats::sequence::{read_obj_sequence, LoadOptions};
use wingbeat_viewer::{Source, Viewer};

use crate::args::ServeArgs;

pub fn run(a: ServeArgs) -> Result<()> {
    let source = match &a.source {
        None => Source::Bird(
            Box::new(wingbeat_bird::Scenario::blackbird()),
            Default::default(),
        ),
        Some(p) if p.extension().is_some_and(|e| e == "toml") => {
            let (s, loaded) = wingbeat_formats::study::read_scenario(p)?;
            Source::Bird(Box::new(s), loaded)
        }
        Some(p) => {
            let Some(fps) = a.fps else {
                bail!("an OBJ sequence needs its frame rate: --fps N");
            };
            if !(fps.is_finite() && fps > 0.0) {
                bail!("--fps must be a positive number of frames per second, got {fps}");
            }
            let mesh = read_obj_sequence(
                p,
                &LoadOptions {
                    scale: a.units.scale(),
                    flip_normals: false,
                    axes: wingbeat_core::AxisMap::IDENTITY,
                    timing: Timing {
                        dt: 1.0 / fps,
                        periodic: true,
                    },
                },
            )?;
            let f = crate::analyze::flight(&a.flight, None)?;
            Source::Mesh(Box::new(mesh), f.velocity, f.weight)
        }
    };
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
