//! Scale study (issue #8): placeholder until the scale bench lands.
fn main() {}
