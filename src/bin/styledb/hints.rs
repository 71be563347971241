//! What the command line adds to a library error: which flag or command fixes it. The library
//! describes its own problem; only the binary knows the flags.

use styledb::apply::ApplyError;
use styledb::features::FeatureError;
use styledb::roles::RoleError;
use styledb::store::StoreError;

/// A hint for the first error in `e`'s chain that has one.
pub fn hint(e: &anyhow::Error) -> Option<&'static str> {
    e.chain().find_map(|cause| {
        if let Some(FeatureError::KeyCount { .. }) = cause.downcast_ref::<FeatureError>() {
            return Some("give matching keytimes with --base-keys and --reference-keys");
        }
        if let Some(ApplyError::KeyCount { .. }) = cause.downcast_ref::<ApplyError>() {
            return Some(
                "give the input keytimes that match with --keys, or shift the trunk's and head's \
                 carriage alone with --transfer shift",
            );
        }
        if cause.downcast_ref::<RoleError>().is_some() {
            return Some(
                "`styledb rig FILE.bvh --write rig.toml` writes a rig file to edit; pass it with --rig",
            );
        }
        match cause.downcast_ref::<StoreError>() {
            Some(StoreError::OldBundle { .. }) => {
                Some("upgrade the bundle first: `styledb --db BUNDLE check` migrates it")
            }
            Some(StoreError::NoStyle { .. }) => Some("add examples of a style with `styledb add`"),
            Some(StoreError::Missing { .. }) => {
                Some("create a library with `styledb init` or `styledb add`, or give --db")
            }
            Some(StoreError::OldLibrary { .. }) => Some(
                "upgrade it once where it can be written: any writing command (`styledb init`) migrates it",
            ),
            Some(StoreError::Foreign { .. }) => Some("give another file with --db"),
            _ => None,
        }
    })
}
