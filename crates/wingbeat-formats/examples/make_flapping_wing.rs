//! Writes the repository's example wing, `examples/flapping_wing/`: a
//! blackbird-sized rectangular plate (6 cm chord, 16 cm shoulder to tip)
//! flapping +-60 deg at 12 Hz with pitch 10 +- 20 deg, 4 x 8 quads, posed in
//! the body frame, 42 frames at 500 frames/s over one 84 ms wingbeat.
//!
//!     cargo run -p wingbeat-formats --example make_flapping_wing -- examples/flapping_wing

use std::path::PathBuf;

use wingbeat_core::synthetic::FlappingWing;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "examples/flapping_wing".into()),
    );
    let mut wing = FlappingWing::blackbird_like(4, 8, 42)?;
    wing.period = 0.084;
    let mesh = wing.to_mesh()?;
    let files = wingbeat_formats::sequence::write_obj_sequence(&mesh, &dir, "wing")?;
    println!(
        "wrote {} frames to {} (dt = {:.6} s)",
        files.len(),
        dir.display(),
        mesh.timing.dt
    );
    Ok(())
}
