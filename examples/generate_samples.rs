//! Regenerates the sample motions in `data/` from `styledb::synth`:
//! `cargo run --release --example generate_samples [-- OUT_DIR]` (default `data`).

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "data".into()));
    std::fs::create_dir_all(&out)?;
    let skeleton = styledb::synth::humanoid();
    for (name, clip) in styledb::synth::samples() {
        let bvh = clip.to_bvh(&skeleton, None)?;
        let path = out.join(format!("{name}.bvh"));
        styledb::bvh::write_file(&bvh, &path)?;
        println!("{} ({} frames)", path.display(), bvh.frame_count);
    }
    Ok(())
}
