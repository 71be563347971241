//! Any bytes as a bundle: written to a temporary file and imported into a fresh library.
//! The bundle is untrusted input (`Store::import` checks its schema, caps its blobs and
//! validates every row); an error is fine, a panic is a bug, and whatever was imported must
//! pass `Store::check`.

#![no_main]

use libfuzzer_sys::fuzz_target;

/// Bundles larger than this are skipped, to keep iterations fast.
const MAX_INPUT: usize = 256 * 1024;

fuzz_target!(|data: &[u8]| {
    if data.len() > MAX_INPUT {
        return;
    }
    let dir = tempfile::tempdir().expect("a temporary folder");
    let bundle = dir.path().join("bundle.sqlite");
    std::fs::write(&bundle, data).expect("the bundle is written");
    let mut store = styledb::store::Store::open(dir.path().join("lib.sqlite"))
        .expect("a fresh library opens");
    if store.import(&bundle).is_ok() {
        let report = store.check().expect("the library can be checked");
        assert!(report.is_ok(), "an import let through {report:?}");
    }
});
