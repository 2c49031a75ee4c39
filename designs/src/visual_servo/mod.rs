//! (placeholder: filled by the example's owner)
