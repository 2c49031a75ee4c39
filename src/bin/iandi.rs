//! The `iandi` command line (see issue #4).
fn main() {
    println!("iandi: command line under construction");
}
