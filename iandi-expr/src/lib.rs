//! iandi's computer-algebra core (see issue #2).
#![forbid(unsafe_code)]
