//! Compile-fail suite: every mistake a user can make in a `design!` block gives a
//! spanned error a control engineer understands (see `tests/ui/*.stderr`).
//! Regenerate the snapshots with `TRYBUILD=overwrite cargo test -p iandi-macros --test ui`
//! and read every `.stderr` before committing.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
