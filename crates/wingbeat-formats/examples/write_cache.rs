//! Writes the synthetic flapping wing (`faces_nc` x `faces_ns` quads,
//! `frames` frames over one 83.3 ms wingbeat) as a PC2 point cache and its
//! base OBJ, posing and writing one frame at a time, so that caches larger
//! than memory can be made for measuring `analyze --stream`:
//!
//!     cargo run --release -p wingbeat-formats --example write_cache -- DIR [faces_nc faces_ns frames]
//!
//! then `wingbeat analyze DIR/wing.pc2 --base DIR/wing.obj --fps 12000 ...`
//! (the wingbeat's frames at 12 Hz: `12 x frames` frames/s).
use std::io::Write;
use std::path::PathBuf;

use wingbeat_core::synthetic::FlappingWing;
use wingbeat_core::FrameSource;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(a.get(1).ok_or("usage: write_cache DIR [nc ns frames]")?);
    let num = |i: usize, d: usize| a.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let (nc, ns, frames) = (num(2, 250), num(3, 800), num(4, 1000));
    let wing = FlappingWing::blackbird_like(nc, ns, frames)?;
    std::fs::create_dir_all(&dir)?;
    // The base OBJ: only its polygons are used beside a cache.
    let first = FlappingWing::blackbird_like(nc, ns, 3)?.to_mesh()?;
    let files = wingbeat_formats::sequence::write_obj_sequence(&first, &dir.join("base"), "wing")?;
    std::fs::rename(&files[0], dir.join("wing.obj"))?;
    std::fs::remove_dir_all(dir.join("base"))?;
    let v = wing.topology.vertex_count();
    let mut out = std::io::BufWriter::new(std::fs::File::create(dir.join("wing.pc2"))?);
    out.write_all(b"POINTCACHE2\0")?;
    out.write_all(&1i32.to_le_bytes())?;
    out.write_all(&i32::try_from(v)?.to_le_bytes())?;
    out.write_all(&0f32.to_le_bytes())?;
    out.write_all(&1f32.to_le_bytes())?;
    out.write_all(&i32::try_from(frames)?.to_le_bytes())?;
    let mut buf = Vec::new();
    for k in 0..frames {
        wing.frame_into(k, &mut buf);
        for p in &buf {
            for c in p.to_array() {
                out.write_all(&(c as f32).to_le_bytes())?;
            }
        }
    }
    out.flush()?;
    println!(
        "wrote {} ({} points x {frames} frames) and its base {}",
        dir.join("wing.pc2").display(),
        v,
        dir.join("wing.obj").display()
    );
    Ok(())
}
