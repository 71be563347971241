//! Any bytes through the whole read path: `bvh::from_bytes`, and for what parses,
//! `Motion::from_bvh`, `bvh::to_string` of the source, `summary::summarize`, `Clip::to_bvh`
//! (hinted by the source) and `bvh::to_string` of that. Errors are fine; a panic is a bug in styledb.

#![no_main]

use libfuzzer_sys::fuzz_target;

/// Inputs longer than this are skipped, to keep iterations fast.
const MAX_INPUT: usize = 64 * 1024;

fuzz_target!(|data: &[u8]| {
    if data.len() > MAX_INPUT {
        return;
    }
    let Ok(source) = styledb::bvh::from_bytes(data, "fuzz.bvh") else {
        return;
    };
    let Ok(motion) = styledb::Motion::from_bvh(source, "fuzz.bvh") else {
        return;
    };
    let styledb::Motion {
        source,
        skeleton,
        clip,
    } = &motion;
    let _ = styledb::bvh::to_string(source);
    let _ = styledb::summary::summarize(skeleton, clip);
    if let Ok(written) = clip.to_bvh(skeleton, Some(source)) {
        let _ = styledb::bvh::to_string(&written);
    }
});
