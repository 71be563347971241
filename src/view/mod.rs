//! What a person looks at: descriptive numbers, pictures and the HTML preview.

pub mod picture;
pub mod preview;
pub mod summary;
