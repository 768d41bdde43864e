//! The `stepwise` command line.
fn main() {
    println!("stepwise");
}
