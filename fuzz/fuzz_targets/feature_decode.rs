//! Any bytes through `codec::decode`, and for what decodes, `codec::validate` and a second
//! encode/decode round trip that must give the same features. Errors are fine; a panic, or a
//! decoded feature set that fails validation or does not survive re-encoding, is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(features) = styledb::codec::decode(data) else {
        return;
    };
    styledb::codec::validate(&features).expect("decode only returns valid features");
    let again = styledb::codec::decode(&styledb::codec::encode(&features))
        .expect("what decoded once encodes and decodes again");
    assert_eq!(again, features);
});
